"""CrowdNav's own simulation rate, measured beside socnav's by ``python -m socnav.bench
--crowdnav DIR``.

The figures socnav is compared with (3,700 / 850 / 120 env steps/s at 5 / 10 / 20 humans)
were measured once, while this shared machine's speed drifts by up to 2x over an hour; a
ratio against them says as much about the machine's state as about socnav. Given a
CrowdNav checkout (``DIR`` holding ``crowd_sim`` and ``crowd_nav/configs/env.config``) and an
interpreter that can import it (gym and Python-RVO2 installed; socnav needs neither), the
bench measures CrowdNav in the same interleaved slices as socnav's own figures.

What is measured is CrowdNav's simulation as its ``test.py --policy orca`` runs it: the
env of ``configs/env.config`` with ``human_num`` set, an ORCA robot with
``safety_space = 0``, test cases in turn, resets included, stepped directly (no gym
wrapper). Each slice runs in a new process of that interpreter, after a warm-up of its
own, and times itself, so process start and imports are not counted.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

# Runs in CrowdNav's interpreter: argv = root, humans, seconds; prints env steps/s.
_RATE_SCRIPT = r"""
import configparser, logging, os, sys, time
root, humans, seconds = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
sys.path.insert(0, root)
logging.disable(logging.CRITICAL)
from crowd_sim.envs.crowd_sim import CrowdSim
from crowd_sim.envs.policy.orca import ORCA
from crowd_sim.envs.utils.robot import Robot

config = configparser.RawConfigParser()
config.read(os.path.join(root, "crowd_nav", "configs", "env.config"))
config.set("sim", "human_num", str(humans))
env = CrowdSim()
env.configure(config)
robot = Robot(config, "robot")
policy = ORCA()
policy.safety_space = 0
robot.set_policy(policy)
env.set_robot(robot)
policy.set_phase("test")
case = 0

def rate(secs):
    global case
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < secs:
        ob = env.reset("test", case % env.case_size["test"])
        case += 1
        done = False
        while not done:
            ob, _, done, _ = env.step(robot.act(ob))
            steps += 1
    return steps / (time.perf_counter() - start)

rate(min(seconds, 0.5))
print(rate(seconds))
"""


class CrowdNavRateError(RuntimeError):
    """CrowdNav could not be measured: the checkout or its interpreter is not usable."""


class CrowdNavRate:
    """CrowdNav's env steps/s at a crowd size, measured in ``python`` (an interpreter that
    imports CrowdNav's ``crowd_sim``) from the checkout ``root``."""

    def __init__(self, root: os.PathLike, python: str = "python3"):
        self.root = Path(root).resolve()
        self.python = python
        config = self.root / "crowd_nav" / "configs" / "env.config"
        if not (self.root / "crowd_sim").is_dir() or not config.is_file():
            raise CrowdNavRateError(
                f"--crowdnav: {self.root} is not a CrowdNav checkout "
                "(expected crowd_sim/ and crowd_nav/configs/env.config)"
            )

    def __call__(self, humans: int, seconds: float) -> float:
        """CrowdNav's env steps/s at `humans` humans over `seconds` (after a warm-up)."""
        cmd = [self.python, "-c", _RATE_SCRIPT, str(self.root), str(humans), str(seconds)]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=600 + 4 * seconds)
        except (OSError, subprocess.TimeoutExpired) as e:
            raise CrowdNavRateError(f"--crowdnav-python {self.python}: {e}") from e
        lines = done.stdout.strip().splitlines()
        try:
            if done.returncode != 0:
                raise ValueError
            return float(lines[-1])
        except (ValueError, IndexError):
            tail = "\n".join(done.stderr.strip().splitlines()[-5:])
            raise CrowdNavRateError(
                f"--crowdnav: measuring CrowdNav at {humans} humans with {self.python} failed "
                f"(exit {done.returncode}); its last words:\n{tail}"
            ) from None
