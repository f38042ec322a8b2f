"""`python -m socnav.bench`: every figure and ratio, and CrowdNav measured beside the
single env through `--crowdnav` (here a stand-in checkout with CrowdNav's module layout and
API, which the real CrowdNav is measured through; the real one needs gym and Python-RVO2)."""

import subprocess
import sys
import textwrap

import pytest

from socnav import bench
from socnav.crowdnav_rate import CrowdNavRate, CrowdNavRateError


def test_bench_prints_every_figure_and_ratio():
    r = bench.run([5], [4], seconds=0.1, threads=1, rounds=2, warmup=0.05)
    row = r["rows"][0]
    assert row["humans"] == 5 and row["socnav_bench_sim"] > 0 and row["single_env"] > 0
    assert not row["crowdnav_measured"] and row["crowdnav"] == 3700.0
    assert row["single_env_vs_crowdnav"] == row["single_env"] / 3700.0
    (v,) = row["vector"]
    assert v["worlds"] == 4 and v["python"] > 0 and v["native"] > 0
    assert v["python_vs_native"] == v["python"] / v["native"]
    table = bench.table(r)
    assert "medians of 2 interleaved slices" in table and "measured once" in table


def stand_in_crowdnav(root, steps_per_episode=10):
    """A checkout with CrowdNav's layout and the API the bench calls: each episode ends after
    `steps_per_episode` steps, and the config's human_num must reach the env."""
    files = {
        "crowd_sim/__init__.py": "",
        "crowd_sim/envs/__init__.py": "",
        "crowd_sim/envs/utils/__init__.py": "",
        "crowd_sim/envs/policy/__init__.py": "",
        "crowd_nav/configs/env.config": "[env]\ntest_size = 500\n\n[sim]\nhuman_num = 5\n",
        "crowd_sim/envs/crowd_sim.py": f"""
            class CrowdSim:
                def configure(self, config):
                    self.humans = config.getint("sim", "human_num")
                    self.case_size = {{"test": config.getint("env", "test_size")}}
                def set_robot(self, robot):
                    self.robot = robot
                def reset(self, phase, case):
                    assert phase == "test" and 0 <= case < 500 and self.robot.policy.phase == "test"
                    self.t = 0
                    return [0.0] * self.humans
                def step(self, action):
                    assert action == "orca" and self.robot.policy.safety_space == 0
                    self.t += 1
                    return [0.0] * self.humans, 0.0, self.t == {steps_per_episode}, None
        """,
        "crowd_sim/envs/utils/robot.py": """
            class Robot:
                def __init__(self, config, section):
                    assert section == "robot"
                def set_policy(self, policy):
                    self.policy = policy
                def act(self, ob):
                    return "orca"
        """,
        "crowd_sim/envs/policy/orca.py": """
            class ORCA:
                safety_space = 0.1
                def set_phase(self, phase):
                    self.phase = phase
        """,
    }
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))
    return root


def test_crowdnav_measured_in_the_run_replaces_the_fixed_figures(tmp_path):
    crowdnav = CrowdNavRate(stand_in_crowdnav(tmp_path / "CrowdNav"), sys.executable)
    assert crowdnav(5, 0.05) > 0
    r = bench.run([5], [], seconds=0.1, threads=1, rounds=2, warmup=0.0, crowdnav=crowdnav)
    row = r["rows"][0]
    assert r["crowdnav_measured"] and row["crowdnav_measured"]
    assert row["crowdnav"] > 0 and row["crowdnav"] != 3700.0
    assert row["single_env_vs_crowdnav"] == row["single_env"] / row["crowdnav"]
    assert "measured in this run" in bench.table(r)


def test_a_folder_that_is_not_crowdnav_or_an_interpreter_without_it_is_a_clear_error(tmp_path):
    with pytest.raises(CrowdNavRateError, match="not a CrowdNav checkout"):
        CrowdNavRate(tmp_path)
    broken = stand_in_crowdnav(tmp_path / "broken")
    (broken / "crowd_sim/envs/policy/orca.py").write_text("import rvo2\n")
    with pytest.raises(CrowdNavRateError, match="(?s)failed.*rvo2"):
        CrowdNavRate(broken, sys.executable)(5, 0.05)
    with pytest.raises(CrowdNavRateError, match="--crowdnav-python"):
        CrowdNavRate(stand_in_crowdnav(tmp_path / "ok"), str(tmp_path / "no-python"))(5, 0.05)
    # From the command line: a usage error naming the flag, before any measuring.
    done = subprocess.run(
        [sys.executable, "-m", "socnav.bench", "--crowdnav", str(tmp_path)],
        capture_output=True, text=True,
    )
    assert done.returncode == 2 and "--crowdnav" in done.stderr and "not a CrowdNav checkout" in done.stderr
