"""Stable-Baselines3 adapter: the native vector env as an SB3 ``VecEnv`` (same-step
autoreset, ``infos[i]["terminal_observation"]`` and ``"TimeLimit.truncated"``, ``dones`` =
terminated or truncated), so ``PPO("MultiInputPolicy", socnav.sb3.CrowdNavSB3VecEnv(64))``
trains on N worlds stepped in Rust. Needs ``stable-baselines3`` (``pip install
"./crates/socnav-py[sb3]"``); importing this module without it raises ``ImportError``
naming the extra.
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence

import numpy as np
from gymnasium.vector import AutoresetMode

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError(
        "socnav.sb3 needs stable-baselines3: pip install 'stable-baselines3>=2.3,<3' "
        "(or the package's [sb3] extra)"
    ) from e

from .vector import EVENT_NAMES, CrowdNavVectorEnv


class CrowdNavSB3VecEnv(VecEnv):
    """N CrowdNav worlds for SB3. Keywords as :class:`socnav.CrowdNavVectorEnv` (config
    keys, ``observation``, ``action``, ``threads``, ...). ``seed(s)`` seeds the next
    reset (world ``i`` gets its own stream, as in the Gymnasium vector env)."""

    def __init__(self, num_envs: int, **kwargs: Any):
        kwargs.pop("autoreset_mode", None)
        self.venv = CrowdNavVectorEnv(num_envs, autoreset_mode=AutoresetMode.SAME_STEP, copy=True, **kwargs)
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._actions: Optional[np.ndarray] = None
        self._seed: Optional[int] = None

    def reset(self):
        obs, _ = self.venv.reset(seed=self._seed)
        self._seed = None
        return obs

    def seed(self, seed: Optional[int] = None) -> List[Optional[int]]:
        self._seed = seed
        return [seed] * self.num_envs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, rewards, terminated, truncated, infos = self.venv.step(self._actions)
        dones = terminated | truncated
        final = infos.get("final_obs")
        events = infos["event"]
        out: List[dict] = []
        for i in range(self.num_envs):
            info = {"event": EVENT_NAMES[events[i]] if events[i] >= 0 else None}
            if dones[i]:
                info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                info["terminal_observation"] = (
                    {k: v[i] for k, v in final.items()} if isinstance(final, dict) else final[i]
                )
                fevent = infos["final_info"]["event"][i]
                info["event"] = EVENT_NAMES[fevent]
                info["is_success"] = info["event"] == "reach_goal"
            out.append(info)
        return obs, rewards.astype(np.float32), dones, out

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices=None) -> List[Any]:
        return [getattr(self.venv, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        raise AttributeError(f"{attr_name}: the worlds' attributes are fixed at construction")

    def env_method(self, method_name: str, *args, indices=None, **kwargs) -> List[Any]:
        raise AttributeError(f"{method_name}: the worlds run in Rust; call methods on the vector env")

    def env_is_wrapped(self, wrapper_class, indices=None) -> List[bool]:
        return [False] * len(self._indices(indices))

    def _indices(self, indices) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices
