//! `train.csv` for the plots and reports: the schema and the one reader live in
//! [`socnav_records::train_csv`]; this module re-exports them with the reader's errors as
//! [`RenderError`]s, so the crate's functions keep one error type.

use crate::error::{RenderError, Result};
use std::path::Path;

pub use socnav_records::train_csv::{Episode, TrainLog, Validation};

/// Reads `train.csv` at `path` (see [`socnav_records::train_csv::read`]).
pub fn read(path: &Path) -> Result<TrainLog> {
    Ok(socnav_records::train_csv::read(path)?)
}

/// Parses the text of a `train.csv`; `name` labels errors.
pub fn parse(text: &str, name: &str) -> Result<TrainLog> {
    Ok(socnav_records::train_csv::parse(text, name)?)
}

/// Parses the bytes of a `train.csv` (not necessarily UTF-8); `name` labels errors. For
/// tests and fuzzing.
pub fn parse_bytes(bytes: &[u8], name: &str) -> Result<TrainLog> {
    Ok(socnav_records::train_csv::parse_bytes(bytes, name)?)
}

impl From<socnav_records::train_csv::CsvError> for RenderError {
    fn from(e: socnav_records::train_csv::CsvError) -> Self {
        use socnav_records::train_csv::CsvError;
        match e {
            CsvError::Io { path, source } => RenderError::Io {
                what: "reading",
                path,
                cause: source,
            },
            CsvError::Bad {
                path,
                line,
                message,
            } => RenderError::Csv {
                path,
                line,
                message,
            },
        }
    }
}
