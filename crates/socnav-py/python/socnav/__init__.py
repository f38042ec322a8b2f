"""socnav: socially aware robot navigation on a Rust core.

``import socnav`` registers the Gymnasium environments:

- ``socnav/CrowdNav-v0``: CrowdNav's crowd-navigation task (with a native vector env as
  its ``vector_entry_point``);
- ``socnav/mo-crowdnav-v0``: the same world with MO-Gymnasium's vector reward;
- ``socnav/GoalSeeking-v0``: goal seeking on one map (``map="maps/open.toml"``).

and provides :func:`load_policy`, :class:`Policy`, :func:`evaluate` (``socnav eval``) and
:func:`train` (``socnav train``, with a callback that can stop it).
"""

from __future__ import annotations

import gymnasium as gym

from ._socnav import __version__
from .envs import OBJECTIVES, CrowdNavEnv, MOCrowdNavEnv
from .goal import GoalSeekingEnv
from .policy import GoalPolicy, Policy, evaluate, load_policy
from .train import train
from .vector import EVENT_NAMES, CrowdNavVectorEnv

__all__ = [
    "__version__",
    "OBJECTIVES",
    "EVENT_NAMES",
    "CrowdNavEnv",
    "MOCrowdNavEnv",
    "GoalSeekingEnv",
    "CrowdNavVectorEnv",
    "GoalPolicy",
    "Policy",
    "load_policy",
    "evaluate",
    "train",
]


def _register() -> None:
    ids = gym.registry
    if "socnav/CrowdNav-v0" not in ids:
        gym.register(
            id="socnav/CrowdNav-v0",
            entry_point="socnav.envs:CrowdNavEnv",
            vector_entry_point="socnav.vector:CrowdNavVectorEnv",
            disable_env_checker=True,
        )
    if "socnav/mo-crowdnav-v0" not in ids:
        gym.register(
            id="socnav/mo-crowdnav-v0",
            entry_point="socnav.envs:MOCrowdNavEnv",
            disable_env_checker=True,
        )
    if "socnav/GoalSeeking-v0" not in ids:
        gym.register(
            id="socnav/GoalSeeking-v0",
            entry_point="socnav.goal:GoalSeekingEnv",
            disable_env_checker=True,
        )


_register()
