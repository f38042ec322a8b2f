//! [`CheckpointError`], why a checkpoint or a model file cannot be used: its own module so
//! that `checkpoint` and `model_file` share it without importing each other.

use socnav_nn::TensorFileError;

/// A checkpoint (or model file) that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The tensor file is unreadable or mismatched.
    #[error(transparent)]
    File(#[from] TensorFileError),
    /// The metadata is missing or malformed.
    #[error("{path}: bad checkpoint metadata: {message}")]
    Metadata {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}
