//! `evaluate`: the suite `socnav eval` runs ([`socnav_eval::evaluate`], the same thread rule
//! and files), from Python keywords, with the GIL released. Returns `metrics.json`'s
//! content as JSON text (the Python side parses it into a dict).

use crate::errors::value_error;
use crate::kwargs::{env_config, named};
use crate::policy::{policies_for, policy_spec};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use socnav_eval::{EvalRequest, EvalRequestError, Suite};
use socnav_sim::Phase;
use std::path::PathBuf;

/// Evaluates a robot on `episodes` cases of `phase`; writes the result files into `output`
/// when given (it must be new or empty). Returns the metrics as JSON.
#[pyfunction]
#[pyo3(signature = (policy="orca", model=None, reward_model=None, episodes=500, phase="test",
                    config=None, overrides=None, threads=None, output=None, gamma=None,
                    safety_space=0.0, lookahead_order=None))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate_json(
    py: Python<'_>,
    policy: &str,
    model: Option<PathBuf>,
    reward_model: Option<PathBuf>,
    episodes: usize,
    phase: &str,
    config: Option<PathBuf>,
    overrides: Option<&Bound<'_, PyDict>>,
    threads: Option<usize>,
    output: Option<PathBuf>,
    gamma: Option<f64>,
    safety_space: f64,
    lookahead_order: Option<&str>,
) -> PyResult<String> {
    // The library's checks of the request (its messages name the keyword and the range).
    let request =
        EvalRequest::new(episodes, threads, output.clone(), false).map_err(value_error)?;
    let config = env_config(config, overrides)?;
    let spec = policy_spec(
        policy,
        model,
        reward_model,
        gamma,
        safety_space,
        lookahead_order,
    )?;
    let policies = policies_for(&spec, &config)?;
    let suite = Suite {
        config,
        phase: named::<Phase>("phase", phase)?,
        episodes,
    };
    request.prepare_output().map_err(|e| match e {
        EvalRequestError::Output(socnav_records::OutputDirError::NotEmpty { path }) => {
            value_error(format!(
                "output: {} is not empty (give a new or empty directory)",
                path.display()
            ))
        }
        other => value_error(other),
    })?;
    let evaluation = py
        .detach(|| socnav_eval::evaluate(&suite, &policies, request.threads(), &|_| {}))
        .map_err(value_error)?;
    if let Some(dir) = &output {
        evaluation
            .write(dir)
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))?;
    }
    serde_json::to_string(&evaluation.metrics).map_err(value_error)
}
