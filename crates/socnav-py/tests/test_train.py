"""Training from Python: the CLI's run directory, events to a callback, a clean stop that
resumes to the unstopped run's weights."""

import pytest

import socnav


def test_a_run_stopped_by_its_callback_resumes_to_the_unstopped_weights(tmp_path, data):
    cfg = data / "tiny-train.toml"
    whole = socnav.train(tmp_path / "whole", config=cfg, val_size=5)
    assert not whole["stopped"] and whole["test"]["episodes"] == 5

    events = []

    def stop_in_rl(event):
        events.append(event)
        return event["kind"] == "row" and event["stage"] == "rl" and event["episode"] == 5

    part = socnav.train(tmp_path / "part", config=cfg, val_size=5, callback=stop_in_rl)
    assert part["stopped"] and part["test"] is None
    kinds = {e["kind"] for e in events}
    assert {"stage", "row", "checkpoint"} <= kinds
    rest = socnav.train(tmp_path / "part", resume=True)
    assert not rest["stopped"]
    a = (tmp_path / "whole" / "model.safetensors").read_bytes()
    b = (tmp_path / "part" / "model.safetensors").read_bytes()
    assert a == b
    assert (tmp_path / "whole" / "train.csv").read_text().count("\n") == (
        tmp_path / "part" / "train.csv"
    ).read_text().count("\n")


def test_a_callback_that_raises_stops_the_run_and_the_error_reaches_the_caller(tmp_path, data):
    def boom(event):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        socnav.train(tmp_path / "r", config=data / "tiny-train.toml", callback=boom)


def test_training_arguments_are_checked(tmp_path, data):
    with pytest.raises(ValueError, match="policy"):
        socnav.train(tmp_path / "a", policy="dqn", quick=True)
    with pytest.raises(ValueError, match="quick"):
        socnav.train(tmp_path / "b", config=data / "tiny-train.toml", quick=True)
    socnav.train(tmp_path / "c", config=data / "tiny-train.toml", val_size=5)
    with pytest.raises(ValueError, match="not empty"):
        socnav.train(tmp_path / "c", config=data / "tiny-train.toml")
    with pytest.raises(ValueError, match="seed"):
        socnav.train(tmp_path / "c", resume=True, seed=3)
