"""Robot policies from Python, built by the same library call as ``socnav eval`` (with every
check it makes), and the evaluation suite."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict, Optional, Union

from . import _socnav

PathLike = Union[str, Path]


class Policy:
    """A robot: ``"orca"``, ``"linear"``, or a trained value network (``cadrl``,
    ``lstm_rl``, ``sarl``, ``lm_sarl``) from its model file. ``act(env)`` returns the
    action for the env's coming step, decided on the humans' plan that step will use (as
    ``socnav eval`` does): an index in a discrete env when the command is one of its
    actions, else the command's two numbers, which ``env.step`` also accepts."""

    def __init__(self, env, policy: str, model: Optional[PathLike] = None, reward_model: Optional[PathLike] = None,
                 gamma: Optional[float] = None, safety_space: float = 0.0, lookahead_order: Optional[str] = None):
        core = getattr(env, "unwrapped", env).core
        self._core = _socnav.PolicyCore(
            core,
            policy,
            model=None if model is None else str(model),
            reward_model=None if reward_model is None else str(reward_model),
            gamma=gamma,
            safety_space=safety_space,
            lookahead_order=lookahead_order,
        )

    @property
    def name(self) -> str:
        return self._core.name

    @property
    def gamma(self) -> float:
        """The discount of its look-ahead (a trained model's own training gamma)."""
        return self._core.gamma

    def act(self, env):
        return self._core.act(getattr(env, "unwrapped", env).core)


def load_policy(path: PathLike, env, reward_model: Optional[PathLike] = None, policy: Optional[str] = None,
                **kwargs: Any) -> Policy:
    """The trained policy in ``path`` (a ``.safetensors`` model file of ``socnav train``) for
    worlds like ``env``'s, with the checks ``socnav eval`` makes (family, kinematics,
    training gamma, a SARL_f model's reward model)."""
    path = Path(path)
    return Policy(env, policy or _socnav.model_family(str(path)), model=path, reward_model=reward_model, **kwargs)


def evaluate(policy: str = "orca", model: Optional[PathLike] = None, episodes: int = 500, humans: Optional[int] = None,
             phase: str = "test", reward_model: Optional[PathLike] = None, config: Optional[PathLike] = None,
             threads: Optional[int] = None, output: Optional[PathLike] = None, gamma: Optional[float] = None,
             safety_space: float = 0.0, lookahead_order: Optional[str] = None, **overrides: Any) -> Dict[str, Any]:
    """``socnav eval`` from Python: the metrics of ``metrics.json`` as a dict (and the result
    files in ``output`` when given). Config keys may be given as keywords (``humans=10``)."""
    if humans is not None:
        overrides["humans"] = humans
    text = _socnav.evaluate_json(
        policy=policy,
        model=None if model is None else str(model),
        reward_model=None if reward_model is None else str(reward_model),
        episodes=episodes,
        phase=phase,
        config=None if config is None else str(config),
        overrides=overrides or None,
        threads=threads,
        output=None if output is None else str(output),
        gamma=gamma,
        safety_space=safety_space,
        lookahead_order=lookahead_order,
    )
    return json.loads(text)
