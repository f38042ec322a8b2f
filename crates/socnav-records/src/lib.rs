//! socnav-records: the files socnav writes, in one place.
//!
//! The four file schemas and the file names are public namespaces (`train_csv::read`,
//! `metrics_json::read`, `names::run::MODEL`: each file's reader, header and limits side
//! by side); the other modules are private, their items re-exported here.
//!
//! - [`names`]: every file name of a training run directory and of an evaluation output
//!   directory, so a front end (the CLI, bindings, a Ray trial) and the readers (plots,
//!   reports, the resume checks) agree on them without string literals of their own.
//! - `read`: opening the files ([`read_regular`]) a loader is given: regular files only (a device or a pipe
//!   would be read forever), and at most a given size.
//! - [`train_csv`]: the `train.csv` schema (header, [`train_csv::Row`]) and its one reader
//!   ([`train_csv::read`] -> [`train_csv::TrainLog`]), used by the trainer, plots, reports
//!   and experiments.
//! - [`predictor_csv`]: the `predictor.csv` header and its one reader (SARL_f runs).
//! - [`metrics_json`]: the `metrics.json` schema ([`metrics_json::Metrics`]) and its one
//!   reader, which checks every value.
//! - `json_error`: the error text of the JSON readers (the JSON path of the bad value).
//! - `lines`: the bounded line reader ([`next_line`]) of the record files (long lines and NUL bytes are
//!   refused at once).
//! - `output_dir`: the output directory of a job that writes a set of result files
//!   (an evaluation): new or empty, or cleared when forced ([`prepare_output_dir`]).
//! - `atomic`: the one atomic writer ([`write_atomic`]) (a temporary file in the same folder, synced, then
//!   renamed), the temporary-file naming and the clean-up of what a killed write leaves.
//!
//! ```
//! use socnav_records::{names, write_atomic};
//! let dir = std::env::temp_dir().join(format!("socnav-records-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! write_atomic(&dir.join(names::run::CONFIG_TOML), |w| w.write_all(b"seed = 0\n")).unwrap();
//! assert_eq!(std::fs::read_to_string(dir.join("config.toml")).unwrap(), "seed = 0\n");
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```

mod atomic;
mod json_error;
mod lines;
pub mod metrics_json;
pub mod names;
mod output_dir;
pub mod predictor_csv;
mod read;
pub mod train_csv;
mod train_csv_log;
mod train_csv_read;
mod train_csv_row;

pub use atomic::{AtomicFile, is_temp_file_name, remove_temp_files, temp_path, write_atomic};
pub use json_error::{describe, json_path_at, offset_of};
pub use lines::{LineError, next_line, next_line_with_len};
pub use output_dir::{OutputDirError, check_output_dir, prepare_output_dir};
pub use read::{open_regular, read_bounded, read_regular, read_regular_text, utf8};
