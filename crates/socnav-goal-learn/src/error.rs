//! Errors of the learned goal-seeking controllers: bad training settings, unusable
//! demonstrations, and model files that do not fit.

use socnav_nn::TensorFileError;

/// Why training or loading failed.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// A setting out of its range.
    #[error("`{field}` = {value}: allowed {allowed}")]
    Config {
        /// Setting name.
        field: &'static str,
        /// Value given.
        value: String,
        /// Allowed range.
        allowed: &'static str,
    },
    /// The demonstrations cannot train a regressor.
    #[error("demonstrations: {0}")]
    Demos(String),
    /// The model file could not be read or written.
    #[error(transparent)]
    Tensor(#[from] TensorFileError),
    /// The model file's metadata is missing or wrong.
    #[error("{path}: model metadata `{field}`: {problem}")]
    Metadata {
        /// The file.
        path: String,
        /// Metadata key.
        field: &'static str,
        /// What is wrong.
        problem: String,
    },
}

/// Checks a setting and names it when out of range.
pub fn check(
    ok: bool,
    field: &'static str,
    value: impl std::fmt::Display,
    allowed: &'static str,
) -> Result<(), LearnError> {
    if ok {
        Ok(())
    } else {
        Err(LearnError::Config {
            field,
            value: value.to_string(),
            allowed,
        })
    }
}

/// Checks the hidden widths of a controller network: 1 to 8 layers of 1 to 4096 units.
pub fn check_hidden(hidden: &[usize]) -> Result<(), LearnError> {
    check(
        !hidden.is_empty() && hidden.len() <= 8 && hidden.iter().all(|&h| (1..=4096).contains(&h)),
        "hidden",
        format!("{hidden:?}"),
        "1..=8 layers of 1..=4096",
    )
}
