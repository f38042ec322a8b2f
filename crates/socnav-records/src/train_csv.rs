//! `train.csv`, the row-per-step record of a training run: its schema (the header and
//! [`Row`], what `socnav train` writes), and the one reader ([`read`] -> [`TrainLog`]) that
//! plots, reports, experiments and resumes use.
//!
//! Columns are found by header name, so added columns do not break old readers; a missing
//! required column, a row with the wrong field count or an unparsable number is an error
//! naming the file, line and column.
//!
//! ```
//! use socnav_records::train_csv::{self, Row, Stage, HEADER};
//! let row = Row { stage: Stage::Rl, episode: 0, outcome: Some("reach_goal"), epsilon: Some(0.5), ..Row::default() };
//! let log = train_csv::parse(&format!("{HEADER}{}", row.to_line()), "train.csv").unwrap();
//! assert_eq!(log.rl[0].outcome, "reach_goal");
//! ```
//!
//! Its parts are files of one concept each, re-exported here: `train_csv_row` (the
//! schema: [`HEADER`], [`Stage`], [`Row`], and [`CsvError`]), `train_csv_log` (what a
//! read gives: [`TrainLog`] with its [`Episode`]s and [`Validation`]s, and the moving
//! windows of the plots) and `train_csv_read` (the one reader and its bounds).

pub use crate::train_csv_log::{Episode, TrainLog, Validation, moving_mean};
pub use crate::train_csv_read::{
    MAX_CSV_LINE_BYTES, MAX_EPISODE, OUTCOMES, parse, parse_bytes, read,
};
pub use crate::train_csv_row::{CsvError, HEADER, Row, RowMetrics, Stage};

#[cfg(test)]
#[path = "train_csv_tests.rs"]
mod tests;
