"""Stable-Baselines3 PPO on the native vector env (64 worlds stepped in Rust).

    python examples/python/sb3_ppo.py [timesteps]     (needs stable-baselines3 and torch)

Prints the success rate on CrowdNav's 500 test cases before and after training.
"""

import sys
import time

import gymnasium as gym
from stable_baselines3 import PPO

import socnav
from socnav.sb3 import CrowdNavSB3VecEnv

steps = int(sys.argv[1]) if len(sys.argv) > 1 else 200_000
venv = CrowdNavSB3VecEnv(64, observation="flat", humans=5)
model = PPO("MlpPolicy", venv, n_steps=128, batch_size=2048, learning_rate=3e-4, gamma=0.99,
            seed=0, verbose=0)


def success_rate(episodes=500):
    env = gym.make("socnav/CrowdNav-v0", observation="flat", humans=5)
    wins = 0
    for case in range(episodes):
        obs, _ = env.reset(options={"phase": "test", "case": case})
        done = False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(int(action))
            done = terminated or truncated
        wins += info["event"] == "reach_goal"
    return wins / episodes


print(f"before training: success {success_rate(100):.2f} on test cases 0-99")
start = time.time()
model.learn(total_timesteps=steps)
print(f"PPO, {steps} env steps in {time.time() - start:.0f} s on {venv.venv.threads} thread(s)")
print(f"after training: success {success_rate():.3f} on CrowdNav's 500 test cases")
