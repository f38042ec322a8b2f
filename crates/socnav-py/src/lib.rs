//! socnav's Python extension module `socnav._socnav`: thin PyO3 bindings over the library
//! crates (never the CLI). Every keyword is parsed into the library's validated types, one
//! library call does the work, and the result comes back as NumPy arrays or plain data;
//! the Gymnasium classes around them are in the Python package (`python/socnav`).
//!
//! - `crowd`: `CrowdNavCore`, one CrowdNav world;
//! - `vector`: `CrowdNavVecCore`, N worlds on threads with the GIL released;
//! - `goal`: `GoalSeekingCore`, one goal-seeking world on a map;
//! - `policy`: `PolicyCore`, a scripted or trained robot acting in a world;
//! - `observed_policy`: `ObservedPolicyCore`, a crowd policy acting on observations alone;
//! - `goal_policy`: `GoalPolicyCore`, a goal-seeking controller acting on observations;
//! - `eval`: `evaluate_json`, `socnav eval`'s suite;
//! - `train`: `socnav train` in-process, with a Python callback that can stop it;
//! - `experiment`: `ExperimentPlanCore`, the experiments cut into stages for a scheduler
//!   (Ray Tune trials, Ray tasks), ending in the CLI's report;
//! - `bench`: the native figures beside `python -m socnav.bench`'s;
//! - `step_values`: a step's observation and info as Python objects (the cheap way);
//! - `spaces`, `kwargs`, `errors`: spaces as plain data, keywords to library types,
//!   library errors to Python exceptions.

use pyo3::prelude::*;

mod bench;
mod crowd;
mod errors;
mod eval;
mod experiment;
mod goal;
mod goal_policy;
mod kwargs;
mod observed_policy;
mod policy;
mod spaces;
mod step_values;
mod train;
mod vector;

/// The extension module.
#[pymodule]
fn _socnav(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<crowd::CrowdNavCore>()?;
    m.add_class::<vector::CrowdNavVecCore>()?;
    m.add_class::<policy::PolicyCore>()?;
    m.add_class::<goal::GoalSeekingCore>()?;
    m.add_class::<observed_policy::ObservedPolicyCore>()?;
    m.add_class::<goal_policy::GoalPolicyCore>()?;
    m.add_class::<experiment::ExperimentPlanCore>()?;
    m.add_function(wrap_pyfunction!(eval::evaluate_json, m)?)?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_sim, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_vec_native, m)?)?;
    m.add_function(wrap_pyfunction!(vector::event_names, m)?)?;
    m.add_function(wrap_pyfunction!(policy::model_family, m)?)?;
    m.add_function(wrap_pyfunction!(policy::model_info, m)?)?;
    m.add_function(wrap_pyfunction!(vector::world_seed, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
