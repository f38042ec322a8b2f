//! Error types of the simulator crate: configuration errors (named field, allowed range)
//! and scenario-sampling errors. Step functions are infallible; errors only arise at load
//! and at reset.

use std::path::Path;

/// A configuration that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The text is not valid TOML for this schema (unknown key, wrong type, ...).
    #[error("invalid config: {message}")]
    Parse {
        /// The parser's message, naming the key and line.
        message: String,
    },
    /// A value is outside its allowed range.
    #[error("invalid config value for `{field}`: {value} (allowed: {allowed})")]
    OutOfRange {
        /// Dotted field name, e.g. `env.time_step`.
        field: String,
        /// The offending value as written.
        value: String,
        /// The allowed range in words.
        allowed: String,
    },
    /// An error inside a named file.
    #[error("{path}: {inner}")]
    InFile {
        /// The file.
        path: String,
        /// What is wrong in it.
        inner: Box<ConfigError>,
    },
}

impl ConfigError {
    /// Attaches the file name to the error.
    pub fn in_file(self, path: &Path) -> Self {
        ConfigError::InFile {
            path: path.display().to_string(),
            inner: Box::new(self),
        }
    }
}

/// A scene that could not be sampled.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// Rejection sampling found no free place within the attempt budget.
    #[error(
        "{scenario}: no collision-free {what} for human {human} after {attempts} draws \
         (the scene is too crowded: lower sim.human_num, enlarge sim.circle_radius / sim.square_width, \
         or raise env.max_sampling_attempts)"
    )]
    Crowded {
        /// Scenario name.
        scenario: &'static str,
        /// Index of the human being placed.
        human: usize,
        /// "start" or "goal".
        what: &'static str,
        /// Draws made.
        attempts: u32,
    },
    /// A case index outside the phase's case range.
    #[error("case {case} is out of range for phase {phase} (allowed: 0..{size})")]
    CaseOutOfRange {
        /// Phase name.
        phase: &'static str,
        /// Requested case.
        case: u64,
        /// Number of cases of the phase.
        size: u64,
    },
}
