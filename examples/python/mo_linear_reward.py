"""MO-Gymnasium: the named reward vector of socnav/mo-crowdnav-v0, summed per episode, and
a LinearReward scalarisation.

    python examples/python/mo_linear_reward.py        (needs mo-gymnasium)
"""

import mo_gymnasium as mo_gym
import numpy as np

import socnav

env = mo_gym.make("socnav/mo-crowdnav-v0", humans=5)
print("objectives:", socnav.OBJECTIVES, "reward_space:", env.unwrapped.reward_space)
orca = socnav.Policy("orca", env=env)
totals = []
for case in range(20):
    env.reset(options={"phase": "test", "case": case})
    total, done = np.zeros(len(socnav.OBJECTIVES)), False
    while not done:
        _, vec, terminated, truncated, info = env.step(orca.act(env))
        total += vec
        done = terminated or truncated
    totals.append(total)
print("mean reward vector of ORCA over test cases 0-19:", np.round(np.mean(totals, axis=0), 3))

weights = np.array([1.0, 1.0, 1.0, 0.0, 0.0], dtype=np.float32)  # collision + discomfort + goal
linear = mo_gym.wrappers.LinearReward(mo_gym.make("socnav/mo-crowdnav-v0"), weight=weights)
obs, _ = linear.reset(seed=0)
ret, done = 0.0, False
while not done:
    obs, r, terminated, truncated, info = linear.step(linear.action_space.sample())
    ret += r
    done = terminated or truncated
print(f"LinearReward {weights.tolist()}: random episode return {ret:.3f}, vector {info['vector_reward']}")
