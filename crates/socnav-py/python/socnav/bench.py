"""``python -m socnav.bench``: env steps/s of the Python envs against the native figures,
measured in the same process.

- single env: ``socnav/CrowdNav-v0`` (dict observations, the info dict) stepped from Python
  with random actions drawn in advance, resets included;
- vector env: the native vector env with 16, 64 and 256 worlds stepped from Python with
  random action batches, next to the same vector env stepped from Rust;
- ``socnav bench sim``: the simulator loop in Rust (ORCA robot, test cases, one thread).

CrowdNav's own single-env figures on this machine kind (3,700 / 850 / 120 steps/s at
5 / 10 / 20 humans) are printed for the ratio.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Dict, List

import numpy as np

from . import _socnav
from .envs import CrowdNavEnv
from .vector import CrowdNavVectorEnv

CROWDNAV_STEPS_PER_SECOND = {5: 3700.0, 10: 850.0, 20: 120.0}


def single_env(humans: int, seconds: float) -> float:
    env = CrowdNavEnv(humans=humans)
    env.reset(seed=0)
    # Random actions drawn in advance: the figure is the env's, not the sampler's
    # (`action_space.sample()` alone costs about 2 us).
    actions = np.random.default_rng(0).integers(0, 81, size=4096).tolist()
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        steps += len(actions)
    return steps / (time.perf_counter() - start)


def vector_env(num_envs: int, humans: int, seconds: float, threads: int) -> float:
    venv = CrowdNavVectorEnv(num_envs, humans=humans, threads=threads, copy=False)
    venv.reset(seed=0)
    # Random action batches drawn in advance (as for the single env).
    batches = np.random.default_rng(0).integers(0, 81, size=(64, num_envs))
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for a in batches:
            venv.step(a)
        steps += num_envs * len(batches)
    return steps / (time.perf_counter() - start)


def run(humans: List[int], worlds: List[int], seconds: float, threads: int) -> Dict:
    rows = []
    for h in humans:
        sim = _socnav.bench_sim(h, seconds)["steps_per_second"]
        single = single_env(h, seconds)
        row = {
            "humans": h,
            "socnav_bench_sim": sim,
            "single_env": single,
            "single_env_vs_crowdnav": single / CROWDNAV_STEPS_PER_SECOND.get(h, float("nan")),
            "vector": [],
        }
        for n in worlds:
            py = vector_env(n, h, seconds, threads)
            native = _socnav.bench_vec_native(n, h, seconds, threads)
            row["vector"].append(
                {"worlds": n, "python": py, "native": native, "python_vs_native": py / native}
            )
        rows.append(row)
    return {"seconds": seconds, "threads": threads, "rows": rows}


def table(result: Dict) -> str:
    lines = [
        "env steps/s (random actions, resets included); ratios in parentheses",
        f"{'humans':>6} {'bench sim':>11} {'single env':>11} {'vs CrowdNav':>11}  vector env: worlds python / native (ratio)",
    ]
    for r in result["rows"]:
        vec = "  ".join(
            f"{v['worlds']}: {v['python']:,.0f} / {v['native']:,.0f} ({v['python_vs_native']:.2f})"
            for v in r["vector"]
        )
        lines.append(
            f"{r['humans']:>6} {r['socnav_bench_sim']:>11,.0f} {r['single_env']:>11,.0f} "
            f"{r['single_env_vs_crowdnav']:>10.0f}x  {vec}"
        )
    lines.append(
        f"threads: {result['threads'] or 'auto'}; CrowdNav single env: 3,700 / 850 / 120 steps/s at 5 / 10 / 20 humans"
    )
    return "\n".join(lines)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m socnav.bench", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--humans", default="5,10,20", help="crowd sizes, comma-separated (default 5,10,20)")
    p.add_argument("--worlds", default="16,64,256", help="vector env sizes (default 16,64,256)")
    p.add_argument("--seconds", type=float, default=1.0, help="seconds per measurement (default 1)")
    p.add_argument("--threads", type=int, default=0, help="vector env threads (0: automatic)")
    p.add_argument("--json", action="store_true", help="print JSON instead of the table")
    a = p.parse_args(argv)
    try:
        humans = [int(x) for x in a.humans.split(",")]
        worlds = [int(x) for x in a.worlds.split(",")]
    except ValueError as e:
        p.error(f"--humans / --worlds: {e}")
    if not (0 < a.seconds <= 600):
        p.error("--seconds: allowed (0, 600]")
    result = run(humans, worlds, a.seconds, a.threads)
    print(json.dumps(result, indent=1) if a.json else table(result))


if __name__ == "__main__":
    main()
