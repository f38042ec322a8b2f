"""``python -m socnav.ray``: socnav's experiments on a Ray cluster.

Examples::

    # SARL vs SARL_f at 5 and 10 humans, seeds 0-2, on a local Ray (started here):
    python -m socnav.ray experiment sarl-f --humans 5,10 --seeds 0,1,2 --output runs/ray-sarl-f
    # the same on a running cluster (`ray start --head` and `ray start --address ...`):
    python -m socnav.ray experiment sarl-f --address auto --humans 5,10 --output runs/ray-sarl-f
    # every order of three objectives at 5 humans:
    python -m socnav.ray experiment orders --objectives collision,discomfort,goal --output runs/ray-orders
    # four models x two densities, one Ray task per evaluation:
    python -m socnav.ray sweep --models sarl=models/sarl.safetensors,orca --humans 5,10 --output runs/sweep

Each training is one Tune trial (as many CPUs as it trains on: the schedule's
``batch_parts``, 2 by default); a rerun with the same ``--output`` reuses what
is finished and continues what is not, from socnav's own checkpoints. One seed writes
``OUTPUT/report.md``, as ``socnav experiment``; several write ``OUTPUT/seed-S/report.md``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import List

from ..experiment import ExperimentPlan


def _ints(text: str) -> List[int]:
    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected comma-separated integers") from None


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m socnav.ray", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    cluster = argparse.ArgumentParser(add_help=False)
    cluster.add_argument("--address", help="a running Ray cluster (auto, HOST:PORT); default: start one here")
    cluster.add_argument("--num-cpus", type=int, help="CPUs of the Ray started here (default: all)")

    ex = sub.add_parser("experiment", parents=[cluster], help="SARL vs SARL_f, or the order study, on Ray Tune")
    ex.add_argument("kind", choices=["sarl-f", "orders"])
    ex.add_argument("--humans", type=_ints, default=None,
                    help="human counts (default 5,10,15,20 for sarl-f; one count, 5, for orders)")
    ex.add_argument("--seeds", type=_ints, default=[0], help="training seeds, one plan each (default 0)")
    ex.add_argument("--quick", action="store_true", help="the quick schedule (500 RL episodes)")
    ex.add_argument("--config", type=Path, help="a training TOML as the schedule")
    ex.add_argument("--episodes", type=int, help="RL episodes per training (default 20,000; orders 10,000)")
    ex.add_argument("--test-episodes", type=int, default=500, help="test cases per evaluation (default 500)")
    ex.add_argument("--order", help="SARL_f's objective order, e.g. collision,discomfort,goal (sarl-f)")
    ex.add_argument("--objectives", help="the objectives whose orders are trained (orders)")
    ex.add_argument("--methods", help="methods to train: sarl,sarl_f (sarl-f; default both)")
    ex.add_argument("--cpus-per-trial", type=float,
                    help="CPUs per training (default: the schedule's batch_parts, the threads it trains on, 2)")
    ex.add_argument("--max-concurrent", type=int, help="trials at once (default: as many as the CPUs allow)")
    ex.add_argument("--max-failures", type=int, default=2, help="restarts of a trial whose worker died")
    ex.add_argument("--asha", action="store_true", help="stop the weakest trainings early (ASHA on val success)")
    ex.add_argument("--resume", action="store_true", help="continue an interrupted Tune run in OUTPUT/tune")
    ex.add_argument("--output", type=Path, required=True, help="results directory")

    sw = sub.add_parser("sweep", parents=[cluster], help="evaluations of many models as Ray tasks")
    sw.add_argument("--models", required=True,
                    help="comma-separated: a policy (orca, linear) or NAME=MODEL_FILE (family from the file), "
                         "e.g. sarl=models/sarl.safetensors,orca")
    sw.add_argument("--humans", type=_ints, default=[5])
    sw.add_argument("--scenarios", default="circle_crossing", help="comma-separated scenarios")
    sw.add_argument("--episodes", type=int, default=500)
    sw.add_argument("--output", type=Path, required=True)
    return p


def _plans(args) -> List[ExperimentPlan]:
    kind = "sarl_f" if args.kind == "sarl-f" else "orders"
    humans = args.humans or ([5, 10, 15, 20] if kind == "sarl_f" else [5])
    plans = []
    for seed in args.seeds:
        out = args.output if len(args.seeds) == 1 else args.output / f"seed-{seed}"
        plans.append(ExperimentPlan(
            kind, output=out, humans=humans, quick=args.quick, config=args.config, episodes=args.episodes,
            test_episodes=args.test_episodes, order=args.order,
            objectives=None if args.objectives is None else args.objectives.split(","),
            methods=None if args.methods is None else args.methods.split(","), seed=seed))
    return plans


def _models(text: str):
    from .. import _socnav

    out = []
    for item in text.split(","):
        if "=" in item:
            name, path = item.split("=", 1)
            out.append({"name": name, "policy": _socnav.model_info(path)[0], "model": path})
        else:
            out.append({"name": item, "policy": item})
    return out


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "experiment":
            plans = _plans(args)
        else:
            models = _models(args.models)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    from . import evaluate_sweep, tune_experiments

    if args.command == "sweep":
        rows = evaluate_sweep(models, humans=args.humans, scenarios=args.scenarios.split(","),
                              episodes=args.episodes, output=str(args.output), address=args.address)
        print((args.output / "sweep.md").read_text())
        print(f"wrote {args.output}/sweep.json, sweep.csv, sweep.md ({len(rows)} evaluations)", file=sys.stderr)
        return 0
    for p in plans:
        print(f"{p.output}: {len(p.trainings())} trainings; {p.schedule_summary()}", file=sys.stderr)
    outcome = tune_experiments(plans, address=args.address, num_cpus=args.num_cpus,
                               cpus_per_trial=args.cpus_per_trial, max_concurrent=args.max_concurrent, max_failures=args.max_failures,
                               asha=args.asha, resume=args.resume)
    for name, nodes in sorted(outcome.nodes.items()):
        print(f"trial {name}: node {', '.join(n[:12] for n in nodes) or '?'}", file=sys.stderr)
    if outcome.unfinished:
        print(f"not finished: {', '.join(outcome.unfinished)}; run again to continue", file=sys.stderr)
        return 1
    print(outcome.report)
    for p in plans:
        print(f"wrote {p.output / 'report.md'}", file=sys.stderr)
    print(f"{outcome.wall_seconds:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
