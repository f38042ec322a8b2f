"""Policies acting on observations alone (no env): crowd policies on the dict observation,
goal-seeking controllers on the GoalSeeking-v0 features or raw readings."""

import gymnasium as gym
import numpy as np
import pytest

import socnav


@pytest.fixture
def sarl(root):
    model = root / "models" / "sarl.safetensors"
    if not model.exists():
        pytest.skip("models/sarl.safetensors not in this checkout")
    return socnav.load_policy(model)


def test_sarl_acting_on_observations_alone_reaches_the_goal_and_mostly_agrees_with_the_env_plan(sarl):
    # Without the env the look-ahead lets each human keep its velocity; in the env it uses
    # the humans' ORCA plan. The two differ only where the humans turn.
    env = gym.make("socnav/CrowdNav-v0")
    agree = total = reached = 0
    for case in range(10):
        obs, _ = env.reset(options={"phase": "test", "case": case})
        done = False
        while not done:
            a = sarl.act(obs)
            assert isinstance(a, int) and 0 <= a < 81
            agree += a == sarl.act(env)
            total += 1
            obs, _, term, trunc, info = env.step(a)
            done = term or trunc
        reached += info["event"] == "reach_goal"
    assert reached == 10
    assert agree / total > 0.8, agree / total


def test_act_batch_equals_act_row_by_row_on_a_vector_env_observation(sarl):
    vec = gym.make_vec("socnav/CrowdNav-v0", num_envs=6, vectorization_mode="vector_entry_point", humans=7)
    obs, _ = vec.reset(seed=11)
    for _ in range(3):
        batch = sarl.act_batch(obs)
        assert batch.dtype == np.int64 and batch.shape == (6,)
        assert list(batch) == [sarl.act({k: v[i] for k, v in obs.items()}) for i in range(6)]
        obs, *_ = vec.step(batch)


def test_a_model_gives_its_own_kinematics_and_orca_returns_commands(root):
    orca = socnav.Policy("orca")
    assert orca.action == "continuous"
    env = gym.make("socnav/CrowdNav-v0")
    obs, _ = env.reset(seed=0)
    vx, vy = orca.act(obs)
    assert np.hypot(vx, vy) <= 1.0 + 1e-9
    orca_discrete = socnav.Policy("orca", action="discrete")
    with pytest.raises(ValueError, match="not one of CrowdNav's discrete actions"):
        orca_discrete.act(obs)
    unicycle = socnav.Policy("linear", kinematics="unicycle")
    v, r = unicycle.act(obs)
    assert v >= 0.0


def test_bad_observations_raise_value_errors_naming_the_field(sarl):
    env = gym.make("socnav/CrowdNav-v0")
    obs, _ = env.reset(seed=0)
    bad = dict(obs, robot=obs["robot"][:8])
    with pytest.raises(ValueError, match="robot"):
        sarl.act(bad)
    bad = dict(obs, humans=obs["humans"].copy())
    bad["humans"][0, 4] = -0.3
    with pytest.raises(ValueError, match=r"humans\[0\].radius"):
        sarl.act(bad)
    bad = dict(obs, humans_mask=np.full_like(obs["humans_mask"], 0.5))
    with pytest.raises(ValueError, match="humans_mask"):
        sarl.act(bad)
    rotated = gym.make("socnav/CrowdNav-v0", observation="rotated")
    robs, _ = rotated.reset(seed=0)
    with pytest.raises(ValueError, match="rotated observation"):
        sarl.act(robs)
    with pytest.raises(ValueError, match="dict observation"):
        sarl.act(np.zeros(9))
    with pytest.raises(TypeError, match="env="):
        socnav.Policy(env, "orca")


# `socnav goal eval --policy P --model models/goal-P.safetensors --map maps/cluttered.toml
#  --episodes 40 --seed 0 --show-failures 40` lists these failed seeds.
CLI_FAILED_SEEDS = {"dqn": {4, 12, 15, 16, 18, 21}, "sl": {12, 13, 20, 25}}


def drive_goal(policy, acting, episodes=40):
    env = gym.make("socnav/GoalSeeking-v0", map="maps/cluttered.toml", action="continuous",
                   layout=policy.layout_names[0])
    failed = set()
    for seed in range(episodes):
        obs, _ = env.reset(seed=seed)
        policy.reset()
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(acting(env, obs))
            done = term or trunc
        if info["outcome"] != "reached":
            failed.add(seed)
    return failed


def test_goal_dqn_on_env_observations_fails_on_the_cli_evaluation_seeds(root, monkeypatch):
    monkeypatch.chdir(root)
    dqn = socnav.load_policy("models/goal-dqn.safetensors")
    assert isinstance(dqn, socnav.GoalPolicy) and dqn.name == "dqn"
    assert dqn.layout_names == ["front3"]
    assert drive_goal(dqn, lambda env, obs: dqn.act(obs)) == CLI_FAILED_SEEDS["dqn"]


def test_goal_sl_ensemble_on_raw_readings_fails_on_the_cli_evaluation_seeds(root, monkeypatch):
    monkeypatch.chdir(root)
    sl = socnav.load_policy("models/goal-sl.safetensors")
    assert sl.name == "sl" and sl.layout_names == ["fan6", "fan12"]
    env = gym.make("socnav/GoalSeeking-v0", map="maps/cluttered.toml", layout="fan6")
    obs, _ = env.reset(seed=0)
    with pytest.raises(ValueError, match="2 sensor layouts"):
        sl.act(obs)
    failed = drive_goal(sl, lambda env, obs: sl.act_observations(env.unwrapped.observe(sl)))
    assert failed == CLI_FAILED_SEEDS["sl"]


def test_goal_act_batch_keeps_one_history_per_row_and_bad_input_is_named(root, monkeypatch):
    monkeypatch.chdir(root)
    dqn = socnav.load_policy("models/goal-dqn.safetensors")
    env = gym.make("socnav/GoalSeeking-v0", map="maps/cluttered.toml", layout="front3")
    obs = np.stack([env.reset(seed=s)[0] for s in range(3)])
    batch = dqn.act_batch(obs)
    dqn.reset()
    assert batch.shape == (3, 2)
    fresh = [socnav.load_policy("models/goal-dqn.safetensors").act(row) for row in obs]
    assert np.allclose(batch, np.array(fresh))
    with pytest.raises(ValueError, match="expected 10"):
        dqn.act(obs[0][:9])
    with pytest.raises(ValueError, match="limits"):
        socnav.GoalPolicy("models/goal-dqn.safetensors", limits=(1.0, 0.0, 2.0))
    with pytest.raises(ValueError, match="not a goal-seeking controller"):
        socnav.load_policy(root / "README.md")
