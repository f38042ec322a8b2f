"""`socnav/GoalSeeking-v0`: the goal-seeking task of Khare et al. (2018) on one map (a
differential-drive disc robot with ray sensors among static polygons and moving obstacles)
as a Gymnasium environment on socnav's Rust world (``socnav_env::GoalSeekingEnv``).

The observation is the goal controllers' feature vector
(``socnav_goal::Observation::features``), the reward the paper's frame reward (eq. 1) plus
the progress and terminal terms, the one ``socnav goal train --policy dqn`` trains on.
``reset(seed=s)`` draws episode ``s`` of the map (the same start, goal and obstacles as the
library's ``GoalWorld::new(map, s)``); later unseeded resets draw ``s + 1``, ``s + 2``, ...
``terminated`` is the goal reached or a collision, ``truncated`` the map's time limit.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import gymnasium as gym

from . import _socnav
from ._spaces import space_from_spec

LAYOUTS: Sequence[str] = tuple(_socnav.GoalSeekingCore.layout_names())
"""The sensor layout presets (``layout=``)."""

REWARD_DEFAULTS: Dict[str, float] = dict(_socnav.GoalSeekingCore.reward_defaults())
"""The default reward weights; ``reward=`` may set any of these keys."""


class GoalSeekingEnv(gym.Env):
    """Goal seeking on one map.

    Keywords:

    - ``map`` (required): a goal-seeking map, a TOML file with the walls (``[bounds]``),
      the ``[start]`` and ``[goal]`` regions, static polygons and dynamic obstacles (the
      repository's ``maps/*.toml``, checked by ``socnav goal check-map``). A ROS map_server
      map (YAML + PGM) enters through the TOML's ``static_map = "room.yaml"`` (as
      ``maps/lab.toml`` does); a bare YAML has no start or goal and is refused. The map
      also sets the robot (radius, drive limits, time step, time limit).
    - ``action``: ``"discrete"`` (default; ``Discrete(len(v_actions) * len(omega_actions))``,
      the DQN's ``(v, omega)`` set, v-major) or ``"continuous"`` (``Box(2)`` of
      ``(v, omega)`` within the map's drive limits; values outside are clamped).
    - ``layout``: the sensors, one of :data:`LAYOUTS` (default ``"front3"``: three sonars
      ahead sweeping -67.5..67.5 degrees, 3 m, the paper's RL robot).
    - ``reward``: a dict of reward weights overriding the defaults, keys from
      :data:`REWARD_DEFAULTS` (``alpha`` 0.05 per frame, ``beta`` 20, ``psi`` -0.02 per metre,
      ``angle_weight`` 0.05, ``progress`` 1 per metre gained, ``goal`` 10, ``collision``
      -10, ``timeout`` -2).
    - ``v_actions``, ``omega_actions``: the discrete set's linear (m/s, default
      ``[0.2, 0.5, 1.0]``) and angular (rad/s, default ``[-2, -1, 0, 1, 2]``) velocities,
      1 to 256 actions in all.
    - ``distance_scale``: the goal-distance normalisation, metres (default: the map's
      diagonal).

    A bad value, an unknown keyword or a bad map raises ``ValueError`` naming the keyword
    (or the map's file and field) and the allowed range; a map file that cannot be read
    raises ``OSError``. There is no render mode (socnav-render draws no goal-seeking frame).

    Observation: ``Box(4 + 2 * rays)`` float32, the goal distance over ``distance_scale``
    (clipped to 1) and as ``d / (1 + d)``, the heading error's sine and cosine, then each
    reading over the range and as the proximity ``exp(-r / 0.3 m)``.

    ``info`` of a step: ``outcome`` (``running``, ``reached``, ``collision``, ``timeout``),
    ``travelled`` (metres this step), ``collider`` (``None``, ``"wall"``, ``"obstacle"`` or
    ``"dynamic"``) with ``collider_index`` (the polygon or dynamic obstacle), ``min_reading``
    (metres) and ``command`` (the ``(v, omega)`` driven, after clamping). ``info`` of a
    reset: ``episode``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5}

    def __init__(
        self,
        map: Optional[Union[str, "os.PathLike[str]"]] = None,
        action: str = "discrete",
        layout: str = "front3",
        reward: Optional[Dict[str, float]] = None,
        v_actions: Optional[Sequence[float]] = None,
        omega_actions: Optional[Sequence[float]] = None,
        distance_scale: Optional[float] = None,
        render_mode: Optional[str] = None,
        **unknown: Any,
    ):
        if unknown:
            raise ValueError(
                f"unknown keyword(s) {sorted(unknown)} (allowed: map, action, layout, reward, "
                "v_actions, omega_actions, distance_scale, render_mode)"
            )
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r} (allowed: None, 'rgb_array')")
        if reward is not None and not isinstance(reward, dict):
            raise ValueError(
                f"reward: {reward!r} (allowed: a dict with keys {sorted(REWARD_DEFAULTS)})"
            )
        self.render_mode = render_mode
        self._core = _socnav.GoalSeekingCore(
            map=None if map is None else os.fspath(map),
            action=action,
            layout=layout,
            reward=reward,
            v_actions=None if v_actions is None else [float(v) for v in v_actions],
            omega_actions=None if omega_actions is None else [float(w) for w in omega_actions],
            distance_scale=None if distance_scale is None else float(distance_scale),
            record=render_mode == "rgb_array",
        )
        self.observation_space = space_from_spec(self._core.observation_space())
        self.action_space = space_from_spec(self._core.action_space())

    @property
    def core(self) -> "_socnav.GoalSeekingCore":
        """The Rust world."""
        return self._core

    @property
    def commands(self) -> Sequence[Tuple[float, float]]:
        """The discrete action set as ``(v, omega)`` pairs, v-major."""
        return self._core.commands()

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        if options:
            raise ValueError(f"reset options: unknown {sorted(options)} (allowed: none)")
        if seed is not None and not (0 <= int(seed) < 2**64):
            raise ValueError(f"seed: {seed} (allowed: 0..2**64)")
        return self._core.reset(seed=None if seed is None else int(seed))

    def step(self, action):
        obs, reward, terminated, truncated, info = self._core.step(action)
        return obs, float(reward), terminated, truncated, info

    def render(self):
        """The current frame as an ``(H, W, 3)`` ``uint8`` array (``render_mode="rgb_array"``):
        walls, obstacles, moving discs, the goal, the trail since the reset and each
        sensor's reading as a ray."""
        if self.render_mode != "rgb_array":
            return None
        return self._core.render_rgb()

    def state(self) -> Dict[str, Any]:
        """The world (plain lists): robot ``pose`` ``[x, y, heading]``, ``goal``, ``time``,
        ``steps``, ``distance``, ``outcome`` and the dynamic obstacles'
        ``[x, y, vx, vy, radius]``."""
        return self._core.state()

    def observe(self, policy) -> List[Tuple[float, float, List[float]]]:
        """What the robot senses now through each sensor layout of ``policy`` (a
        :class:`socnav.GoalPolicy`): ``(goal_distance, heading_error, readings)`` per layout,
        what ``policy.act_observations`` takes."""
        return self._core.observe(policy._core.layouts_json())
