//! `train`: `socnav train` in-process ([`socnav_learn::TrainRun::run`]), with the GIL
//! released while it trains. A Python `callback(event)` receives the run's typed events as
//! dicts (`{"kind": "stage" | "row" | "log" | "checkpoint", ...}`); a truthy return value
//! stops the run cleanly at its next checkpointable point (a checkpoint is written first,
//! and `train(..., resume=True)` goes on to the same weights as an unstopped run). An
//! exception raised by the callback stops the run the same way and is raised again.

use crate::errors::value_error;
use crate::kwargs::{env_config, named};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use socnav_learn::RewardKind;
use socnav_learn::{
    ControlFlow, NetKind, NewRunError, NewRunSettings, TrainError, TrainEvent, TrainObserver,
    TrainOverrides, TrainRun,
};
use std::path::PathBuf;

/// Forwards events to the Python callback.
pub struct PyObserver {
    callback: Option<Py<PyAny>>,
    /// The callback's exception, raised again once the run has stopped.
    pub error: Option<PyErr>,
}

impl PyObserver {
    /// An observer calling `callback` (none: never stops a run).
    pub fn new(callback: Option<Py<PyAny>>) -> Self {
        Self {
            callback,
            error: None,
        }
    }

    fn event<'py>(py: Python<'py>, event: &TrainEvent<'_>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        match event {
            TrainEvent::StageStarted { stage, total, done } => {
                d.set_item("kind", "stage")?;
                d.set_item("stage", stage.name())?;
                d.set_item("total", *total)?;
                d.set_item("done", *done)?;
            }
            TrainEvent::Row(row) => {
                d.set_item("kind", "row")?;
                d.set_item("stage", row.stage.name())?;
                d.set_item("episode", row.episode)?;
                d.set_item("outcome", row.outcome)?;
                d.set_item("time", row.time)?;
                d.set_item("discounted_return", row.discounted_return)?;
                d.set_item("epsilon", row.epsilon)?;
                d.set_item("loss", row.loss)?;
                d.set_item("wall_seconds", row.wall_seconds)?;
                if let Some(m) = &row.metrics {
                    d.set_item("success_rate", m.success_rate)?;
                    d.set_item("collision_rate", m.collision_rate)?;
                    d.set_item("timeout_rate", m.timeout_rate)?;
                    d.set_item("nav_time", m.nav_time)?;
                }
            }
            TrainEvent::Log(line) => {
                d.set_item("kind", "log")?;
                d.set_item("line", *line)?;
            }
            TrainEvent::Checkpointed {
                rl_episode,
                imitation_epoch,
            } => {
                d.set_item("kind", "checkpoint")?;
                d.set_item("rl_episode", *rl_episode)?;
                d.set_item("imitation_epoch", *imitation_epoch)?;
            }
        }
        Ok(d)
    }
}

impl TrainObserver for PyObserver {
    fn on_event(&mut self, event: TrainEvent<'_>) -> ControlFlow<()> {
        if self.error.is_some() {
            return ControlFlow::Break(());
        }
        let Some(callback) = &self.callback else {
            return ControlFlow::Continue(());
        };
        let answer = Python::attach(|py| -> PyResult<bool> {
            let d = Self::event(py, &event)?;
            callback.call1(py, (d,))?.bind(py).is_truthy()
        });
        match answer {
            Ok(false) => ControlFlow::Continue(()),
            Ok(true) => ControlFlow::Break(()),
            Err(e) => {
                self.error = Some(e);
                ControlFlow::Break(())
            }
        }
    }
}

/// Trains a value network into `output` and returns the summary (`stopped`,
/// `wall_seconds`, `env_steps`, `model`, `test` metrics as JSON text or None).
#[pyfunction]
#[pyo3(signature = (output, policy=None, config=None, quick=false, seed=None, reward=None,
                    order=None, weights=None, env_config_file=None, env_overrides=None,
                    resume=false, force=false, callback=None))]
#[allow(clippy::too_many_arguments)]
pub fn train<'py>(
    py: Python<'py>,
    output: PathBuf,
    policy: Option<&str>,
    config: Option<PathBuf>,
    quick: bool,
    seed: Option<u64>,
    reward: Option<&str>,
    order: Option<String>,
    weights: Option<String>,
    env_config_file: Option<PathBuf>,
    env_overrides: Option<&Bound<'py, PyDict>>,
    resume: bool,
    force: bool,
    callback: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let settings = NewRunSettings {
        config,
        quick,
        overrides: TrainOverrides {
            policy: policy.map(|p| named::<NetKind>("policy", p)).transpose()?,
            seed,
            reward: reward
                .map(|r| named::<RewardKind>("reward", r))
                .transpose()?,
            order,
            weights,
        },
        env_config: env_config_file.is_some(),
        env_overrides: if env_overrides.is_some_and(|d| !d.is_empty()) {
            vec!["environment keywords"]
        } else {
            Vec::new()
        },
        force,
    };
    let run = if resume {
        if let Err(e) = settings.check_resume() {
            let names: Vec<&str> = e.ignored.iter().map(|s| s.name()).collect();
            return Err(value_error(format!(
                "resume: the run goes on with its own config.toml and env.toml, so {} would \
                 be ignored: drop them",
                names.join(", ")
            )));
        }
        TrainRun::resumable(&output, None).map_err(value_error)?
    } else {
        let train_config = settings.train_config().map_err(|e| match e {
            NewRunError::ConfigAndQuick => {
                value_error("quick: give either config or quick=True, not both")
            }
            NewRunError::Load(e) | NewRunError::Overrides(e) => value_error(e),
        })?;
        let env = env_config(env_config_file, env_overrides)?;
        TrainRun::start(&output, train_config, env, force).map_err(|e| match e {
            TrainError::NotEmpty { dir } => value_error(format!(
                "output: {dir} exists and is not empty: resume=True continues its run, \
                 force=True starts over"
            )),
            other => value_error(other),
        })?
    };
    let mut observer = PyObserver {
        callback,
        error: None,
    };
    let result = py.detach(|| run.run(resume, &mut observer));
    if let Some(e) = observer.error {
        return Err(e);
    }
    let summary = result.map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("stopped", summary.stopped)?;
    d.set_item("wall_seconds", summary.wall_seconds)?;
    d.set_item("env_steps", summary.env_steps)?;
    d.set_item(
        "model",
        output
            .join(socnav_records::names::run::MODEL)
            .display()
            .to_string(),
    )?;
    let test = summary
        .test
        .as_ref()
        .map(serde_json::to_string)
        .transpose()
        .map_err(value_error)?;
    d.set_item("test", test)?;
    Ok(d)
}
