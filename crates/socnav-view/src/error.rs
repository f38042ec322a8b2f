//! Why a viewer could not be made: a log that cannot be read or is malformed (the reader's
//! error, naming the file and line), a case the log does not hold, or an output that cannot
//! be written.

/// A viewer error.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// The log could not be read or is malformed.
    #[error(transparent)]
    Log(#[from] socnav_render::RenderError),
    /// A case asked for is not in the log.
    #[error("{path}: no episode of case {case} (the log holds cases {available})")]
    NoCase {
        /// The log.
        path: String,
        /// The case asked for.
        case: u64,
        /// The cases it holds, summarised.
        available: String,
    },
    /// The page could not be written.
    #[error("writing {path}: {source}")]
    Write {
        /// The output file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
}
