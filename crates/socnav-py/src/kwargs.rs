//! Python keywords to the library's validated types: configuration overrides (any key of the
//! TOML file, [`socnav_sim::config_overrides`]) and enum names parsed with the library's own
//! `FromStr`, so Python accepts exactly the spellings the files and the CLI use.

use crate::errors::{config_error, value_error};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use socnav_sim::EnvConfig;
use std::path::PathBuf;
use toml::Value;

/// A Python value as a TOML value (bool, int, float, str, and lists or tuples of them).
pub fn toml_value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v
            .extract()
            .map_err(|_| value_error(format!("{key}: {v} does not fit a 64-bit integer")))?;
        return Ok(Value::Integer(i));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Value::String(v.extract()?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for item in v.try_iter()? {
            out.push(toml_value(key, &item?)?);
        }
        return Ok(Value::Array(out));
    }
    // NumPy scalars and other numbers.
    if let Ok(f) = v.call_method0("__float__").and_then(|f| f.extract::<f64>()) {
        if let Ok(i) = v.call_method0("__index__").and_then(|i| i.extract::<i64>()) {
            return Ok(Value::Integer(i));
        }
        return Ok(Value::Float(f));
    }
    Err(value_error(format!(
        "{key}: a {} is not a config value (allowed: bool, int, float, str or a list of them)",
        v.get_type().name()?
    )))
}

/// The environment configuration: `config` (a TOML file, the same the CLI reads) or
/// CrowdNav's defaults, with `overrides` set by name and validated.
pub fn env_config(
    config: Option<PathBuf>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<EnvConfig> {
    let base = match &config {
        Some(path) => EnvConfig::load(path).map_err(config_error)?,
        None => EnvConfig::default(),
    };
    let Some(overrides) = overrides else {
        return Ok(base);
    };
    let mut pairs = Vec::new();
    for (k, v) in overrides.iter() {
        let key: String = k.extract()?;
        pairs.push((key.clone(), toml_value(&key, &v)?));
    }
    socnav_sim::with_overrides(&base, &pairs).map_err(config_error)
}

/// A library enum from its name; the error names the keyword and the allowed names.
pub fn named<T>(keyword: &str, name: &str) -> PyResult<T>
where
    T: std::str::FromStr<Err = socnav_sim::UnknownName>,
{
    name.parse::<T>()
        .map_err(|e| value_error(format!("{keyword}: {e}")))
}
