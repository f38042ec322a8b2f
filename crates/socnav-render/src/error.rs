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
    Log(#[from] socnav_sim::LogError),
    /// A line of an input file cannot be read as a record: too long, NUL bytes, not UTF-8,
    /// truncated, not JSON, or JSON of the wrong shape (the message names the JSON path).
    #[error("{path}:{line}: {message}")]
    BadLine {
        /// The file.
        path: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// An episode record parses but holds a value outside the accepted ranges (see
    /// [`crate::episodes`]), or repeats a case.
    #[error("{path} line {line} (case {case}): {message}")]
    EpisodeField {
        /// The file.
        path: String,
        /// 1-based line number.
        line: usize,
        /// The record's case index.
        case: u64,
        /// The field, as a JSON path (`frames[12].humans[2].px`).
        field: String,
        /// What is wrong: the field, its value and the accepted range.
        message: String,
    },
    /// An episode file holds no record.
    #[error("{path} holds no episode records (it is empty or only blank lines)")]
    EmptyLog {
        /// The file.
        path: String,
    },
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
    /// A JSON file does not have the expected fields, or a value is out of range.
    #[error("{path}: {message}")]
    Json {
        /// The file.
        path: String,
        /// Parser message (names the field).
        message: String,
    },
    /// A field of a JSON file (`metrics.json`) holds a value outside its range.
    #[error("{path}: {message}")]
    JsonField {
        /// The file.
        path: String,
        /// The field.
        field: String,
        /// The field, its value and the accepted range.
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

impl From<socnav_records::metrics_json::MetricsError> for RenderError {
    fn from(e: socnav_records::metrics_json::MetricsError) -> Self {
        use socnav_records::metrics_json::MetricsError as M;
        match e {
            M::Io { path, source } => RenderError::Io {
                what: "reading",
                path,
                cause: source,
            },
            M::Json { path, message } => RenderError::Json { path, message },
            M::Field {
                path,
                field,
                message,
            } => RenderError::JsonField {
                path,
                field,
                message,
            },
        }
    }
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

/// The bytes of `path`, refusing files larger than `cap` bytes (reading stops there, so
/// a huge or endless file costs `cap` at most).
pub(crate) fn read_capped(path: &Path, cap: u64) -> Result<Vec<u8>> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(RenderError::read(path))?;
    let mut bytes = Vec::new();
    file.take(cap + 1)
        .read_to_end(&mut bytes)
        .map_err(RenderError::read(path))?;
    if bytes.len() as u64 > cap {
        return Err(RenderError::Invalid(format!(
            "{}: larger than {} KiB, the most accepted for this file",
            path.display(),
            cap >> 10
        )));
    }
    Ok(bytes)
}

/// `bytes` as text, or an error naming `path` and the line of the first NUL byte or
/// invalid UTF-8.
pub(crate) fn text_of<'a>(bytes: &'a [u8], path: &str) -> Result<&'a str> {
    let line_of = |i: usize| bytes[..i].iter().filter(|&&b| b == b'\n').count() + 1;
    if let Some(i) = bytes.iter().position(|&b| b == 0) {
        return Err(RenderError::BadLine {
            path: path.to_string(),
            line: line_of(i),
            message: "NUL byte (a file cut short while being written, or not a text file)".into(),
        });
    }
    std::str::from_utf8(bytes).map_err(|e| RenderError::BadLine {
        path: path.to_string(),
        line: line_of(e.valid_up_to()),
        message: "not UTF-8 text".into(),
    })
}

/// Result alias of the crate.
pub type Result<T, E = RenderError> = std::result::Result<T, E>;
