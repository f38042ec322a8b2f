//! Spaces as plain Python data (`{"type": "box", "low": ndarray, "high": ndarray, "shape":
//! tuple}`, `{"type": "discrete", "n": n}`, `{"type": "dict", "fields": [(name, box), ...]}`)
//! from which the Python side builds `gymnasium.spaces` objects, so the Rust core does not
//! depend on Gymnasium's Python classes.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use socnav_env::{BoxSpace, Space};

fn box_spec<'py>(py: Python<'py>, b: &BoxSpace) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("type", "box")?;
    let shape = PyTuple::new(py, &b.shape)?;
    d.set_item(
        "low",
        PyArray1::from_slice(py, &b.low).reshape(b.shape.clone())?,
    )?;
    d.set_item(
        "high",
        PyArray1::from_slice(py, &b.high).reshape(b.shape.clone())?,
    )?;
    d.set_item("shape", shape)?;
    Ok(d)
}

/// The spec of `space`.
pub fn space_spec<'py>(py: Python<'py>, space: &Space) -> PyResult<Bound<'py, PyDict>> {
    match space {
        Space::Discrete { n } => {
            let d = PyDict::new(py);
            d.set_item("type", "discrete")?;
            d.set_item("n", *n)?;
            Ok(d)
        }
        Space::Box(b) => box_spec(py, b),
        Space::Dict(fields) => {
            let d = PyDict::new(py);
            d.set_item("type", "dict")?;
            let list = PyList::empty(py);
            for (name, b) in fields {
                list.append((name.as_str(), box_spec(py, b)?))?;
            }
            d.set_item("fields", list)?;
            Ok(d)
        }
    }
}
