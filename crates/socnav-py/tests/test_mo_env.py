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


def test_a_sarl_f_reward_model_gives_the_learned_scalar_reward(root):
    model = root / "models" / "sarl_f-10-reward.safetensors"
    if not model.exists():
        pytest.skip("models/sarl_f-10-reward.safetensors not in this checkout")
    env = socnav.CrowdNavEnv(humans=10, reward_model=str(model), objective_order="collision,discomfort,goal")
    env.reset(options={"phase": "test", "case": 0})
    _, r, _, _, info = env.step(0)
    assert isinstance(r, float) and r != info["crowdnav_reward"]
    mo = socnav.MOCrowdNavEnv(humans=10, reward_model=str(model))
    mo.reset(options={"phase": "test", "case": 0})
    _, vec, _, _, info2 = mo.step(0)
    assert info2["scalar_reward"] == r and vec.shape == (5,)
    with pytest.raises(ValueError, match="objective_order"):
        socnav.CrowdNavEnv(humans=10, reward_model=str(model), objective_order="goal,collision")
    with pytest.raises(ValueError, match="only used with reward_model"):
        socnav.CrowdNavEnv(objective_order="goal,collision")
    with pytest.raises(ValueError, match="reward_model"):
        socnav.CrowdNavEnv(reward_model=str(root / "README.md"))
