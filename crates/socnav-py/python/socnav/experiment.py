"""The experiments of ``socnav experiment`` from Python, cut into the stages a scheduler runs
one by one: SARL vs SARL_f (``kind="sarl_f"``) and the objective-order study
(``kind="orders"``). ``trainings()`` lists the trainings, ``train(...)`` runs one exactly as
the CLI would (continued from its checkpoint, reused when finished), ``evaluate(...)`` one
cell of the evaluation, and ``report()`` writes the CLI's ``results.json`` and
``report.md`` once every training is done. :func:`run` does it all in order, in one process
(what ``socnav experiment sarl-f`` does); ``socnav.ray`` spreads the stages over a Ray
cluster.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Union

from . import _socnav

PathLike = Union[str, Path]


@dataclass(frozen=True)
class Training:
    """One training of an experiment."""

    humans: int
    method: str
    order: Optional[List[str]]
    dir: Path
    finished: bool

    @property
    def name(self) -> str:
        """``h5-sarl_f`` or ``collision-goal-discomfort/h5-sarl_f``."""
        base = f"h{self.humans}-{self.method}"
        return base if self.order is None else "-".join(self.order) + "/" + base


class ExperimentPlan:
    """An experiment's plan (the keywords of ``socnav experiment sarl-f`` / ``orders``):
    ``humans`` (a list; one count for ``orders``), the schedule (``config``: a training
    TOML, ``quick=True``, or CrowdNav's with ``episodes`` RL episodes), ``test_episodes``,
    ``order`` (SARL_f's, e.g. ``"collision,discomfort,goal"``) or ``objectives`` (the
    study's), ``methods`` (default both) and ``seed``. Invalid values raise ``ValueError``
    naming them, before anything is trained."""

    def __init__(self, kind: str = "sarl_f", *, output: PathLike, humans: Sequence[int] = (5, 10, 15, 20),
                 quick: bool = False, config: Optional[PathLike] = None, episodes: Optional[int] = None,
                 test_episodes: int = 500, order: Optional[str] = None, objectives: Optional[Sequence[str]] = None,
                 methods: Optional[Sequence[str]] = None, seed: int = 0):
        kind = kind.replace("-", "_")
        self.kwargs: Dict[str, Any] = dict(
            kind=kind, output=str(output), humans=[int(h) for h in humans], quick=bool(quick),
            config=None if config is None else str(Path(config).resolve()),
            episodes=None if episodes is None else int(episodes), test_episodes=int(test_episodes),
            order=order, objectives=None if objectives is None else list(objectives),
            methods=None if methods is None else list(methods), seed=int(seed))
        self._core = _socnav.ExperimentPlanCore(**self.kwargs)

    @property
    def kind(self) -> str:
        return self._core.kind

    @property
    def output(self) -> Path:
        return Path(self._core.output)

    @property
    def batch_parts(self) -> int:
        """Threads one training computes its gradients on (the schedule's ``batch_parts``,
        2 by default): the CPUs a scheduler should give each training."""
        return self._core.batch_parts

    def schedule_summary(self) -> str:
        return self._core.schedule_summary()

    def trainings(self) -> List[Training]:
        """Every training of the experiment, in the CLI's order."""
        return [Training(h, m, o, Path(d), done) for h, m, o, d, done in self._core.trainings()]

    def train(self, training: Training, callback: Optional[Callable[[Dict[str, Any]], Any]] = None) -> str:
        """Runs one training as ``socnav experiment`` does (GIL released); ``callback``
        as in :func:`socnav.train`. Returns ``"done"`` or ``"stopped"``."""
        return self._core.train(training.humans, training.method, training.order, callback)

    def evaluate(self, train_humans: int, method: str, test_humans: int,
                 order: Optional[List[str]] = None) -> Dict[str, Any]:
        """One cell of the evaluation (read back when already evaluated): the metrics."""
        return json.loads(self._core.evaluate(train_humans, method, test_humans, order))

    def cells(self) -> List[Dict[str, Any]]:
        """Every evaluation the report needs: ``train``, ``method``, ``test``, ``order``."""
        out = []
        for t in self.trainings():
            tests = [t.humans] if t.order is not None else self.kwargs["humans"]
            out += [dict(train=t.humans, method=t.method, test=h, order=t.order) for h in tests]
        return out

    def report(self, command: Optional[str] = None) -> Optional[str]:
        """Writes ``results.json`` and ``report.md`` once every training is finished (and
        evaluates what is not evaluated yet); the Markdown, or ``None`` while trainings are
        missing."""
        return self._core.report(command or self.command())

    def command(self) -> str:
        """The equivalent ``socnav experiment`` command line (quoted in the report)."""
        k = self.kwargs
        parts = ["socnav", "experiment", "sarl-f" if k["kind"] == "sarl_f" else "orders"]
        if k["kind"] == "sarl_f":
            parts += ["--humans", ",".join(map(str, k["humans"]))]
        else:
            parts += ["--humans", str(k["humans"][0])]
        if k["quick"]:
            parts.append("--quick")
        if k["config"]:
            parts += ["--config", k["config"]]
        if k["episodes"] is not None:
            parts += ["--episodes", str(k["episodes"])]
        parts += ["--test-episodes", str(k["test_episodes"])]
        if k["order"]:
            parts += ["--order", k["order"]]
        if k["objectives"]:
            parts += ["--objectives", ",".join(k["objectives"])]
        if k["seed"]:
            parts += ["--seed", str(k["seed"])]
        parts += ["--output", k["output"]]
        return " ".join(parts)


def run(plan: ExperimentPlan, callback: Optional[Callable[[Dict[str, Any]], Any]] = None) -> Optional[str]:
    """The whole experiment in this process, stage after stage (as ``socnav experiment``):
    every training, then the report. Returns the report's Markdown (``None`` if a training
    was stopped by ``callback``)."""
    for t in plan.trainings():
        if plan.train(t, callback) == "stopped":
            return None
    return plan.report()
