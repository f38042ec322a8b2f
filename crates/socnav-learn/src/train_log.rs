//! The run's text records: one `train.csv` row per episode / epoch / validation / test, and
//! `train.log`. Both files are cut back to their checkpointed length on resume, so a resumed
//! run's records equal an uninterrupted run's.

use crate::run_guard::{Fnv64, check_len};
use crate::train_error::{TrainError, io};
pub use crate::train_events::TrainRow;
use socnav_records::train_csv::{Row, RowMetrics};
use std::io::Write;
use std::path::Path;

/// The header line of `train.csv` (the records' schema).
pub const CSV_HEADER: &str = socnav_records::train_csv::HEADER;

impl TrainRow {
    /// The row in the records' schema.
    pub fn record(&self) -> Row {
        Row {
            stage: self.stage,
            episode: self.episode,
            outcome: self.outcome,
            time: self.time,
            discounted_return: self.discounted_return,
            epsilon: self.epsilon,
            loss: self.loss,
            metrics: self.metrics.as_ref().map(|m| RowMetrics {
                success_rate: m.success_rate,
                collision_rate: m.collision_rate,
                timeout_rate: m.timeout_rate,
                nav_time: m.nav_time,
                total_reward: m.discounted_reward,
            }),
            wall_seconds: self.wall_seconds,
            steps_per_second: self.steps_per_second,
        }
    }
}

/// The open record files and their lengths.
pub struct Files {
    /// `train.csv`.
    pub csv: std::fs::File,
    /// `train.log`.
    pub log: std::fs::File,
    /// Bytes written to `train.csv`.
    pub csv_bytes: u64,
    /// Bytes written to `train.log`.
    pub log_bytes: u64,
    /// FNV-1a of everything in `train.csv` (the run's identity records it at checkpoints).
    pub csv_fnv: Fnv64,
    /// FNV-1a of everything in `train.log`.
    pub log_fnv: Fnv64,
}

impl Files {
    /// Appends a row.
    pub fn write_row(&mut self, row: &TrainRow) -> Result<(), TrainError> {
        let line = row.record().to_line();
        self.csv
            .write_all(line.as_bytes())
            .map_err(io("writing train.csv"))?;
        self.csv_bytes += line.len() as u64;
        self.csv_fnv.update(line.as_bytes());
        Ok(())
    }

    /// Appends a log line.
    pub fn log(&mut self, line: &str) -> Result<(), TrainError> {
        let text = format!("{line}\n");
        self.log
            .write_all(text.as_bytes())
            .map_err(io("writing train.log"))?;
        self.log_bytes += text.len() as u64;
        self.log_fnv.update(text.as_bytes());
        Ok(())
    }
}

/// The `wall_seconds` of the last row of the `train.csv` at `path` that has one (read by
/// the records' one reader); `None` without a readable file, the column or a timed row. A
/// finished run's is its wall time; a resumed run counts on from it, so the file's times
/// stay cumulative.
pub fn last_wall_seconds(path: &Path) -> Option<f64> {
    socnav_records::train_csv::read(path).ok()?.wall_seconds
}

/// Opens a record file: cut to `keep` bytes (resume; a file shorter than that is refused,
/// never padded) or started with `header`. Returns the file and its length.
pub fn open_truncated(
    path: &Path,
    keep: Option<u64>,
    header: &str,
) -> Result<(std::fs::File, u64), TrainError> {
    if let Some(n) = keep {
        check_len(path, n)?;
    }
    let what = format!("opening {}", path.display());
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .read(true)
        .write(true)
        .truncate(false)
        .open(path)
        .map_err(io(what.clone()))?;
    let len = match keep {
        Some(n) => {
            f.set_len(n).map_err(io(what.clone()))?;
            n
        }
        None => {
            f.set_len(0).map_err(io(what.clone()))?;
            f.write_all(header.as_bytes()).map_err(io(what.clone()))?;
            header.len() as u64
        }
    };
    use std::io::Seek;
    f.seek(std::io::SeekFrom::End(0)).map_err(io(what))?;
    Ok((f, len))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn last_wall_seconds_is_the_last_row_with_a_time_and_none_without_one() {
        let dir = std::env::temp_dir().join(format!("socnav-wall-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(socnav_records::names::run::TRAIN_CSV);
        let row = |stage: &str, wall: &str| {
            format!("{stage},1,reach_goal,10,0.1,0.1,0.01,,,,,,{wall},100\n")
        };
        std::fs::write(&path, CSV_HEADER).unwrap();
        assert_eq!(last_wall_seconds(&path), None);
        let text = format!("{CSV_HEADER}{}{}", row("rl", "12.5"), row("rl", "13.25"));
        std::fs::write(&path, text).unwrap();
        assert_eq!(last_wall_seconds(&path), Some(13.25));
        assert_eq!(last_wall_seconds(&dir.join("missing.csv")), None);
        // A header without the column.
        std::fs::write(&path, "stage,episode\nrl,1\n").unwrap();
        assert_eq!(last_wall_seconds(&path), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
