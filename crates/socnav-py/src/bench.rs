//! The native figures `python -m socnav.bench` prints beside the Python ones, measured in
//! the same process: `socnav bench sim`'s simulator loop ([`socnav_eval::measure_sim`])
//! and the vector env stepped from Rust with random actions (what the Python vector env
//! adds its call overhead to).

use crate::errors::{env_error, value_error};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use socnav_env::{ActionBatch, CrowdNavEnv, CrowdNavOptions, VecBuffers, VecEnv, VecEnvOptions};
use socnav_sim::EnvConfig;
use std::time::Instant;

/// `socnav bench sim` at `humans` for `seconds`: steps/s, episodes/s, mean steps.
#[pyfunction]
pub fn bench_sim<'py>(py: Python<'py>, humans: u32, seconds: f64) -> PyResult<Bound<'py, PyDict>> {
    let row = py
        .detach(|| socnav_eval::measure_sim(humans, seconds))
        .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("humans", row.humans)?;
    d.set_item("steps_per_second", row.steps_per_second)?;
    d.set_item("episodes_per_second", row.episodes_per_second)?;
    d.set_item("mean_steps", row.mean_steps)?;
    Ok(d)
}

/// Env steps/s of a vector env of `num_envs` worlds at `humans`, stepped from Rust with
/// uniformly random discrete actions for about `seconds` (autoreset included).
#[pyfunction]
#[pyo3(signature = (num_envs, humans, seconds, threads=0))]
pub fn bench_vec_native(
    py: Python<'_>,
    num_envs: usize,
    humans: u32,
    seconds: f64,
    threads: usize,
) -> PyResult<f64> {
    if !(seconds.is_finite() && seconds > 0.0 && seconds <= 600.0) {
        return Err(value_error(format!(
            "seconds: {seconds} (allowed: (0, 600])"
        )));
    }
    let mut config = EnvConfig::default();
    config.sim.human_num = humans;
    let env = CrowdNavEnv::new(config, CrowdNavOptions::default()).map_err(env_error)?;
    let mut venv = VecEnv::new(
        env,
        num_envs,
        VecEnvOptions {
            threads,
            ..Default::default()
        },
    )
    .map_err(env_error)?;
    py.detach(move || {
        let mut out = VecBuffers::for_env(&venv);
        venv.reset(Some(0), &mut out)?;
        let mut actions = vec![0i64; num_envs];
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let (start, mut steps) = (Instant::now(), 0u64);
        while start.elapsed().as_secs_f64() < seconds {
            for a in &mut actions {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                *a = (state % 81) as i64;
            }
            venv.step(ActionBatch::Discrete(&actions), &mut out)?;
            steps += num_envs as u64;
        }
        Ok(steps as f64 / start.elapsed().as_secs_f64())
    })
    .map_err(env_error)
}
