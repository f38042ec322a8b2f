//! Library errors as Python exceptions: bad input (a keyword, a value, a file's content, an
//! action outside the space) is `ValueError` naming the field and the allowed range; a file
//! that cannot be read is `OSError`; using an env out of order (a step after the episode
//! ended) is `RuntimeError`. Nothing reaches Python as a panic.

use pyo3::PyErr;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use socnav_env::EnvError;
use socnav_sim::ConfigError;

/// `ValueError(message)`.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A configuration error: `OSError` when the file cannot be read, else `ValueError`
/// (bad content, not text included).
pub fn config_error(e: ConfigError) -> PyErr {
    // An unreadable file is an OSError; a file read but not text is bad content.
    let unreadable = |e: &ConfigError| matches!(e, ConfigError::Io { source, .. } if source.kind() != std::io::ErrorKind::InvalidData);
    let io = match &e {
        ConfigError::InFile { inner, .. } => unreadable(inner),
        other => unreadable(other),
    };
    if io {
        PyOSError::new_err(e.to_string())
    } else {
        PyValueError::new_err(e.to_string())
    }
}

/// An environment error.
pub fn env_error(e: EnvError) -> PyErr {
    match e {
        EnvError::Config(c) => config_error(c),
        EnvError::NeedsReset | EnvError::Threads { .. } => PyRuntimeError::new_err(e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}
