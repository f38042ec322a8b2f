//! socnav's Python extension module `socnav._socnav`: thin PyO3 bindings over the library
//! crates (never the CLI). Every keyword is parsed into the library's validated types, one
//! library call does the work, and the result comes back as NumPy arrays or plain data;
//! the Gymnasium classes around them are in the Python package (`python/socnav`).
//!
//! - `crowd`: `CrowdNavCore`, one CrowdNav world;
//! - `vector`: `CrowdNavVecCore`, N worlds on threads with the GIL released;
//! - `policy`: `PolicyCore`, a scripted or trained robot acting in a world;
//! - `eval`: `evaluate_json`, `socnav eval`'s suite;
//! - `spaces`, `kwargs`, `errors`: spaces as plain data, keywords to library types,
//!   library errors to Python exceptions.

use pyo3::prelude::*;

mod crowd;
mod errors;
mod eval;
mod goal;
mod kwargs;
mod policy;
mod spaces;
mod vector;

/// The extension module.
#[pymodule]
fn _socnav(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<crowd::CrowdNavCore>()?;
    m.add_class::<vector::CrowdNavVecCore>()?;
    m.add_class::<policy::PolicyCore>()?;
    m.add_class::<goal::GoalSeekingCore>()?;
    m.add_function(wrap_pyfunction!(eval::evaluate_json, m)?)?;
    m.add_function(wrap_pyfunction!(vector::event_names, m)?)?;
    m.add_function(wrap_pyfunction!(policy::model_family, m)?)?;
    m.add_function(wrap_pyfunction!(vector::world_seed, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
