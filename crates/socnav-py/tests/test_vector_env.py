"""The native vector env: make_vec, both autoreset modes, N single envs, thread counts."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import socnav
from socnav import _socnav


def rollout(venv, steps, seed=0):
    obs, _ = venv.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs["robot"].copy()]
    rewards, dones = [], []
    for _ in range(steps):
        a = rng.integers(0, 81, size=venv.num_envs)
        obs, r, term, trunc, info = venv.step(a)
        out.append(obs["robot"].copy())
        rewards.append(r)
        dones.append(term | trunc)
    return np.array(out), np.array(rewards), np.array(dones)


def test_make_vec_uses_the_native_vector_env_and_steps():
    venv = gym.make_vec("socnav/CrowdNav-v0", num_envs=8, vectorization_mode="vector_entry_point", time_limit=4)
    assert isinstance(venv, socnav.CrowdNavVectorEnv)
    obs, info = venv.reset(seed=0)
    assert obs["robot"].shape == (8, 9) and obs["humans"].shape == (8, 5, 5)
    assert venv.observation_space.contains(obs)
    traj, rewards, dones = rollout(venv, 40)
    assert dones.any(), "a 4 s time limit ends episodes within 40 steps"


def test_same_results_for_one_and_two_threads_and_n_not_divisible():
    a = rollout(socnav.CrowdNavVectorEnv(67, threads=1, time_limit=6), 60, seed=5)
    b = rollout(socnav.CrowdNavVectorEnv(67, threads=2, time_limit=6), 60, seed=5)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_env_matches_n_single_envs_in_both_autoreset_modes(mode):
    n, steps = 4, 50
    venv = socnav.CrowdNavVectorEnv(n, time_limit=3, autoreset_mode=mode)
    singles = [socnav.CrowdNavEnv(time_limit=3) for _ in range(n)]
    vobs, _ = venv.reset(seed=11)
    sobs = [e.reset(seed=_socnav.world_seed(11, i))[0] for i, e in enumerate(singles)]
    pending = [False] * n
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(steps):
        a = rng.integers(0, 81, size=n)
        vobs, vr, vterm, vtrunc, info = venv.step(a)
        for i, e in enumerate(singles):
            if pending[i]:
                # NEXT_STEP: this step resets world i and ignores its action.
                o, _ = e.reset()
                r, term, trunc = 0.0, False, False
                pending[i] = False
            else:
                o, r, term, trunc, _ = e.step(int(a[i]))
                if term or trunc:
                    ended += 1
                    if mode == AutoresetMode.NEXT_STEP:
                        pending[i] = True
                    else:
                        np.testing.assert_array_equal(info["final_obs"]["robot"][i], o["robot"])
                        assert info["_final_obs"][i]
                        o, _ = e.reset()
            np.testing.assert_array_equal(vobs["robot"][i], o["robot"])
            np.testing.assert_array_equal(vobs["humans"][i], o["humans"])
            assert vr[i] == pytest.approx(r, abs=0) and vterm[i] == term and vtrunc[i] == trunc
    assert ended > 0


def test_bad_vector_arguments_raise_value_errors():
    with pytest.raises(ValueError, match="num_envs"):
        socnav.CrowdNavVectorEnv(0)
    with pytest.raises(ValueError, match="autoreset"):
        socnav.CrowdNavVectorEnv(2, autoreset_mode="later")
    venv = socnav.CrowdNavVectorEnv(2)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="outside the discrete action space"):
        venv.step(np.array([0, 99]))


@pytest.mark.parametrize("observation", ["dict", "rotated", "flat"])
def test_one_call_copy_step_equals_the_buffer_step(observation):
    # copy=True (next-step autoreset) builds the whole step in one Rust call; copy=False
    # reads the shared output buffers: the values, dtypes and shapes must agree, resets
    # included (a 3 s time limit ends episodes within the 40 steps).
    fast = socnav.CrowdNavVectorEnv(5, observation=observation, time_limit=3)
    slow = socnav.CrowdNavVectorEnv(5, observation=observation, time_limit=3, copy=False)
    fast.reset(seed=3)
    slow.reset(seed=3)
    rng = np.random.default_rng(1)
    resets = 0
    for _ in range(40):
        a = rng.integers(0, 81, size=5)
        f, s = fast.step(a), slow.step(a)
        fo, so = f[0], s[0]
        if isinstance(so, dict):
            assert fo.keys() == so.keys()
            for k in fo:
                assert fo[k].dtype == so[k].dtype and fo[k].shape == so[k].shape
                np.testing.assert_array_equal(fo[k], so[k])
        else:
            assert fo.dtype == so.dtype and fo.shape == so.shape
            np.testing.assert_array_equal(fo, so)
        for x, y in zip(f[1:4], s[1:4]):
            assert x.dtype == y.dtype
            np.testing.assert_array_equal(x, y)
        assert f[4].keys() == s[4].keys()
        for k in f[4]:
            assert f[4][k].dtype == s[4][k].dtype
            np.testing.assert_array_equal(f[4][k], s[4][k])
        resets += int((f[4]["event"] < 0).sum())
    assert resets > 0, "the comparison covers autoresets"
    assert fast.observation_space.contains(fo)

