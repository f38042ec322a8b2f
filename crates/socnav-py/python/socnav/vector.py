"""The native vector env of ``socnav/CrowdNav-v0``: N worlds stepped in Rust on a thread
pool with the GIL released, written into NumPy arrays allocated once.

Registered as the env's ``vector_entry_point``, so
``gymnasium.make_vec("socnav/CrowdNav-v0", num_envs=64, vectorization_mode="vector_entry_point")``
and RLlib's ``gym_env_vectorize_mode="vector_entry_point"`` use it. World ``i`` of a
``reset(seed=s)`` gets its own seed stream (splitmix64 of ``s`` and ``i``), so the results
do not depend on ``threads``. ``autoreset_mode`` is ``NEXT_STEP`` by default (the step
after an episode ended resets that world, its action ignored, reward 0) or ``SAME_STEP``
(the ending step returns the new episode's first observation; the final observation and
info are in ``infos["final_obs"]`` / ``infos["final_info"]``).

``infos`` hold ``event`` (an ``int8`` code per world: index into ``EVENT_NAMES``, -1
right after a reset), ``dmin`` and ``reward_vector`` (``(n, 5)`` over ``OBJECTIVES``),
each with its ``_key`` mask, as Gymnasium's vector envs do.
"""

from __future__ import annotations

from typing import Any, Dict, Optional

import numpy as np
import gymnasium as gym
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _socnav
from ._spaces import FlatLayout, space_from_spec
from .envs import OBJECTIVES

EVENT_NAMES = tuple(_socnav.event_names())
"""The event of each integer code in ``infos["event"]``."""


def _mode(mode) -> str:
    if mode is None:
        return "next_step"
    if isinstance(mode, AutoresetMode):
        mode = mode.value
    key = str(mode).lower().replace("_", "")
    if key in ("nextstep", "samestep"):
        return {"nextstep": "next_step", "samestep": "same_step"}[key]
    raise ValueError(f"autoreset_mode: {mode!r} (allowed: NEXT_STEP, SAME_STEP)")


class CrowdNavVectorEnv(VectorEnv):
    """N CrowdNav worlds. Keywords as :class:`socnav.envs.CrowdNavEnv`, plus
    ``num_envs``, ``threads`` (0: ``min(cores, num_envs // 32)``), ``autoreset_mode``
    and ``copy`` (return copies of the observation buffers, default True)."""

    def __init__(
        self,
        num_envs: int = 1,
        config: Optional[str] = None,
        observation: str = "dict",
        action: str = "discrete",
        max_humans: Optional[int] = None,
        phase: str = "train",
        multiagent: bool = True,
        threads: int = 0,
        autoreset_mode=AutoresetMode.NEXT_STEP,
        copy: bool = True,
        render_mode: Optional[str] = None,
        **overrides: Any,
    ):
        if render_mode is not None:
            raise ValueError("render_mode: the vector env does not render (use a single env)")
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs: {num_envs!r} (allowed: 1..=65536)")
        mode = _mode(autoreset_mode)
        self._core = _socnav.CrowdNavVecCore(
            int(num_envs),
            config=None if config is None else str(config),
            overrides=overrides or None,
            observation=observation,
            action=action,
            max_humans=max_humans,
            phase=phase,
            multiagent=multiagent,
            threads=int(threads),
            autoreset=mode,
        )
        self.num_envs = int(num_envs)
        self.copy = copy
        self.render_mode = None
        self.metadata = {
            "autoreset_mode": AutoresetMode.SAME_STEP if mode == "same_step" else AutoresetMode.NEXT_STEP,
        }
        spec = self._core.observation_space()
        self._layout = FlatLayout(spec)
        self.single_observation_space = space_from_spec(spec)
        self.single_action_space = space_from_spec(self._core.action_space())
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._discrete = isinstance(self.single_action_space, gym.spaces.Discrete)
        self._action_dtype = np.int64 if self._discrete else np.float32
        self._action_shape = (self.num_envs,) if self._discrete else (self.num_envs, 2)
        self._same_step = mode == "same_step"
        n, w, r = self.num_envs, self._core.obs_len, len(OBJECTIVES)
        self._out = {
            "observations": np.zeros((n, w), dtype=np.float32),
            "rewards": np.zeros(n, dtype=np.float64),
            "reward_vectors": np.zeros((n, r), dtype=np.float64),
            "terminated": np.zeros(n, dtype=np.bool_),
            "truncated": np.zeros(n, dtype=np.bool_),
            "final_observations": np.zeros((n, w), dtype=np.float32),
            "has_final": np.zeros(n, dtype=np.bool_),
        }
        self._views = None

    @property
    def threads(self) -> int:
        """Threads stepping the worlds (the calling one included)."""
        return self._core.threads

    def _obs(self, flat: np.ndarray):
        if self.copy:
            return self._layout.batch(flat.copy())
        # Views of the output buffer never change: build them once.
        if self._views is None:
            self._views = self._layout.batch(flat)
        return self._views

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        if options:
            raise ValueError(f"reset options: {sorted(options)} (the vector env takes none)")
        if seed is not None:
            if isinstance(seed, (list, tuple)):
                raise ValueError("seed: one int seeds every world (world i gets its own stream)")
            if not (0 <= int(seed) < 2**64):
                raise ValueError(f"seed: {seed} (allowed: 0..2**64)")
        self._core.reset(self._out, seed=None if seed is None else int(seed))
        phases, cases = self._core.cases()
        info = {"case": np.asarray(cases, dtype=np.uint64), "_case": np.ones(self.num_envs, dtype=np.bool_)}
        return self._obs(self._out["observations"]), info

    def step(self, actions):
        a = actions
        if not (
            type(a) is np.ndarray
            and a.dtype == self._action_dtype
            and a.shape == self._action_shape
            and a.flags.c_contiguous
        ):
            a = np.ascontiguousarray(actions, dtype=self._action_dtype).reshape(self._action_shape)
        if self.copy and not self._same_step:
            # The default: the whole step's result built in one Rust call.
            return self._core.step_copy(a)
        self._core.step(a, self._out)
        o = self._out
        codes, dmin, final_codes, final_dmin = self._core.infos()
        stepped = codes >= 0
        infos: Dict[str, Any] = {
            "event": codes,
            "_event": stepped,
            "dmin": dmin,
            "_dmin": stepped,
            "reward_vector": o["reward_vectors"].copy(),
            "_reward_vector": stepped,
        }
        if self._same_step:
            ended = o["has_final"].copy()
            if ended.any():
                infos["final_obs"] = self._layout.batch(o["final_observations"].copy())
                infos["_final_obs"] = ended
                infos["final_info"] = {
                    "event": final_codes,
                    "_event": ended,
                    "dmin": final_dmin,
                    "_dmin": ended,
                }
                infos["_final_info"] = ended
        return (
            self._obs(o["observations"]),
            o["rewards"].copy(),
            o["terminated"].copy(),
            o["truncated"].copy(),
            infos,
        )

    def close_extras(self, **kwargs: Any):
        self._core = None
