"""A SARL value policy written in PyTorch, planning with `lookahead()` on socnav's world,
with the shipped socnav weights loaded into it (the state-dict names are PyTorch's, as in
CrowdNav's `sarl.py`).

    python examples/python/torch_sarl.py     (needs torch and safetensors)

Runs CrowdNav's test cases 0-99 and compares with socnav's own SARL on the same cases.
"""

from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from safetensors.torch import load_file
from torch import nn

import socnav

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "models" / "sarl.safetensors"


def mlp(sizes, last_relu=False):
    layers = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        layers.append(nn.Linear(a, b))
        if i < len(sizes) - 2 or last_relu:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


class Sarl(nn.Module):
    """CrowdNav's SARL value network (with the crowd's mean embedding in the attention)."""

    def __init__(self):
        super().__init__()
        self.mlp1 = mlp([13, 150, 100], last_relu=True)
        self.mlp2 = mlp([100, 100, 50])
        self.attention = mlp([200, 100, 100, 1])
        self.mlp3 = mlp([56, 150, 100, 100, 1])

    def forward(self, state):  # (batch, humans, 13)
        b, n, _ = state.shape
        self_state = state[:, 0, :6]
        e1 = self.mlp1(state.reshape(-1, 13))
        e2 = self.mlp2(e1)
        mean = e1.view(b, n, -1).mean(1, keepdim=True).expand(b, n, -1).reshape(b * n, -1)
        scores = self.attention(torch.cat([e1, mean], 1)).view(b, n)
        weights = torch.softmax(scores, dim=1).unsqueeze(2)
        feature = (weights * e2.view(b, n, -1)).sum(1)
        return self.mlp3(torch.cat([self_state, feature], 1)).squeeze(1)


net = Sarl()
net.load_state_dict(load_file(str(MODEL)))
net.eval()

env = gym.make("socnav/CrowdNav-v0", observation="rotated", humans=5)
gamma_bar = 0.9 ** (0.25 * 1.0)  # gamma^(time_step * v_pref), CrowdNav's discount per step


def act(env):
    nxt, rewards, _, _ = env.unwrapped.lookahead()
    with torch.no_grad():
        values = net(torch.from_numpy(nxt["joint_state"])).numpy()
    return int(np.argmax(rewards + gamma_bar * values))


def run(policy_of, cases=100):
    events = []
    for case in range(cases):
        env.reset(options={"phase": "test", "case": case})
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(policy_of(env))
            done = terminated or truncated
        events.append(info["event"])
    return events


torch_events = run(act)
native = socnav.load_policy(MODEL, env)
native_events = run(native.act)
same = sum(a == b for a, b in zip(torch_events, native_events))
print(f"PyTorch SARL: success {torch_events.count('reach_goal') / 100:.2f}, "
      f"socnav SARL: {native_events.count('reach_goal') / 100:.2f}, "
      f"same outcome on {same}/100 test cases")
