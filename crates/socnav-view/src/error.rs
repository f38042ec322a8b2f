//! Why a viewer could not be made: a log that cannot be read or is malformed (the reader's
//! error, naming the file, the line and the field), a log of a kind the viewer does not
//! know, a case the log does not hold, or an output that cannot be written.

/// A viewer error.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// The log could not be read or is malformed.
    #[error(transparent)]
    Log(#[from] socnav_render::RenderError),
    /// The goal-seeking log could not be read or is malformed.
    #[error(transparent)]
    GoalLog(#[from] socnav_goal::GoalLogError),
    /// The log's first record has a `format` the viewer does not draw.
    #[error(
        "{path}: records of format {format:?}; the viewer draws crowd episode logs (socnav eval's episodes.jsonl) and goal episode logs (format \"socnav-goal-episode\", socnav goal eval --log-episodes)"
    )]
    UnknownFormat {
        /// The log.
        path: String,
        /// Its first record's `format`.
        format: String,
    },
    /// A case (a goal log's episode) asked for is not in the log.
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
