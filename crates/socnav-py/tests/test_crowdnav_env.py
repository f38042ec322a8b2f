"""The single CrowdNav env: Gymnasium's checker, CrowdNav's test cases, keywords and errors."""

import json

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import socnav


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"observation": "rotated"},
        {"observation": "flat", "humans": 10},
        {"action": "continuous"},
        {"kinematics": "unicycle", "observation": "rotated"},
        {"render_mode": "rgb_array"},
    ],
)
def test_gymnasium_env_checker_passes(kwargs):
    env = gym.make("socnav/CrowdNav-v0", **kwargs)
    check_env(env.unwrapped, skip_render_check="render_mode" not in kwargs)


def test_reset_to_test_case_0_gives_the_cli_scene(data):
    ref = json.loads((data / "test_case_0.json").read_text())
    env = gym.make("socnav/CrowdNav-v0")
    obs, info = env.reset(options={"phase": "test", "case": 0})
    assert info == {"phase": "test", "case": 0, "case_seed": 1000, "scenario": "circle_crossing"}
    px, py, vx, vy, theta = ref["frame0"]["robot"]
    np.testing.assert_allclose(obs["robot"][[0, 1, 2, 3, 8]], [px, py, vx, vy, theta], rtol=0, atol=1e-6)
    humans = np.array(ref["frame0"]["humans"])
    np.testing.assert_allclose(obs["humans"][: len(humans), :4], humans, rtol=0, atol=1e-5)
    assert obs["humans_mask"].tolist() == [1.0] * len(humans)
    # The float64 state is exactly the CLI's.
    state = env.unwrapped.state()
    assert [h[:2] for h in state["humans"]] == [h[:2] for h in ref["frame0"]["humans"]]


def test_same_seed_same_trajectory_and_terminated_truncated_apart():
    def run(seed):
        env = gym.make("socnav/CrowdNav-v0", time_limit=5)
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        traj = [obs["robot"].copy()]
        for _ in range(100):
            obs, r, term, trunc, info = env.step(env.action_space.sample())
            traj.append(obs["robot"].copy())
            if term or trunc:
                break
        return np.array(traj), term, trunc, info

    a, b = run(3), run(3)
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1:] == b[1:]
    term, trunc, info = a[1], a[2], a[3]
    assert term != trunc
    if trunc:
        assert info["event"] == "timeout"
    assert set(info["reward_vector"]) == set(socnav.OBJECTIVES)


def test_lookahead_gives_81_next_observations_without_moving_the_world():
    env = gym.make("socnav/CrowdNav-v0")
    obs, _ = env.reset(options={"phase": "test", "case": 1})
    before = env.unwrapped.state()
    nxt, rewards, term, trunc = env.unwrapped.lookahead()
    assert nxt["robot"].shape == (81, 9) and nxt["humans"].shape == (81, 5, 5)
    assert rewards.shape == term.shape == trunc.shape == (81,)
    assert env.unwrapped.state() == before
    # The look-ahead of action k is the step of action k.
    k = 17
    obs2, reward, *_ = env.step(k)
    np.testing.assert_allclose(obs2["robot"], nxt["robot"][k], atol=1e-6)
    np.testing.assert_allclose(obs2["humans"], nxt["humans"][k], atol=1e-6)
    assert reward == pytest.approx(rewards[k])


def test_rgb_array_frames_show_the_episode():
    env = gym.make("socnav/CrowdNav-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0


def test_config_file_and_keywords_set_the_same_world(tmp_path):
    cfg = tmp_path / "env.toml"
    env = socnav.CrowdNavEnv(humans=7, time_limit=30)
    cfg.write_text(env.config_toml())
    from_file = socnav.CrowdNavEnv(config=str(cfg))
    assert from_file.config_toml() == env.config_toml()
    assert from_file.observation_space["humans"].shape == (7, 5)


@pytest.mark.parametrize(
    "kwargs, exc, words",
    [
        ({"humans": -1}, ValueError, "sim.human_num"),
        ({"humans": "ten"}, ValueError, "integer"),
        ({"speed": 3}, ValueError, "`speed`"),
        ({"visible": True}, ValueError, "humans.visible, robot.visible"),
        ({"time_step": 0.0}, ValueError, "env.time_step"),
        ({"scenario": "spiral"}, ValueError, "spiral"),
        ({"observation": "pixels"}, ValueError, "observation: unknown observation `pixels`"),
        ({"action": "joystick"}, ValueError, "allowed discrete, continuous"),
        ({"max_humans": 2}, ValueError, "max_humans"),
        ({"render_mode": "human"}, ValueError, "render_mode"),
        ({"config": "/no/such/file.toml"}, OSError, "/no/such/file.toml"),
    ],
)
def test_bad_keywords_raise_clear_exceptions(kwargs, exc, words):
    with pytest.raises(exc, match=None) as e:
        socnav.CrowdNavEnv(**kwargs)
    assert words in str(e.value), str(e.value)


def test_bad_files_actions_and_order_raise_clear_exceptions(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[sim]\nhuman_num = 'x'\n")
    with pytest.raises(ValueError, match="human_num"):
        socnav.CrowdNavEnv(config=str(bad))
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\x00\xff" * 10)
    with pytest.raises(ValueError):
        socnav.CrowdNavEnv(config=str(binary))
    env = socnav.CrowdNavEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="outside the discrete action space"):
        env.step(81)
    with pytest.raises(ValueError):
        env.step(-1)
    with pytest.raises(ValueError, match="unknown"):
        env.reset(options={"cases": 3})
    cont = socnav.CrowdNavEnv(action="continuous")
    cont.reset(seed=0)
    with pytest.raises(ValueError, match="non-finite"):
        cont.step(np.array([np.nan, 0.0], dtype=np.float32))
