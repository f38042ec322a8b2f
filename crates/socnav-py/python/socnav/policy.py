"""Robot policies from Python, built by the same library call as ``socnav eval`` (with every
check it makes) and acting on observations or in an env; goal-seeking controllers; and the
evaluation suite."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _socnav

PathLike = Union[str, Path]


_SCRIPTED = ("orca", "linear")


def _core_of(env):
    """The Rust world of a CrowdNav env (wrapped or not), or None."""
    core = getattr(getattr(env, "unwrapped", env), "core", None)
    return core if isinstance(core, _socnav.CrowdNavCore) else None


def _arrays(obs: Mapping[str, Any], batched: bool):
    """A ``dict`` observation's three fields as float64 arrays."""
    if not isinstance(obs, Mapping):
        raise ValueError(
            "observation: a policy acts on the dict observation (observation=\"dict\": robot, "
            f"humans, humans_mask), not a {type(obs).__name__}; or pass the env itself"
        )
    if "joint_state" in obs:
        raise ValueError(
            "observation: this is the rotated observation, which drops the world frame the "
            "look-ahead needs: make the env with observation=\"dict\" (the default)"
        )
    missing = [k for k in ("robot", "humans") if k not in obs]
    if missing:
        raise ValueError(f"observation: missing {', '.join(missing)} (a dict observation has robot, humans, "
                         "humans_mask)")
    robot = np.asarray(obs["robot"], dtype=np.float64)
    humans = np.asarray(obs["humans"], dtype=np.float64)
    mask = obs.get("humans_mask")
    mask = None if mask is None else np.asarray(mask, dtype=np.float64)
    want = 2 if batched else 1
    if robot.ndim != want:
        raise ValueError(f"robot: shape {robot.shape}, expected {'(batch, 9)' if batched else '(9,)'}")
    if humans.size == 0:
        humans = humans.reshape(robot.shape[:-1] + (0, 5))
    if humans.ndim != want + 1:
        raise ValueError(f"humans: shape {humans.shape}, expected "
                         f"{'(batch, max_humans, 5)' if batched else '(max_humans, 5)'}")
    return np.ascontiguousarray(robot), np.ascontiguousarray(humans), (
        None if mask is None else np.ascontiguousarray(mask))


class Policy:
    """A crowd robot: ``"orca"``, ``"linear"``, or a trained value network (``cadrl``,
    ``lstm_rl``, ``sarl``, ``lm_sarl``) from its model file, built with every check
    ``socnav eval`` makes (family, kinematics, training gamma, a SARL_f model's reward model).

    - ``act(obs)`` decides on a ``dict`` observation alone (robot, humans, humans_mask), as
      on a robot: the look-ahead lets each human keep its observed velocity for the step.
    - ``act_batch(obs)`` does the same for a batch (a vector env's dict observation), with
      the GIL released: int64 indices ``(B,)`` or commands ``(B, 2)``.
    - ``act(env)`` decides in a ``socnav/CrowdNav-v0`` env on the humans' plan that its
      coming step will use, exactly as ``socnav eval`` does.

    The worlds' configuration is ``env``'s when given, else ``config`` (a TOML file) with
    configuration keywords (``humans=10``, ``kinematics="unicycle"``, ...); a model's own
    kinematics is the default. ``action`` is what ``act(obs)`` returns: ``"discrete"`` (an
    index into CrowdNav's 81 actions; the default for value networks, or the env's action
    space) or ``"continuous"`` (the command's two numbers; the default for ORCA and linear,
    whose commands are not in the discrete set)."""

    def __init__(self, policy: str, model: Optional[PathLike] = None, reward_model: Optional[PathLike] = None,
                 gamma: Optional[float] = None, safety_space: float = 0.0, lookahead_order: Optional[str] = None,
                 env=None, action: Optional[str] = None, config: Optional[PathLike] = None, **overrides: Any):
        if not isinstance(policy, str):
            raise TypeError(f"policy: a name (orca, linear, cadrl, lstm_rl, sarl, lm_sarl), not a "
                            f"{type(policy).__name__}; an env goes in env=")
        core = None
        if env is not None:
            core = _core_of(env)
            if core is None:
                raise ValueError(f"env: not a socnav CrowdNav env ({type(env).__name__})")
        elif model is not None and config is None and not any(
                k in overrides for k in ("kinematics", "robot_kinematics")):
            overrides["kinematics"] = _socnav.model_info(str(model))[1]
        if action is None:
            if core is not None:
                action = "discrete" if core.action_space()["type"] == "discrete" else "continuous"
            else:
                action = "continuous" if policy in _SCRIPTED else "discrete"
        self._spec = dict(
            policy=policy,
            model=None if model is None else str(model),
            reward_model=None if reward_model is None else str(reward_model),
            gamma=gamma,
            safety_space=safety_space,
            lookahead_order=lookahead_order,
        )
        self._observed = _socnav.ObservedPolicyCore(
            action=action, env=core, config=None if config is None else str(config),
            overrides=overrides or None, **self._spec)
        self._in_env = None  # (CrowdNavCore, PolicyCore) of the last env acted in

    @property
    def name(self) -> str:
        return self._observed.name

    @property
    def gamma(self) -> float:
        """The discount of its look-ahead (a trained model's own training gamma)."""
        return self._observed.gamma

    @property
    def action(self) -> str:
        """What ``act(obs)`` returns: ``"discrete"`` or ``"continuous"``."""
        return self._observed.action

    def act(self, obs_or_env):
        """The action for a dict observation, or for an env's coming step (see the class)."""
        core = _core_of(obs_or_env)
        if core is not None:
            if self._in_env is None or self._in_env[0] is not core:
                self._in_env = (core, _socnav.PolicyCore(core, **self._spec))
            return self._in_env[1].act(core)
        robot, humans, mask = _arrays(obs_or_env, batched=False)
        return self._observed.act(robot, humans, mask)

    def act_batch(self, obs: Mapping[str, Any]) -> np.ndarray:
        """The actions for a batch of dict observations (``robot`` (B, 9), ``humans``
        (B, M, 5), ``humans_mask`` (B, M))."""
        robot, humans, mask = _arrays(obs, batched=True)
        return self._observed.act_batch(robot, humans, mask)


class GoalPolicy:
    """A trained goal-seeking controller (``sl``: the supervised regressor or its ensemble;
    ``dqn``), acting on what the robot senses, as on a robot (the bridge's loader and
    checks). ``act(obs)`` takes a ``socnav/GoalSeeking-v0`` observation made with the
    model's sensor layout (``layout=policy.layout_names[0]``) and returns ``(v, omega)``;
    ``act_batch(obs)`` takes ``(B, F)`` and keeps one previous frame per row; a model
    sensing through several layouts (the shipped ``goal-sl`` ensemble) takes raw readings,
    ``act_observations(env.unwrapped.observe(policy))``. Call ``reset()`` at each new
    episode (the controllers remember the previous frame). Commands are clamped to
    ``limits`` = ``(v_min, v_max, omega_max)`` (default the maps' robot: 0..1 m/s, 2 rad/s)."""

    def __init__(self, model: PathLike, limits: Optional[Tuple[float, float, float]] = None):
        self._core = _socnav.GoalPolicyCore(str(model), limits=limits)

    @property
    def name(self) -> str:
        """``sl`` or ``dqn``."""
        return self._core.name

    @property
    def layouts(self) -> List[Dict[str, Any]]:
        """The sensor layouts it senses through (angles, range, sweep, ...), in order."""
        return json.loads(self._core.layouts_json())

    @property
    def layout_names(self) -> List[Optional[str]]:
        """Each layout's preset name (``front3``, ``fan6``, ...), ``None`` for a custom one."""
        return self._core.layout_names()

    def reset(self) -> None:
        """Forgets the previous frames (a new episode)."""
        self._core.reset()

    def act(self, obs) -> np.ndarray:
        """``(v, omega)`` for one GoalSeeking-v0 observation."""
        return np.asarray(self._core.act(np.asarray(obs, dtype=np.float64).ravel().tolist()))

    def act_batch(self, obs) -> np.ndarray:
        """``(B, 2)`` commands for ``(B, F)`` observations, row i with its own history."""
        return self._core.act_batch(np.ascontiguousarray(np.asarray(obs, dtype=np.float64)))

    def act_observations(self, observations) -> np.ndarray:
        """``(v, omega)`` for raw observations, one ``(goal_distance, heading_error,
        readings)`` per layout of :attr:`layouts` (metres, radians)."""
        return np.asarray(self._core.act_observations([(float(d), float(h), [float(r) for r in rs])
                                                       for d, h, rs in observations]))


def load_policy(path: PathLike, env=None, reward_model: Optional[PathLike] = None, policy: Optional[str] = None,
                **kwargs: Any) -> Union[Policy, GoalPolicy]:
    """The trained policy in ``path`` (a ``.safetensors`` model file): a crowd
    :class:`Policy` (with the checks ``socnav eval`` makes: family, kinematics, training
    gamma, a SARL_f model's ``reward_model``), for ``env``'s worlds when given, else for the
    configuration the keywords give; or a :class:`GoalPolicy` for a goal-seeking model."""
    path = Path(path)
    try:
        family = policy or _socnav.model_info(str(path))[0]
    except ValueError as crowd_error:
        if env is not None or reward_model is not None:
            raise
        try:
            return GoalPolicy(path, **kwargs)
        except ValueError as goal_error:
            raise ValueError(f"{crowd_error}; and {goal_error}") from None
    return Policy(family, model=path, reward_model=reward_model, env=env, **kwargs)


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
