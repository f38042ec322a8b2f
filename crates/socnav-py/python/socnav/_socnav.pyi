"""Type stubs of the Rust extension module (``crates/socnav-py/src``)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

# An observation: a dict of float32 arrays (`dict`, `rotated`) or one array (`flat`).
Observation = Union[npt.NDArray[np.float32], Dict[str, npt.NDArray[np.float32]]]

_Path = Union[str, PathLike]
SpaceSpec = Dict[str, Any]

__version__: str

class CrowdNavCore:
    def __init__(
        self,
        config: Optional[_Path] = None,
        overrides: Optional[Mapping[str, Any]] = None,
        observation: str = "dict",
        action: str = "discrete",
        max_humans: Optional[int] = None,
        phase: str = "train",
        multiagent: bool = True,
        record: bool = False,
        reward_model: Optional[_Path] = None,
        objective_order: Optional[str] = None,
    ) -> None: ...
    def observation_space(self) -> SpaceSpec: ...
    def action_space(self) -> SpaceSpec: ...
    @staticmethod
    def reward_names() -> List[str]: ...
    def config_toml(self) -> str: ...
    def case_count(self, phase: str) -> int: ...
    def reset(
        self, seed: Optional[int] = None, phase: Optional[str] = None, case: Optional[int] = None
    ) -> Tuple[Observation, Dict[str, Any]]: ...
    def step(self, action: Any) -> Tuple[Observation, float, bool, bool, Dict[str, Any]]: ...
    def lookahead(
        self,
    ) -> Tuple[
        npt.NDArray[np.float32], npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.bool_]
    ]: ...
    def render_rgb(self, width: int = 480) -> npt.NDArray[np.uint8]: ...
    def state(self) -> Dict[str, Any]: ...

class CrowdNavVecCore:
    num_envs: int
    threads: int
    obs_len: int
    def __init__(
        self,
        num_envs: int,
        config: Optional[_Path] = None,
        overrides: Optional[Mapping[str, Any]] = None,
        observation: str = "dict",
        action: str = "discrete",
        max_humans: Optional[int] = None,
        phase: str = "train",
        multiagent: bool = True,
        threads: int = 0,
        autoreset: str = "next_step",
    ) -> None: ...
    def observation_space(self) -> SpaceSpec: ...
    def action_space(self) -> SpaceSpec: ...
    def reset(self, outputs: Dict[str, np.ndarray], seed: Optional[int] = None) -> None: ...
    def step(self, actions: np.ndarray, outputs: Dict[str, np.ndarray]) -> None: ...
    def step_copy(
        self, actions: np.ndarray
    ) -> Tuple[Any, np.ndarray, np.ndarray, np.ndarray, Dict[str, np.ndarray]]: ...
    def infos(
        self,
    ) -> Tuple[npt.NDArray[np.int8], npt.NDArray[np.float64], npt.NDArray[np.int8], npt.NDArray[np.float64]]: ...
    def cases(self) -> Tuple[List[str], List[int]]: ...

class PolicyCore:
    name: str
    gamma: float
    multiagent: bool
    model: Optional[str]
    def __init__(
        self,
        env: CrowdNavCore,
        policy: str,
        model: Optional[_Path] = None,
        reward_model: Optional[_Path] = None,
        gamma: Optional[float] = None,
        safety_space: float = 0.0,
        lookahead_order: Optional[str] = None,
    ) -> None: ...
    def act(self, env: CrowdNavCore) -> Union[int, Tuple[float, float]]: ...

class ObservedPolicyCore:
    name: str
    gamma: float
    model: Optional[str]
    action: str
    def __init__(
        self,
        policy: str,
        model: Optional[_Path] = None,
        reward_model: Optional[_Path] = None,
        gamma: Optional[float] = None,
        safety_space: float = 0.0,
        lookahead_order: Optional[str] = None,
        action: str = "discrete",
        env: Optional[CrowdNavCore] = None,
        config: Optional[_Path] = None,
        overrides: Optional[Mapping[str, Any]] = None,
    ) -> None: ...
    def act(
        self, robot: np.ndarray, humans: np.ndarray, mask: Optional[np.ndarray] = None
    ) -> Union[int, Tuple[float, float]]: ...
    def act_batch(self, robot: np.ndarray, humans: np.ndarray, mask: Optional[np.ndarray] = None) -> np.ndarray: ...

class GoalPolicyCore:
    name: str
    model: str
    def __init__(self, model: _Path, limits: Optional[Tuple[float, float, float]] = None) -> None: ...
    def layouts_json(self) -> str: ...
    def layout_names(self) -> List[Optional[str]]: ...
    def reset(self) -> None: ...
    def act(self, features: List[float]) -> Tuple[float, float]: ...
    def act_observations(self, observations: List[Tuple[float, float, List[float]]]) -> Tuple[float, float]: ...
    def act_batch(self, features: np.ndarray) -> np.ndarray: ...

class GoalSeekingCore:
    def __init__(
        self,
        map: Optional[_Path] = None,
        action: str = "discrete",
        layout: str = "front3",
        reward: Optional[Mapping[str, float]] = None,
        v_actions: Optional[List[float]] = None,
        omega_actions: Optional[List[float]] = None,
        distance_scale: Optional[float] = None,
        record: bool = False,
    ) -> None: ...
    @staticmethod
    def layout_names() -> List[str]: ...
    @staticmethod
    def reward_defaults() -> List[Tuple[str, float]]: ...
    def observation_space(self) -> SpaceSpec: ...
    def action_space(self) -> SpaceSpec: ...
    def commands(self) -> List[Tuple[float, float]]: ...
    def distance_scale(self) -> float: ...
    def map_name(self) -> str: ...
    def observe(self, layouts_json: str) -> List[Tuple[float, float, List[float]]]: ...
    def render_rgb(self, width: int = 480) -> npt.NDArray[np.uint8]: ...
    def reset(self, seed: Optional[int] = None) -> Tuple[npt.NDArray[np.float32], Dict[str, Any]]: ...
    def step(self, action: Any) -> Tuple[npt.NDArray[np.float32], float, bool, bool, Dict[str, Any]]: ...
    def state(self) -> Dict[str, Any]: ...

def evaluate_json(
    policy: str = "orca",
    model: Optional[_Path] = None,
    reward_model: Optional[_Path] = None,
    episodes: int = 500,
    phase: str = "test",
    config: Optional[_Path] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    threads: Optional[int] = None,
    output: Optional[_Path] = None,
    gamma: Optional[float] = None,
    safety_space: float = 0.0,
    lookahead_order: Optional[str] = None,
) -> str: ...
def train(
    output: _Path,
    policy: Optional[str] = None,
    config: Optional[_Path] = None,
    quick: bool = False,
    seed: Optional[int] = None,
    reward: Optional[str] = None,
    order: Optional[str] = None,
    weights: Optional[str] = None,
    env_config_file: Optional[_Path] = None,
    env_overrides: Optional[Mapping[str, Any]] = None,
    resume: bool = False,
    force: bool = False,
    callback: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> Dict[str, Any]: ...
def bench_sim(humans: int, seconds: float) -> Dict[str, float]: ...
def bench_vec_native(num_envs: int, humans: int, seconds: float, threads: int = 0) -> float: ...
def event_names() -> List[str]: ...
def model_family(path: _Path) -> str: ...
def model_info(path: _Path) -> Tuple[str, str]: ...
def world_seed(seed: int, i: int) -> int: ...
