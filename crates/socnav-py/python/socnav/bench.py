"""``python -m socnav.bench``: env steps/s of the Python envs against the native figures,
measured in the same process.

- single env: ``socnav/CrowdNav-v0`` (dict observations, the info dict) stepped from Python
  with random actions drawn in advance, resets included;
- vector env: the native vector env with 16, 64 and 256 worlds stepped from Python with
  random action batches, next to the same vector env stepped from Rust;
- ``socnav bench sim``: the simulator loop in Rust (ORCA robot, test cases, one thread).

CrowdNav's own single-env figures on this machine kind (3,700 / 850 / 120 steps/s at
5 / 10 / 20 humans) are printed for the ratio. They were measured once and the machine's
speed drifts, so with ``--crowdnav DIR`` (a CrowdNav checkout) and ``--crowdnav-python PY``
(an interpreter with gym and Python-RVO2) CrowdNav is measured in this run instead, in the
same interleaved slices as the single env (``socnav.crowdnav_rate``).

Each pair of figures that is compared (single env and ``bench sim``; a vector env from
Python and from Rust) is measured in ``--rounds`` short slices taken in turn, and each
figure is the median over its slices: on a shared machine whose speed drifts by tens of
percent within a minute, back-to-back runs of a few seconds each do not keep their ratio.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Callable, Dict, List, Optional

import numpy as np

from . import _socnav
from .crowdnav_rate import CrowdNavRate, CrowdNavRateError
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
    # The default vector env (copy=True: new arrays each step, what a learner may keep).
    venv = CrowdNavVectorEnv(num_envs, humans=humans, threads=threads)
    venv.reset(seed=0)
    # Random action batches drawn in advance (as for the single env).
    batches = np.random.default_rng(0).integers(0, 81, size=(64, num_envs))
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for a in batches:
            venv.step(a)
        steps += num_envs * len(batches)
    return steps / (time.perf_counter() - start)


def interleaved(measures: Dict[str, Callable[[float], float]], seconds: float, rounds: int) -> Dict[str, float]:
    """Each measure's median rate over `rounds` short slices taken in turn (a, b, a, b,
    ...): on a machine whose speed drifts, figures measured side by side like this keep
    their ratio where back-to-back runs of a few seconds each do not."""
    rates: Dict[str, List[float]] = {k: [] for k in measures}
    for _ in range(rounds):
        for k, f in measures.items():
            rates[k].append(f(seconds / rounds))
    return {k: statistics.median(v) for k, v in rates.items()}


def run(
    humans: List[int],
    worlds: List[int],
    seconds: float,
    threads: int,
    rounds: int = 5,
    warmup: float = 1.0,
    crowdnav: Optional[Callable[[int, float], float]] = None,
) -> Dict:
    """The figures as a dict (see `table`); `crowdnav(humans, seconds)`, if given, measures
    CrowdNav's steps/s beside the single env (else its fixed figures are used)."""
    # A warm-up first (as criterion does): the first second of a process on this machine
    # ran up to 1.5x slower than the rest.
    if warmup > 0:
        single_env(humans[0], warmup)
    rows = []
    for h in humans:
        measures = {
            "sim": lambda s: _socnav.bench_sim(h, s)["steps_per_second"],
            "single": lambda s: single_env(h, s),
        }
        if crowdnav is not None:
            measures["crowdnav"] = lambda s: crowdnav(h, s)
        m = interleaved(measures, seconds, rounds)
        reference = m.get("crowdnav", CROWDNAV_STEPS_PER_SECOND.get(h, float("nan")))
        row = {
            "humans": h,
            "socnav_bench_sim": m["sim"],
            "single_env": m["single"],
            "crowdnav": reference,
            "crowdnav_measured": crowdnav is not None,
            "single_env_vs_crowdnav": m["single"] / reference,
            "vector": [],
        }
        for n in worlds:
            v = interleaved(
                {
                    "python": lambda s: vector_env(n, h, s, threads),
                    "native": lambda s: _socnav.bench_vec_native(n, h, s, threads),
                },
                seconds,
                rounds,
            )
            row["vector"].append(
                {
                    "worlds": n,
                    "python": v["python"],
                    "native": v["native"],
                    "python_vs_native": v["python"] / v["native"],
                }
            )
        rows.append(row)
    return {
        "seconds": seconds,
        "threads": threads,
        "rounds": rounds,
        "warmup": warmup,
        "crowdnav_measured": crowdnav is not None,
        "rows": rows,
    }


def table(result: Dict) -> str:
    lines = [
        "env steps/s (random actions, resets included); ratios in parentheses",
        f"{'humans':>6} {'bench sim':>11} {'single env':>11} {'CrowdNav':>9} {'vs CrowdNav':>11}  vector env: worlds python / native (ratio)",
    ]
    for r in result["rows"]:
        vec = "  ".join(
            f"{v['worlds']}: {v['python']:,.0f} / {v['native']:,.0f} ({v['python_vs_native']:.2f})"
            for v in r["vector"]
        )
        lines.append(
            f"{r['humans']:>6} {r['socnav_bench_sim']:>11,.0f} {r['single_env']:>11,.0f} "
            f"{r['crowdnav']:>9,.0f} {r['single_env_vs_crowdnav']:>10.0f}x  {vec}"
        )
    crowdnav = (
        "CrowdNav (ORCA robot, resets included) measured in this run, in the single env's slices"
        if result.get("crowdnav_measured")
        else "CrowdNav: its figures measured once on this machine kind (--crowdnav measures it in this run)"
    )
    lines.append(f"threads: {result['threads'] or 'auto'}; medians of {result['rounds']} interleaved slices; {crowdnav}")
    return "\n".join(lines)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m socnav.bench", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--humans", default="5,10,20", help="crowd sizes, comma-separated (default 5,10,20)")
    p.add_argument("--worlds", default="16,64,256", help="vector env sizes (default 16,64,256)")
    p.add_argument("--seconds", type=float, default=1.0, help="seconds per figure, in --rounds slices (default 1)")
    p.add_argument("--rounds", type=int, default=5, help="interleaved slices per figure, 1..=100 (default 5)")
    p.add_argument("--warmup", type=float, default=1.0, help="seconds of warm-up before measuring, in [0, 600] (default 1)")
    p.add_argument("--threads", type=int, default=0, help="vector env threads (0: automatic)")
    p.add_argument("--crowdnav", metavar="DIR", help="a CrowdNav checkout to measure beside the single env")
    p.add_argument("--crowdnav-python", metavar="PY", default="python3",
                   help="the interpreter that imports CrowdNav (gym, Python-RVO2) (default python3)")
    p.add_argument("--json", action="store_true", help="print JSON instead of the table")
    a = p.parse_args(argv)
    try:
        humans = [int(x) for x in a.humans.split(",")]
        worlds = [int(x) for x in a.worlds.split(",")]
    except ValueError as e:
        p.error(f"--humans / --worlds: {e}")
    if not (0 < a.seconds <= 600):
        p.error("--seconds: allowed (0, 600]")
    if not (1 <= a.rounds <= 100):
        p.error("--rounds: allowed 1..=100")
    if not (0 <= a.warmup <= 600):
        p.error("--warmup: allowed [0, 600]")
    try:
        crowdnav = CrowdNavRate(a.crowdnav, a.crowdnav_python) if a.crowdnav else None
        if crowdnav is not None:
            crowdnav(humans[0], 0.05)  # fails here, before the long run, if it cannot work
        result = run(humans, worlds, a.seconds, a.threads, a.rounds, a.warmup, crowdnav)
    except CrowdNavRateError as e:
        p.error(str(e))
    print(json.dumps(result, indent=1) if a.json else table(result))


if __name__ == "__main__":
    main()
