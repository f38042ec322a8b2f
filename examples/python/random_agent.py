"""A random agent on socnav/CrowdNav-v0: the Gymnasium loop, the info dict, test cases.

    python examples/python/random_agent.py
"""

import collections

import gymnasium as gym

import socnav  # noqa: F401  (registers the environments)

env = gym.make("socnav/CrowdNav-v0", humans=5)
env.action_space.seed(0)
events = collections.Counter()
for case in range(100):
    obs, info = env.reset(options={"phase": "test", "case": case})
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        done = terminated or truncated
    events[info["event"]] += 1
print(f"random actions on CrowdNav's test cases 0-99: {dict(events)}")
