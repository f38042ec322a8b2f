"""socnav on Ray (``pip install "./crates/socnav-py[ray]"``): the experiments of
``socnav experiment`` as Ray Tune runs, and evaluation sweeps as Ray tasks.

- :func:`tune_experiment`: one Tune trial per training of an
  :class:`socnav.experiment.ExperimentPlan` (per density and method, or per objective
  order). Each trial trains in-process through the experiment's own training stage, reports
  every validation with ``tune.report`` together with a checkpoint of the socnav run
  directory (``tune.Checkpoint.from_directory``), and on a restart (a worker that died, a
  resumed run) goes on from socnav's own checkpoint, bit for bit: the weights equal an
  uninterrupted run's. When the grid ends, the evaluations run as Ray tasks and the
  experiment's ``results.json`` / ``report.md`` are written, the files
  ``socnav experiment sarl-f`` writes for the same runs.
- :func:`evaluate_sweep`: many models x densities x scenarios, one Ray task per
  evaluation, collected into one table.

Run directories live under the plan's ``output``, which every node must reach (one machine,
or a shared filesystem); Tune's own copies of the checkpoints go to ``storage_path``
(default ``output/tune``), from which a trial restarted on another node restores its run
directory.
"""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence

import ray
from ray import tune

from .. import _socnav
from ..experiment import ExperimentPlan, Training
from ..policy import evaluate as _evaluate

__all__ = ["tune_experiment", "tune_experiments", "evaluate_plan", "evaluate_sweep", "TuneOutcome"]

#: The socnav checkpoint file of a run directory (written atomically at each checkpoint).
_CHECKPOINT = "checkpoint.safetensors"
#: What a trial reports at each validation.
_METRICS = ("success_rate", "collision_rate", "timeout_rate", "nav_time")


def _node() -> str:
    ctx = ray.get_runtime_context()
    return ctx.get_node_id()


def _training_trial(config: Dict[str, Any]) -> None:
    """One Tune trial: one training of the plan in ``config["plan"]``."""
    plan = ExperimentPlan(**config["plan"])
    t = Training(config["humans"], config["method"], config["order"], Path(config["dir"]), False)
    finished = {x.name: x.finished for x in plan.trainings()}
    restored = tune.get_checkpoint()
    if restored is not None and not (t.dir / _CHECKPOINT).exists() and not finished[config["training"]]:
        # Restarted where the run directory is not (another node): Tune's copy of it.
        restored.to_directory(str(t.dir))
    crash_at = config.get("crash_at_checkpoint")
    marker = t.dir.parent / f".{t.dir.name}.crashed"
    node = _node()

    def callback(event: Dict[str, Any]) -> bool:
        if event["kind"] == "row" and event["stage"] == "val":
            metrics = {k: event[k] for k in _METRICS}
            metrics.update(rl_episode=event["episode"], node=node, done=False)
            tune.report(metrics, checkpoint=tune.Checkpoint.from_directory(str(t.dir)))
        elif (event["kind"] == "checkpoint" and crash_at is not None
              and event["rl_episode"] == crash_at and not marker.exists()):
            # Fault injection for the tests and the docs' demonstration: the worker
            # process dies right after a checkpoint, as a killed machine would.
            marker.write_text("killed once\n")
            os.kill(os.getpid(), signal.SIGKILL)
        return False

    started = time.perf_counter()
    status = plan.train(t, callback)
    final = {k: None for k in _METRICS}
    final.update(rl_episode=None, node=node, done=status == "done",
                 wall_seconds=time.perf_counter() - started)
    tune.report(final, checkpoint=tune.Checkpoint.from_directory(str(t.dir)))


class TuneOutcome:
    """What :func:`tune_experiment` did: the Tune ``ResultGrid``, the node each training
    ran on, the trainings still unfinished, and the report (``None`` while unfinished)."""

    def __init__(self, grid, nodes: Dict[str, List[str]], unfinished: List[str], report: Optional[str],
                 wall_seconds: float):
        self.grid = grid
        self.nodes = nodes
        self.unfinished = unfinished
        self.report = report
        self.wall_seconds = wall_seconds

    def __repr__(self) -> str:
        return (f"TuneOutcome(trials={len(self.nodes)}, unfinished={self.unfinished}, "
                f"report={'written' if self.report else None}, wall_seconds={self.wall_seconds:.1f})")


def _ensure_ray(address: Optional[str], num_cpus: Optional[int]) -> None:
    if not ray.is_initialized():
        if address:
            ray.init(address=address, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)


def tune_experiment(plan: ExperimentPlan, **kwargs: Any) -> TuneOutcome:
    """Runs every unfinished training of ``plan`` as a Ray Tune trial, then the
    evaluations as Ray tasks and the experiment's report: :func:`tune_experiments` with one
    plan (its keywords are explained there)."""
    return tune_experiments([plan], **kwargs)


def tune_experiments(plans: Sequence[ExperimentPlan], *, address: Optional[str] = None,
                     num_cpus: Optional[int] = None, cpus_per_trial: Optional[float] = None,
                     max_concurrent: Optional[int] = None, storage_path: Optional[str] = None,
                     name: str = "socnav", max_failures: int = 2, asha: bool = False, resume: bool = False,
                     report: bool = True, crash_at_checkpoint: Optional[int] = None) -> TuneOutcome:
    """Runs every unfinished training of ``plans`` (e.g. one plan per seed) as one Ray Tune
    grid, then (``report``) each finished plan's evaluations as Ray tasks and its report.

    ``address``: an existing cluster (``"auto"``, ``"127.0.0.1:6379"``); none starts a
    local one with ``num_cpus``. ``cpus_per_trial`` (default: the schedule's
    ``batch_parts``, the threads a training computes its gradients on, 2 by default) and
    ``max_concurrent`` bound the parallel trials. ``max_failures``: restarts of a trial
    whose worker died (each goes on from its checkpoint). ``asha``: early stopping of the
    weakest trainings by validation success (an early-stopped training is checkpointed, not
    in the report, and continues on the next call). ``resume``: continue an interrupted Tune
    run of the same ``name`` in ``storage_path`` (default the first plan's ``output/tune``).
    ``crash_at_checkpoint``: kill each trial's worker once, right after that RL episode's
    checkpoint (fault-tolerance demonstration)."""
    _ensure_ray(address, num_cpus)
    started = time.perf_counter()
    if cpus_per_trial is None:
        cpus_per_trial = float(max(p.batch_parts for p in plans))
    storage = str(Path(storage_path or plans[0].output / "tune").resolve())
    prefix = len(plans) > 1
    todo = [
        dict(plan=p.kwargs, humans=t.humans, method=t.method, order=t.order, dir=str(t.dir),
             name=(f"{p.output.name}/" if prefix else "") + t.name, training=t.name)
        for p in plans for t in p.trainings() if not t.finished
    ]
    grid = None
    if todo:
        def trainable(config: Dict[str, Any]) -> None:
            _training_trial(dict(config["training"], crash_at_checkpoint=config["crash"]))

        resources = tune.with_resources(trainable, {"cpu": cpus_per_trial})
        path = str(Path(storage) / name)
        if resume and tune.Tuner.can_restore(path):
            tuner = tune.Tuner.restore(path, trainable=resources, resume_unfinished=True, resume_errored=True)
        else:
            scheduler = None
            if asha:
                from ray.tune.schedulers import ASHAScheduler
                scheduler = ASHAScheduler(time_attr="rl_episode", metric="success_rate", mode="max",
                                          grace_period=1, reduction_factor=2)
            tuner = tune.Tuner(
                resources,
                param_space={"training": tune.grid_search(todo), "crash": crash_at_checkpoint},
                tune_config=tune.TuneConfig(scheduler=scheduler, max_concurrent_trials=max_concurrent,
                                            trial_dirname_creator=lambda trial: trial.trial_id),
                run_config=tune.RunConfig(name=name, storage_path=storage,
                                          failure_config=tune.FailureConfig(max_failures=max_failures),
                                          verbose=0),
            )
        grid = tuner.fit()
    nodes: Dict[str, List[str]] = {}
    if grid is not None:
        finished = {str(t.dir): t.finished for p in plans for t in p.trainings()}
        for result in grid:
            t = result.config["training"]
            df = result.metrics_dataframe
            seen = [] if df is None or "node" not in df else list(dict.fromkeys(df["node"].dropna()))
            nodes[t["name"]] = seen
            if result.checkpoint is not None and not finished[t["dir"]]:
                # A training that finished on a node whose directory this one cannot see.
                result.checkpoint.to_directory(t["dir"])
    unfinished = [(f"{p.output.name}/" if prefix else "") + t.name
                  for p in plans for t in p.trainings() if not t.finished]
    texts = []
    if report:
        for p in plans:
            if all(t.finished for t in p.trainings()):
                evaluate_plan(p)
                texts.append(p.report())
    text = texts[0] if len(plans) == 1 and texts else ("\n\n".join(texts) if texts else None)
    return TuneOutcome(grid, nodes, unfinished, text, time.perf_counter() - started)


@ray.remote(num_cpus=1)
def _evaluate_cell(kwargs: Dict[str, Any], cell: Dict[str, Any]) -> Dict[str, Any]:
    plan = ExperimentPlan(**kwargs)
    return plan.evaluate(cell["train"], cell["method"], cell["test"], cell["order"])


def evaluate_plan(plan: ExperimentPlan, address: Optional[str] = None) -> List[Dict[str, Any]]:
    """Every evaluation of a finished ``plan``'s report as Ray tasks (one per trained model
    and test density), written where the report reads them; returns the cells with their
    metrics."""
    _ensure_ray(address, None)
    cells = plan.cells()
    metrics = ray.get([_evaluate_cell.remote(plan.kwargs, c) for c in cells])
    return [dict(c, metrics=m) for c, m in zip(cells, metrics)]


@ray.remote(num_cpus=1)
def _evaluate_one(task: Dict[str, Any]) -> Dict[str, Any]:
    return _evaluate(**task)


def evaluate_sweep(models: Sequence[Dict[str, Any]], humans: Sequence[int] = (5,),
                   scenarios: Sequence[str] = ("circle_crossing",), episodes: int = 500,
                   output: Optional[str] = None, address: Optional[str] = None, threads: int = 1,
                   **config: Any) -> List[Dict[str, Any]]:
    """``socnav.evaluate`` for every model x human count x scenario, one Ray task each
    (``threads`` worker threads per task). ``models`` are dicts of ``socnav.evaluate``'s
    policy keywords (``{"policy": "sarl", "model": "models/sarl.safetensors"}``, optionally
    a ``"name"``). Returns one row per evaluation (``name``, ``humans``, ``scenario`` and
    the metrics); with ``output``, each evaluation's files go to
    ``output/NAME-hN-SCENARIO`` and the table to ``output/sweep.json``, ``sweep.csv`` and
    ``sweep.md``."""
    _ensure_ray(address, None)
    tasks, keys = [], []
    for m in models:
        m = dict(m)
        label = m.pop("name", None) or Path(str(m.get("model") or m.get("policy", "orca"))).stem
        for h in humans:
            for s in scenarios:
                task = dict(m, episodes=episodes, humans=int(h), scenario=s, threads=threads, **config)
                if output is not None:
                    task["output"] = str(Path(output) / f"{label}-h{h}-{s}")
                tasks.append(task)
                keys.append(dict(name=label, humans=int(h), scenario=s))
    results = ray.get([_evaluate_one.remote(t) for t in tasks])
    rows = [dict(k, **r) for k, r in zip(keys, results)]
    if output is not None:
        _write_sweep(Path(output), rows)
    return rows


def _write_sweep(out: Path, rows: List[Dict[str, Any]]) -> None:
    """The sweep table as JSON, CSV and Markdown, each written atomically."""
    cols = ["name", "humans", "scenario", "episodes", "success_rate", "collision_rate", "timeout_rate",
            "nav_time", "discomfort_frequency"]
    cols = [c for c in cols if any(c in r for r in rows)]

    def atomic(path: Path, text: str) -> None:
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(text)
        os.replace(tmp, path)

    out.mkdir(parents=True, exist_ok=True)
    atomic(out / "sweep.json", json.dumps(rows, indent=2) + "\n")
    fmt = lambda v: f"{v:.3f}" if isinstance(v, float) else str(v)  # noqa: E731
    atomic(out / "sweep.csv", "\n".join([",".join(cols)] + [",".join(fmt(r.get(c, "")) for c in cols)
                                                            for r in rows]) + "\n")
    md = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    md += ["| " + " | ".join(fmt(r.get(c, "")) for c in cols) + " |" for r in rows]
    atomic(out / "sweep.md", "\n".join(md) + "\n")
