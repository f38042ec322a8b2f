"""``socnav train`` from Python: the same run directory, schedule and files as the CLI,
in-process with the GIL released. ``callback(event)`` receives each event as a dict:

- ``{"kind": "stage", "stage": "demonstrations" | "imitation_epochs" | "rl_episodes" | ..., "total", "done"}``
- ``{"kind": "row", "stage": "il" | "il_epoch" | "rl" | "val" | "test", "episode", "outcome", "loss", "epsilon", ...}``
  (validation and test rows carry ``success_rate``, ``collision_rate``, ``timeout_rate``, ``nav_time``)
- ``{"kind": "log", "line"}`` and ``{"kind": "checkpoint", "rl_episode", "imitation_epoch"}``

A truthy return value stops the run at its next checkpointable point (after the current
imitation epoch or RL episode); it is checkpointed first, and ``train(output, resume=True)``
goes on to the same weights as a run that was never stopped.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable, Dict, Optional, Union

from . import _socnav

PathLike = Union[str, Path]


def train(
    output: PathLike,
    policy: Optional[str] = None,
    config: Optional[PathLike] = None,
    quick: bool = False,
    seed: Optional[int] = None,
    reward: Optional[str] = None,
    order: Optional[str] = None,
    weights: Optional[str] = None,
    env_config: Optional[PathLike] = None,
    resume: bool = False,
    force: bool = False,
    callback: Optional[Callable[[Dict[str, Any]], Any]] = None,
    **env_overrides: Any,
) -> Dict[str, Any]:
    """Trains ``policy`` (``cadrl``, ``lstm_rl``, ``sarl``, ``lm_sarl``) into ``output`` with
    CrowdNav's schedule, ``config`` (a training TOML) or ``quick=True``; ``reward`` is
    ``crowdnav``, ``weighted`` (``weights``) or ``predictor`` (``order``: SARL_f).
    Environment config keys may be given as keywords (``humans=10``). Returns the summary:
    ``stopped``, ``wall_seconds``, ``env_steps``, ``model`` (the model file) and ``test``
    (the final test metrics, or None when stopped or without a test)."""
    summary = _socnav.train(
        str(output),
        policy=policy,
        config=None if config is None else str(config),
        quick=quick,
        seed=seed,
        reward=reward,
        order=order,
        weights=weights,
        env_config_file=None if env_config is None else str(env_config),
        env_overrides=env_overrides or None,
        resume=resume,
        force=force,
        callback=callback,
    )
    if summary["test"] is not None:
        summary["test"] = json.loads(summary["test"])
    return summary
