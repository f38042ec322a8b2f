"""socnav on Ray Tune: one local cluster (2 CPUs) shared by the tests, tiny schedules. A grid
trains the models socnav.train would, byte for byte; a trial whose worker is killed goes on
from its checkpoint to the uninterrupted weights; the grid's report is the CLI's."""

import os
import subprocess
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")

import socnav  # noqa: E402
from socnav.experiment import ExperimentPlan  # noqa: E402


@pytest.fixture(scope="module")
def cluster():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def plan(data, out, **kw):
    kw.setdefault("humans", [2])
    return ExperimentPlan("sarl_f", output=out, config=data / "tiny-experiment.toml", test_episodes=4, **kw)


def cli_binary(root):
    if os.environ.get("SOCNAV_BIN"):
        return Path(os.environ["SOCNAV_BIN"])
    for profile in ("release", "debug"):
        exe = root / "target" / profile / "socnav"
        if exe.exists():
            return exe
    return None


def test_a_two_trial_grid_trains_the_models_socnav_train_makes_and_writes_the_cli_report(cluster, data, root, tmp_path):
    import socnav.ray as sray

    p = plan(data, tmp_path / "exp")
    outcome = sray.tune_experiment(p)
    assert outcome.unfinished == [] and outcome.report is not None
    assert sorted(outcome.nodes) == ["h2-sarl", "h2-sarl_f"]
    for t in p.trainings():
        assert t.finished
        direct = tmp_path / "direct" / t.name
        socnav.train(direct, config=t.dir / "config.toml", env_config=t.dir / "env.toml")
        for f in ["model.safetensors"] + (["reward_model.safetensors"] if t.method == "sarl_f" else []):
            assert (t.dir / f).read_bytes() == (direct / f).read_bytes(), (t.name, f)
    report = (p.output / "report.md").read_text()
    assert report == outcome.report
    assert "## At the training density" in report
    exe = cli_binary(root)
    if exe is None:
        pytest.skip("no socnav binary built (cargo build -p socnav-cli) to compare the report with")
    # The CLI on the same output reuses every training and evaluation and writes its report.
    args = p.command().split()[1:]
    done = subprocess.run([str(exe), *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert (p.output / "report.md").read_text() == report


def test_a_trial_whose_worker_is_killed_resumes_from_its_checkpoint_to_the_uninterrupted_weights(
        cluster, data, tmp_path):
    import socnav.ray as sray

    killed = plan(data, tmp_path / "killed", methods=["sarl_f"])
    outcome = sray.tune_experiment(killed, crash_at_checkpoint=3, max_failures=1, report=False)
    (t,) = killed.trainings()
    assert t.finished, outcome
    assert (t.dir.parent / f".{t.dir.name}.crashed").exists()  # the worker was killed once
    whole = plan(data, tmp_path / "whole", methods=["sarl_f"])
    (w,) = whole.trainings()
    assert whole.train(w) == "done"
    for f in ("model.safetensors", "reward_model.safetensors"):
        assert (t.dir / f).read_bytes() == (w.dir / f).read_bytes(), f


def test_an_evaluation_sweep_runs_as_ray_tasks_and_writes_one_table(cluster, tmp_path):
    import socnav.ray as sray

    rows = sray.evaluate_sweep([{"policy": "orca"}, {"policy": "linear"}], humans=[2, 3], episodes=5,
                               output=str(tmp_path / "sweep"))
    assert [(r["name"], r["humans"]) for r in rows] == [("orca", 2), ("orca", 3), ("linear", 2), ("linear", 3)]
    assert all(r["episodes"] == 5 for r in rows)
    direct = socnav.evaluate(policy="orca", humans=3, episodes=5)
    assert rows[1]["success_rate"] == direct["success_rate"]
    for f in ("sweep.json", "sweep.csv", "sweep.md"):
        assert (tmp_path / "sweep" / f).exists()
