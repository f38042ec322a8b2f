"""Wall time of a 4-training SARL vs SARL_f grid (2 densities x 2 methods), measured in one
run on this machine: the trainings one after the other in this process (what ``socnav
experiment sarl-f`` does), then on Ray Tune with one trial at a time (the difference is
Tune's scheduling overhead per trial), then on Tune with two concurrent trials.

Usage: python scripts/ray_speedup.py [--episodes N] [--output DIR]
(needs socnav[ray]; prints a Markdown table and writes DIR/speedup.json)
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

import ray

from socnav.experiment import ExperimentPlan
import socnav.ray as sray

HERE = Path(__file__).resolve().parent
SCHEDULE = HERE.parent / "crates" / "socnav-py" / "tests" / "data" / "tiny-experiment.toml"


def plan(out: Path, episodes: int) -> ExperimentPlan:
    return ExperimentPlan("sarl_f", output=out, humans=[2, 3], config=SCHEDULE, episodes=episodes,
                          test_episodes=20)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=40, help="RL episodes per training (default 40)")
    ap.add_argument("--output", type=Path, default=None)
    args = ap.parse_args()
    out = args.output or Path(tempfile.mkdtemp())
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)

    t0 = time.perf_counter()
    seq = plan(out / "sequential", args.episodes)
    per_training = {}
    for t in seq.trainings():
        s = time.perf_counter()
        seq.train(t)
        per_training[t.name] = time.perf_counter() - s
    sequential = time.perf_counter() - t0

    s = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    ray_start = time.perf_counter() - s
    # One CPU per trial so two run at once on the 2-core machine (each training still
    # computes its gradients on batch_parts = 2 threads, so they share the cores).
    one = sray.tune_experiment(plan(out / "tune-1", args.episodes), max_concurrent=1, cpus_per_trial=1,
                               report=False)
    two = sray.tune_experiment(plan(out / "tune-2", args.episodes), max_concurrent=2, cpus_per_trial=1,
                               report=False)
    same = all((out / "sequential" / "train" / n / "model.safetensors").read_bytes()
               == (out / "tune-2" / "train" / n / "model.safetensors").read_bytes() for n in per_training)
    n = len(per_training)
    result = {
        "trainings": n, "rl_episodes": args.episodes, "sequential_s": sequential,
        "per_training_s": per_training, "ray_init_s": ray_start, "tune_1_concurrent_s": one.wall_seconds,
        "tune_2_concurrent_s": two.wall_seconds, "overhead_per_trial_s": (one.wall_seconds - sequential) / n,
        "speedup_2_concurrent": sequential / two.wall_seconds, "models_identical": same,
    }
    (out / "speedup.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"| grid of {n} trainings ({args.episodes} RL episodes each) | wall time |")
    print("|---|---|")
    print(f"| one after the other, in one process | {sequential:.1f} s |")
    print(f"| Ray Tune, 1 trial at a time | {one.wall_seconds:.1f} s |")
    print(f"| Ray Tune, 2 concurrent trials | {two.wall_seconds:.1f} s |")
    print(f"\nspeed-up with 2 concurrent trials: {result['speedup_2_concurrent']:.2f}x; "
          f"Tune's overhead per trial: {result['overhead_per_trial_s']:.2f} s; ray.init: {ray_start:.1f} s; "
          f"models identical to the sequential run: {same}")
    print(f"wrote {out / 'speedup.json'}")


if __name__ == "__main__":
    main()
