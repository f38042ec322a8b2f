//! The one error type of the crate: every failure names the file (and, where it applies,
//! the line and field) that caused it, so bad input never ends in a panic.

use std::path::Path;

/// Why rendering, plotting or reporting failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// A file could not be read or written.
    #[error("{what} {path}: {cause}")]
    Io {
        /// What was being done (`reading`, `writing`, ...).
        what: &'static str,
        /// The file.
        path: String,
        /// The underlying error (in the message, not chained, so it prints once).
        cause: std::io::Error,
    },
    /// An episode file is unreadable or has a garbled / truncated line.
    #[error(transparent)]
    Log(#[from] socnav_sim::episode::LogError),
    /// The requested case is not in the episode file.
    #[error("{path}: no episode with case {case} (the file holds {available})")]
    NoCase {
        /// The episode file.
        path: String,
        /// The requested case index.
        case: u64,
        /// The case indices present, summarised (`0..=19`, `3, 7, 9`, ...).
        available: String,
    },
    /// An episode log is internally inconsistent (e.g. no frames, mismatched lengths).
    #[error("episode case {case}: {message}")]
    BadEpisode {
        /// The case index.
        case: u64,
        /// What is wrong.
        message: String,
    },
    /// A CSV file has no header, no data rows, or a bad field.
    #[error("{path}:{line}: {message}")]
    Csv {
        /// The file.
        path: String,
        /// 1-based line number (1 = header).
        line: usize,
        /// What is wrong, naming the column.
        message: String,
    },
    /// A JSON file does not have the expected fields.
    #[error("{path}: {message}")]
    Json {
        /// The file.
        path: String,
        /// Parser message (names the field).
        message: String,
    },
    /// Arguments that cannot be honoured (unknown output format, label count, sizes).
    #[error("{0}")]
    Invalid(String),
    /// The GIF encoder failed.
    #[error("encoding GIF {path}: {message}")]
    Gif {
        /// The output file.
        path: String,
        /// Encoder message.
        message: String,
    },
    /// MP4 output needs `ffmpeg` on PATH.
    #[error(
        "MP4 output needs `ffmpeg` on PATH, and none was found; install it (e.g. `apt-get install ffmpeg`) or write a .gif instead"
    )]
    NoFfmpeg,
    /// `ffmpeg` ran but failed.
    #[error("ffmpeg failed writing {path}: {message}")]
    Ffmpeg {
        /// The output file.
        path: String,
        /// Its exit status and last stderr lines.
        message: String,
    },
}

impl RenderError {
    /// An I/O error while reading `path`.
    pub fn read(path: &Path) -> impl FnOnce(std::io::Error) -> RenderError + '_ {
        move |cause| RenderError::Io {
            what: "reading",
            path: path.display().to_string(),
            cause,
        }
    }

    /// An I/O error while writing `path`.
    pub fn write(path: &Path) -> impl FnOnce(std::io::Error) -> RenderError + '_ {
        move |cause| RenderError::Io {
            what: "writing",
            path: path.display().to_string(),
            cause,
        }
    }
}

/// Result alias of the crate.
pub type Result<T, E = RenderError> = std::result::Result<T, E>;
