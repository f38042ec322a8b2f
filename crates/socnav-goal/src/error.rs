//! The errors of the goal-seeking world: every bad input (map file, ROS map, PGM image,
//! demonstration file) is reported once, at load time, naming the field and what is allowed.

/// A map, image or demonstration file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum GoalError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid TOML / JSON or does not match the schema.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message (it names the line and the field).
        message: String,
    },
    /// A value is out of its allowed range.
    #[error("{path}: `{field}` = {value}: allowed {allowed}")]
    Field {
        /// The file.
        path: String,
        /// Dotted field name, e.g. `obstacles[2].vertices`.
        field: String,
        /// The offending value as written.
        value: String,
        /// The allowed range.
        allowed: String,
    },
    /// A polygon whose outline crosses itself.
    #[error(
        "{path}: obstacles[{index}] is self-intersecting (two non-adjacent edges cross); list the vertices in order around the outline"
    )]
    SelfIntersecting {
        /// The file.
        path: String,
        /// Index of the polygon in `obstacles`.
        index: usize,
    },
    /// The start region has no free place for the robot.
    #[error(
        "{path}: the start region lies inside obstacles: no free cell for a robot of radius {radius} m"
    )]
    StartBlocked {
        /// The file.
        path: String,
        /// Robot radius, metres.
        radius: f64,
    },
    /// The goal region cannot be reached from the start region around the static obstacles.
    #[error(
        "{path}: the goal region is unreachable from the start region for a robot of radius {radius} m (obstacles wall it off, or it lies inside one)"
    )]
    GoalUnreachable {
        /// The file.
        path: String,
        /// Robot radius, metres.
        radius: f64,
    },
    /// A broken PGM image.
    #[error("{path}: PGM image: {problem}")]
    Pgm {
        /// The file.
        path: String,
        /// What is wrong.
        problem: String,
    },
}

impl GoalError {
    /// Shorthand for [`GoalError::Field`].
    pub fn field(
        path: &str,
        field: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        GoalError::Field {
            path: path.to_string(),
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// Shorthand for [`GoalError::Io`].
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        GoalError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
