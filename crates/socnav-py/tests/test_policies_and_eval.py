"""Policies and evaluation from Python give the CLI's numbers."""

import csv

import gymnasium as gym
import pytest

import socnav


def test_orca_over_the_500_test_cases_gives_the_cli_metrics():
    m = socnav.evaluate(policy="orca", episodes=500)
    assert m["episodes"] == 500
    assert round(m["success_rate"], 3) == 0.426
    assert round(m["collision_rate"], 3) == 0.568
    assert round(m["nav_time"], 2) == 10.86


def outcomes(path):
    with open(path) as f:
        return [row["outcome"] for row in csv.DictReader(f)]


def drive(policy_of, episodes):
    env = gym.make("socnav/CrowdNav-v0")
    policy = policy_of(env)
    out = []
    for k in range(episodes):
        env.reset(options={"phase": "test", "case": k})
        done = False
        while not done:
            _, _, term, trunc, info = env.step(policy.act(env))
            done = term or trunc
        out.append(info["event"])
    return out


def test_the_shipped_sarl_through_load_policy_gives_the_cli_outcomes_case_for_case(root, tmp_path):
    model = root / "models" / "sarl.safetensors"
    if not model.exists():
        pytest.skip("models/sarl.safetensors not in this checkout")
    socnav.evaluate(policy="sarl", model=model, episodes=50, output=tmp_path / "eval")
    cli = outcomes(tmp_path / "eval" / "episodes.csv")
    py = drive(lambda env: socnav.load_policy(model, env), 50)
    assert py == cli
    assert py.count("reach_goal") >= 45


def test_orca_acting_in_python_matches_the_evaluation_case_for_case(tmp_path):
    socnav.evaluate(policy="orca", episodes=30, output=tmp_path / "orca")
    cli = outcomes(tmp_path / "orca" / "episodes.csv")
    assert drive(lambda env: socnav.Policy("orca", env=env), 30) == cli


def test_policy_errors_name_the_keyword(root):
    env = gym.make("socnav/CrowdNav-v0")
    with pytest.raises(ValueError, match="model: policy sarl needs a model file"):
        socnav.Policy("sarl", env=env)
    with pytest.raises(ValueError, match="unknown policy `rvo`"):
        socnav.Policy("rvo", env=env)
    with pytest.raises(ValueError, match="safety_space"):
        socnav.Policy("orca", env=env, safety_space=-1.0)
    with pytest.raises(ValueError, match="episodes"):
        socnav.evaluate(episodes=0)
    with pytest.raises(ValueError):
        socnav.load_policy(root / "README.md", env)
