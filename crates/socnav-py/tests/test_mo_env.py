"""The MO-Gymnasium env: the reward vector, `mo_gymnasium.make` and its wrappers."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import socnav

mo_gym = pytest.importorskip("mo_gymnasium")


def test_mo_env_returns_the_named_reward_vector_and_passes_the_checker_under_linear_reward():
    env = mo_gym.make("socnav/mo-crowdnav-v0")
    assert env.unwrapped.reward_space.shape == (len(socnav.OBJECTIVES),)
    obs, _ = env.reset(seed=1)
    total = np.zeros(5)
    for _ in range(200):
        obs, vec, term, trunc, info = env.step(env.action_space.sample())
        assert vec.shape == (5,) and vec.dtype == np.float32
        assert env.unwrapped.reward_space.contains(vec)
        assert vec[socnav.OBJECTIVES.index("time")] == pytest.approx(-0.25)
        total += vec
        if term or trunc:
            break
    weights = np.array([1.0, 1.0, 1.0, 0.0, 0.0], dtype=np.float32)
    linear = mo_gym.wrappers.LinearReward(mo_gym.make("socnav/mo-crowdnav-v0"), weight=weights)
    check_env(linear.unwrapped if False else linear, skip_render_check=True)
    linear.reset(seed=1)
    _, r, *_ = linear.step(0)
    assert np.isscalar(r) or np.ndim(r) == 0


def test_mo_record_episode_statistics_sums_the_vector():
    env = mo_gym.wrappers.MORecordEpisodeStatistics(mo_gym.make("socnav/mo-crowdnav-v0", time_limit=3), gamma=0.9)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, info = env.step(0)
        done = term or trunc
    assert info["episode"]["r"].shape == (5,)
