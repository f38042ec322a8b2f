"""PPO from RLlib on ``socnav/CrowdNav-v0`` through socnav's native vector env
(``gym_env_vectorize_mode=VECTOR_ENTRY_POINT``: each env runner steps its worlds in Rust on
threads), with settings that fit 2 CPUs (RLlib's PPO defaults ask for 3: two env runners
and the driver). Prints the learning curve (mean episode return per iteration) and, at the
end, the greedy policy's success rate on CrowdNav's first test cases, and writes both to
``--output`` as JSON.

Needs ``pip install "ray[rllib]" torch`` and the socnav package (not in CI).

    python examples/python/rllib_ppo.py --timesteps 200000 --output runs/rllib-ppo.json
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import ray
import torch
from ray.rllib.algorithms.ppo import PPOConfig
from ray.rllib.core.columns import Columns

import socnav  # noqa: F401  (registers socnav/CrowdNav-v0 in this process)

# "socnav:" makes each env runner import socnav (registering the env) before gym.make_vec.
ENV = "socnav:socnav/CrowdNav-v0"
ENV_CONFIG = {"humans": 5, "observation": "flat"}


def greedy_success(module, cases: int) -> dict:
    """The greedy policy (argmax of the action logits) on CrowdNav's test cases 0..cases-1."""
    env = gym.make("socnav/CrowdNav-v0", **ENV_CONFIG)
    events = {}
    for k in range(cases):
        obs, _ = env.reset(options={"phase": "test", "case": k})
        done = False
        while not done:
            with torch.no_grad():
                out = module.forward_inference({Columns.OBS: torch.as_tensor(obs[None])})
            action = int(torch.argmax(out[Columns.ACTION_DIST_INPUTS][0]))
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        events[info["event"]] = events.get(info["event"], 0) + 1
    return {"cases": cases, "events": events, "success_rate": events.get("reach_goal", 0) / cases}


def write(path: Path, record: dict) -> None:
    """Writes `record` as JSON atomically (the curve so far after every iteration)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(record, indent=2) + "\n")
    tmp.replace(path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--timesteps", type=int, default=200_000)
    ap.add_argument("--envs-per-runner", type=int, default=32)
    ap.add_argument("--test-cases", type=int, default=100)
    ap.add_argument("--output", type=Path, default=Path("rllib-ppo.json"))
    args = ap.parse_args()

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    config = (
        PPOConfig()
        .environment(ENV, env_config=ENV_CONFIG)
        .env_runners(
            num_env_runners=1,  # one runner process (1 CPU) beside the driver's learner (1 CPU)
            num_envs_per_env_runner=args.envs_per_runner,
            gym_env_vectorize_mode=gym.VectorizeMode.VECTOR_ENTRY_POINT,
            rollout_fragment_length="auto",
        )
        .learners(num_learners=0)
        .training(train_batch_size_per_learner=4000, minibatch_size=500, num_epochs=6, lr=3e-4,
                  gamma=0.99, entropy_coeff=0.01)
        .resources(num_cpus_for_main_process=1)
        .debugging(seed=0)
    )
    algo = config.build_algo()
    curve, steps, start = [], 0, time.perf_counter()
    while steps < args.timesteps:
        result = algo.train()
        runners = result["env_runners"]
        steps = int(result.get("num_env_steps_sampled_lifetime", runners.get("num_env_steps_sampled_lifetime", 0)))
        ret = runners.get("episode_return_mean", float("nan"))
        curve.append({"iteration": len(curve) + 1, "env_steps": steps, "episode_return_mean": ret,
                      "episode_len_mean": runners.get("episode_len_mean"), "wall_s": time.perf_counter() - start})
        print(f"iter {len(curve):3d}  steps {steps:7d}  return {ret:7.3f}  "
              f"len {runners.get('episode_len_mean', float('nan')):5.1f}  {time.perf_counter() - start:6.0f} s")
        write(args.output, {"timesteps": steps, "curve": curve, "test": None})  # so far
    module = algo.get_module()
    test = greedy_success(module, args.test_cases)
    print(f"greedy policy on test cases 0-{args.test_cases - 1}: success {test['success_rate']:.3f} {test['events']}")
    record = {"timesteps": steps, "wall_s": time.perf_counter() - start, "env_config": ENV_CONFIG,
              "envs_per_runner": args.envs_per_runner, "curve": curve, "test": test,
              "ray": ray.__version__, "torch": torch.__version__, "gymnasium": gym.__version__}
    write(args.output, record)
    print(f"wrote {args.output}")
    algo.stop()
    ray.shutdown()


if __name__ == "__main__":
    main()
