"""`socnav/GoalSeeking-v0`: Gymnasium's checker, the library's episodes step for step,
seeds, termination against truncation, TOML and ROS map_server maps, and the errors."""

import json

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import socnav

# A room without moving obstacles and a 2 s time limit: standing still times out.
STILL_ROOM = """
name = "still"
[robot]
time_limit = 2.0
[bounds]
min = [0.0, 0.0]
max = [6.0, 4.0]
[start]
min = [0.5, 0.5]
max = [1.5, 3.5]
[goal]
min = [4.5, 0.5]
max = [5.5, 3.5]
"""


def make(root, name="open.toml", **kwargs):
    return gym.make("socnav/GoalSeeking-v0", map=root / "maps" / name, **kwargs)


@pytest.mark.parametrize(
    "name, kwargs",
    [
        ("open.toml", {}),
        ("open.toml", {"action": "continuous"}),
        ("cluttered.toml", {"layout": "fan6", "reward": {"progress": 0.0}}),
        ("lab.toml", {"action": "continuous", "layout": "ring12"}),
        ("corridor.toml", {"v_actions": [0.3, 0.8], "omega_actions": [-1.0, 0.0, 1.0]}),
        ("cluttered.toml", {"render_mode": "rgb_array"}),
    ],
)
def test_gymnasium_env_checker_passes(root, name, kwargs):
    env = make(root, name, **kwargs)
    check_env(env.unwrapped, skip_render_check="render_mode" not in kwargs)


def test_rgb_array_frames_show_the_robot_the_goal_and_its_trail(root):
    env = make(root, "cluttered.toml", render_mode="rgb_array")
    env.reset(seed=3)
    first = env.render()
    assert first.shape == (480, 480, 3) and first.dtype == np.uint8
    robot_yellow = np.all(first == [240, 180, 0], axis=-1)
    goal_red = np.all(first == [214, 39, 40], axis=-1)
    assert robot_yellow.sum() > 20 and goal_red.sum() > 20
    for _ in range(10):
        env.step(env.action_space.n - 3)  # fast, straight on
    later = env.render()
    moved = np.all(later == [240, 180, 0], axis=-1)
    assert not np.array_equal(moved, robot_yellow)
    plain = make(root, "open.toml")
    plain.reset(seed=0)
    assert plain.render() is None


def test_spaces_follow_the_layout_and_the_action_set(root):
    env = make(root).unwrapped
    assert env.observation_space.shape == (4 + 2 * 3,)
    assert env.observation_space.dtype == np.float32
    assert env.action_space == gym.spaces.Discrete(15)
    assert env.commands[0] == (0.2, -2.0) and env.commands[-1] == (1.0, 2.0)
    env = make(root, layout="fan12", v_actions=[0.5], omega_actions=[-1, 1]).unwrapped
    assert env.observation_space.shape == (4 + 2 * 12,)
    assert env.commands == [(0.5, -1.0), (0.5, 1.0)]
    env = make(root, action="continuous").unwrapped
    box = env.action_space
    assert isinstance(box, gym.spaces.Box) and box.shape == (2,)
    np.testing.assert_array_equal(box.low, [0.0, -2.0])
    np.testing.assert_array_equal(box.high, [1.0, 2.0])
    assert socnav.goal.LAYOUTS == ("front3", "around6", "fan6", "fan12", "ring12")
    assert socnav.goal.REWARD_DEFAULTS["collision"] == -10.0
    assert len(socnav.goal.REWARD_DEFAULTS) == 8


def test_episodes_equal_the_librarys_step_for_step(root, data):
    """tests/data/goal_episodes.json: socnav_env::GoalSeekingEnv's own episodes (written by
    tests/data/goal_fixture), every observation bit for bit and every reward exactly."""
    ref = json.loads((data / "goal_episodes.json").read_text())
    outcomes = set()
    for ep in ref["episodes"]:
        env = gym.make("socnav/GoalSeeking-v0", map=root / ep["map"], action=ep["action"])
        obs, info = env.reset(seed=ep["seed"])
        assert info == {"episode": ep["episode"]}
        np.testing.assert_array_equal(obs, np.array(ep["obs0"], dtype=np.float32))
        assert env.unwrapped.state()["goal"] == ep["goal"]
        for k, s in enumerate(ep["steps"]):
            action = s["action"] if ep["action"] == "discrete" else np.array(s["action"])
            obs, reward, terminated, truncated, info = env.step(action)
            where = f"{ep['map']} step {k}"
            assert reward == s["reward"], where
            assert (terminated, truncated) == (s["terminated"], s["truncated"]), where
            if "obs" not in s:  # long episodes record the full step now and then
                continue
            np.testing.assert_array_equal(obs, np.array(s["obs"], dtype=np.float32), err_msg=where)
            assert info["outcome"] == s["outcome"], where
            assert info["travelled"] == s["travelled"], where
            assert info["min_reading"] == s["min_reading"], where
            assert list(info["command"]) == s["command"], where
            assert env.unwrapped.state()["pose"] == s["pose"], where
        assert terminated or truncated
        outcomes.add(info["outcome"])
    # Discrete and continuous, TOML and map_server walls, and every way an episode ends.
    assert {ep["action"] for ep in ref["episodes"]} == {"discrete", "continuous"}
    assert "maps/lab.toml" in {ep["map"] for ep in ref["episodes"]}
    assert outcomes == {"reached", "collision", "timeout"}


def test_same_seed_same_trajectory_and_next_seeds_continue(root):
    def run(seed, action="discrete"):
        env = make(root, "cluttered.toml", action=action)
        obs, info = env.reset(seed=seed)
        env.action_space.seed(seed)
        traj, rewards, infos = [obs], [], []
        for _ in range(500):
            obs, r, term, trunc, info = env.step(env.action_space.sample())
            traj.append(obs)
            rewards.append(r)
            infos.append(info)
            if term or trunc:
                break
        return np.array(traj), rewards, infos, env.unwrapped.state()

    for action in ("discrete", "continuous"):
        a, b = run(11, action), run(11, action)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:] == b[1:]
    assert not np.array_equal(run(11)[0][0], run(12)[0][0])

    env = make(root)
    assert env.reset()[1] == {"episode": 0}
    first, info = env.reset(seed=100)
    assert info == {"episode": 100}
    assert env.reset()[1] == {"episode": 101}
    np.testing.assert_array_equal(env.reset(seed=100)[0], first)
    assert env.reset(seed=2**64 - 1)[1] == {"episode": 2**64 - 1}
    assert env.reset()[1] == {"episode": 0}


def test_terminated_is_goal_or_collision_and_truncated_the_time_limit(root, tmp_path):
    path = tmp_path / "still.toml"
    path.write_text(STILL_ROOM)
    env = gym.make("socnav/GoalSeeking-v0", map=path, v_actions=[0.0], omega_actions=[0.0])
    env.reset(seed=0)
    for k in range(1, 11):
        obs, reward, terminated, truncated, info = env.step(0)
        assert info["travelled"] == 0.0 and info["command"] == (0.0, 0.0)
        assert info["collider"] is None and info["collider_index"] is None
        assert info["min_reading"] > 0.0
        if k < 10:
            assert (terminated, truncated, info["outcome"]) == (False, False, "running")
    # 10 steps of 0.2 s: the 2 s time limit.
    assert (terminated, truncated, info["outcome"]) == (False, True, "timeout")
    assert reward < -1.0  # the timeout's -2
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)

    # Full speed ahead in the open room ends in a collision or at the goal, terminated.
    env = make(root, v_actions=[1.0], omega_actions=[0.0])
    for seed in range(5):
        env.reset(seed=seed)
        while True:
            _, reward, terminated, truncated, info = env.step(0)
            if terminated or truncated:
                break
        assert terminated and not truncated
        assert info["outcome"] in ("collision", "reached")
        if info["outcome"] == "collision":
            assert info["collider"] in ("wall", "obstacle", "dynamic")
            assert (info["collider_index"] is None) == (info["collider"] == "wall")
            assert reward < -5.0
        else:
            assert reward > 5.0


def test_toml_and_ros_map_server_maps_load(root, tmp_path):
    # A TOML map, and maps/lab.toml, whose walls come from the ROS map_server map
    # maps/ros/lab.yaml + lab.pgm (`static_map`).
    for name in ("open.toml", "lab.toml"):
        env = make(root, name)
        obs, _ = env.reset(seed=1)
        assert env.observation_space.contains(obs)
    assert make(root, "lab.toml").unwrapped.core.map_name() == "lab"
    # A map of one's own around the same map_server YAML, by absolute path.
    own = tmp_path / "mine.toml"
    yaml = (root / "maps" / "ros" / "lab.yaml").as_posix()
    own.write_text(
        f'name = "mine"\nstatic_map = "{yaml}"\n'
        "[start]\nmin = [0.8, 0.8]\nmax = [2.5, 7.0]\n"
        "[goal]\nmin = [7.5, 0.8]\nmax = [9.0, 5.5]\n"
    )
    env = gym.make("socnav/GoalSeeking-v0", map=str(own))
    obs, _ = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    # The bare YAML is an occupancy image without start or goal: refused, saying how.
    refused = r"lab\.yaml is a ROS map_server YAML.*static_map = \"lab\.yaml\""
    with pytest.raises(ValueError, match=refused):
        make(root, "ros/lab.yaml")


def test_bad_map_raises_naming_the_file(root, tmp_path):
    missing = tmp_path / "nowhere.toml"
    with pytest.raises(OSError, match="nowhere.toml.*TOML"):
        gym.make("socnav/GoalSeeking-v0", map=missing)
    broken = tmp_path / "broken.toml"
    broken.write_text("name = \n")
    with pytest.raises(ValueError, match="broken.toml.*TOML file"):
        gym.make("socnav/GoalSeeking-v0", map=broken)
    bad_field = tmp_path / "bad_field.toml"
    bad_field.write_text(STILL_ROOM.replace("[4.5, 0.5]", "[4.5, -9.0]"))
    with pytest.raises(ValueError, match="bad_field.toml.*goal"):
        gym.make("socnav/GoalSeeking-v0", map=bad_field)
    # A map whose map_server YAML is missing names the YAML.
    orphan = tmp_path / "orphan.toml"
    orphan.write_text('static_map = "gone.yaml"\n' + STILL_ROOM)
    with pytest.raises(OSError, match="gone.yaml"):
        gym.make("socnav/GoalSeeking-v0", map=orphan)
    with pytest.raises(ValueError, match="map: required.*TOML.*map_server"):
        gym.make("socnav/GoalSeeking-v0")


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"action": "jump"}, r"action.*jump.*discrete, continuous"),
        ({"layout": "front9"}, r"layout.*front9.*front3, around6, fan6, fan12, ring12"),
        ({"reward": {"alpah": 0.1}}, r"reward.*alpah"),
        ({"reward": {"beta": 0.0}}, r"reward.*beta"),
        ({"reward": {"goal": "big"}}, r"reward.*goal"),
        ({"reward": [1.0]}, r"reward"),
        ({"v_actions": []}, r"v_actions x omega_actions.*1..=256"),
        ({"omega_actions": [float("nan")]}, r"v_actions x omega_actions"),
        ({"distance_scale": -1.0}, r"distance_scale.*> 0"),
        ({"speed": 3}, r"unknown keyword.*speed"),
        ({"render_mode": "ansi"}, r"render_mode.*ansi"),
    ],
)
def test_bad_keyword_raises_value_error_naming_it(root, kwargs, match):
    with pytest.raises(ValueError, match=match):
        make(root, **kwargs)


def test_bad_actions_and_resets_raise(root):
    env = make(root)
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.state()
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action 15 is outside"):
        env.step(15)
    with pytest.raises(ValueError, match="action"):
        env.step(-1)
    with pytest.raises(ValueError, match="reset options"):
        env.reset(options={"case": 1})
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=2**64)
    env = make(root, action="continuous")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="non-finite"):
        env.step(np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match="2"):
        env.step(np.array([0.5, 0.0, 1.0]))
    # Outside the box is clamped to the map's drive limits, as the library does.
    _, _, _, _, info = env.step(np.array([9.0, -9.0], dtype=np.float32))
    assert info["command"] == (1.0, -2.0)


def test_registered_and_wrappable(root):
    assert "socnav/GoalSeeking-v0" in gym.registry
    assert socnav.GoalSeekingEnv is socnav.goal.GoalSeekingEnv
    env = make(root, max_episode_steps=3)
    env.reset(seed=5)
    flags = [env.step(2)[3] for _ in range(3)]
    assert flags == [False, False, True]
