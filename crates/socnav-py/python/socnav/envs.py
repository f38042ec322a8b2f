"""`socnav/CrowdNav-v0` and `socnav/mo-crowdnav-v0`: CrowdNav's crowd-navigation task
(ORCA humans, an invisible holonomic robot by default) as Gymnasium environments on
socnav's Rust simulator.

Case `k` of a phase is CrowdNav's case `k` (the same humans as `socnav eval` and
CrowdNav's own test harness): ``reset(options={"phase": "test", "case": k})``. A plain
``reset(seed=s)`` draws case ``s mod case_count`` of the env's phase and later unseeded
resets continue with the next cases. ``terminated`` is a goal or a collision, ``truncated``
the time limit.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence

import numpy as np
import gymnasium as gym
from gymnasium import spaces

from . import _socnav
from ._spaces import FlatLayout, space_from_spec

OBJECTIVES: Sequence[str] = tuple(_socnav.CrowdNavCore.reward_names())
"""The reward vector's objectives, in order."""

_RESET_OPTIONS = {"phase", "case"}


class CrowdNavEnv(gym.Env):
    """CrowdNav's world.

    Keywords: ``config`` (a TOML file, the one ``socnav eval --env-config`` reads), any key
    of that file (``humans=10``, ``scenario="square_crossing"``, ``robot_visible=True``,
    ``kinematics="unicycle"``, ``time_limit=30``, ... see ``socnav config show``),
    ``observation`` (``"dict"``, ``"rotated"``, ``"flat"``), ``action`` (``"discrete"``:
    CrowdNav's 81 actions, or ``"continuous"``: a ``Box(2)``), ``max_humans`` (padding),
    ``phase`` (the case set of resets that name none; default ``"train"``),
    ``multiagent``, ``render_mode`` (``"rgb_array"``), and ``reward_model`` (a SARL_f run's
    ``reward_model.safetensors``; optionally ``objective_order`` to check it was fitted to
    that order) to make the learned scalar reward the env reward (CrowdNav's stays in
    ``info["crowdnav_reward"]``). A bad value raises
    ``ValueError`` naming the keyword and the allowed range.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        config: Optional[str] = None,
        observation: str = "dict",
        action: str = "discrete",
        max_humans: Optional[int] = None,
        phase: str = "train",
        multiagent: bool = True,
        render_mode: Optional[str] = None,
        reward_model: Optional[str] = None,
        objective_order: Optional[str] = None,
        **overrides: Any,
    ):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r} (allowed: None, 'rgb_array')")
        self.render_mode = render_mode
        self._core = _socnav.CrowdNavCore(
            config=None if config is None else str(config),
            overrides=overrides or None,
            observation=observation,
            action=action,
            max_humans=max_humans,
            phase=phase,
            multiagent=multiagent,
            record=render_mode == "rgb_array",
            reward_model=None if reward_model is None else str(reward_model),
            objective_order=objective_order,
        )
        obs_spec = self._core.observation_space()
        self._layout = FlatLayout(obs_spec)
        self.observation_space = space_from_spec(obs_spec)
        self.action_space = space_from_spec(self._core.action_space())
        if type(self).step is CrowdNavEnv.step:
            # The core's own step, called with no Python frame in between (at 5 humans
            # that frame costs a sixth of the step); subclasses overriding `step` keep it.
            self.step = self._core.step

    @property
    def core(self) -> "_socnav.CrowdNavCore":
        """The Rust world (for policies: ``socnav.load_policy(...).act(env)``)."""
        return self._core

    def config_toml(self) -> str:
        """The validated configuration, every key included."""
        return self._core.config_toml()

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - _RESET_OPTIONS
        if unknown:
            raise ValueError(
                f"reset options: unknown {sorted(unknown)} (allowed: 'phase', 'case')"
            )
        if seed is not None and not (0 <= int(seed) < 2**64):
            raise ValueError(f"seed: {seed} (allowed: 0..2**64)")
        case = options.get("case")
        if case is not None and int(case) < 0:
            raise ValueError(f"case: {case} (allowed: a case index >= 0)")
        obs, info = self._core.reset(
            seed=None if seed is None else int(seed),
            phase=options.get("phase"),
            case=None if case is None else int(case),
        )
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self._core.step(action)
        return obs, float(reward), terminated, truncated, info

    def lookahead(self):
        """The observation after each of the 81 discrete actions (a batch of the
        observation space's values, leading dimension 81), with the humans' next states
        from the simulator's plan for this step, and each action's reward, terminated and
        truncated arrays. The world does not change."""
        obs, rewards, terminated, truncated = self._core.lookahead()
        return self._layout.batch(obs), rewards, terminated, truncated

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return self._core.render_rgb()

    def state(self) -> Dict[str, Any]:
        """The robot's full state and the humans' observable states (plain lists)."""
        return self._core.state()


class MOCrowdNavEnv(CrowdNavEnv):
    """:class:`CrowdNavEnv` with MO-Gymnasium's vector reward: ``reward_space`` is a
    ``Box`` over :data:`OBJECTIVES` (collision, discomfort, goal, progress, time) and
    ``step`` returns that vector (the scalar reward, CrowdNav's or with ``reward_model`` SARL_f's
    learned one, stays in ``info["scalar_reward"]``).
    Use ``mo_gymnasium.LinearReward`` for a weighted sum."""

    def __init__(self, *args: Any, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.reward_space = spaces.Box(
            low=np.array([-1.0, -np.inf, 0.0, -np.inf, -np.inf], dtype=np.float32),
            high=np.array([0.0, 0.0, 1.0, np.inf, 0.0], dtype=np.float32),
            shape=(len(OBJECTIVES),),
            dtype=np.float32,
        )
        self.reward_dim = len(OBJECTIVES)

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        vector = np.array([info["reward_vector"][o] for o in OBJECTIVES], dtype=np.float32)
        info["scalar_reward"] = reward
        return obs, vector, terminated, truncated, info
