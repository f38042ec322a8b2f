//! The one reader of `train.csv` ([`read`], [`parse`], [`parse_bytes`]): columns found
//! by header name, every number checked against its column's range, bounded lines, errors
//! naming the file, line and column. Public through `crate::train_csv`.

use crate::lines::LineError;
use crate::train_csv_log::{Episode, TrainLog, Validation};
use crate::train_csv_row::CsvError;
use std::path::Path;

/// Longest accepted line of `train.csv` (or `predictor.csv`), bytes; rows are about
/// 100 bytes.
pub const MAX_CSV_LINE_BYTES: usize = 64 << 10;

/// Largest accepted RL episode index.
pub const MAX_EPISODE: usize = 1_000_000_000;

/// The outcome names an `rl` row may hold (`socnav_sim::Outcome::name`).
pub const OUTCOMES: [&str; 5] = ["reach_goal", "collision", "timeout", "danger", "nothing"];

/// Reads `train.csv` at `path`, line by line (a file of any size costs memory for its
/// records only; a line longer than [`MAX_CSV_LINE_BYTES`] is an error).
pub fn read(path: &Path) -> Result<TrainLog, CsvError> {
    let file = crate::read::open_regular(path).map_err(|source| CsvError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse_from(
        std::io::BufReader::new(file),
        &path.display().to_string(),
        Some(path),
    )
}

/// Parses the text of a `train.csv`; `name` labels errors.
pub fn parse(text: &str, name: &str) -> Result<TrainLog, CsvError> {
    parse_from(text.as_bytes(), name, None)
}

/// Parses the bytes of a `train.csv` (not necessarily UTF-8); `name` labels errors. For
/// tests and fuzzing.
pub fn parse_bytes(bytes: &[u8], name: &str) -> Result<TrainLog, CsvError> {
    parse_from(bytes, name, None)
}

/// Accepted range of each numeric column (all must be finite): `(column, lo, hi)`.
const RANGES: [(&str, f64, f64); 9] = [
    ("outcome", 0.0, 0.0),
    ("discounted_return", -f64::MAX, f64::MAX),
    ("epsilon", 0.0, 1.0),
    ("loss", 0.0, f64::MAX),
    ("success_rate", 0.0, 1.0),
    ("collision_rate", 0.0, 1.0),
    ("timeout_rate", 0.0, 1.0),
    ("total_reward", -f64::MAX, f64::MAX),
    ("wall_seconds", 0.0, f64::MAX),
];

fn parse_from(
    mut r: impl std::io::BufRead,
    name: &str,
    path: Option<&Path>,
) -> Result<TrainLog, CsvError> {
    let err = |line: usize, message: String| CsvError::Bad {
        path: name.to_string(),
        line,
        message,
    };
    let mut buf = Vec::new();
    let mut n = 0;
    let mut offset = 0u64;
    // Each line with its number and the byte offset where it starts.
    let mut next =
        |buf: &mut Vec<u8>| -> Result<Option<(usize, String, u64)>, CsvError> {
            loop {
                n += 1;
                let line = crate::lines::next_line_with_len(&mut r, buf, MAX_CSV_LINE_BYTES)
                    .map_err(|e| match e {
                        LineError::Io(source) => CsvError::Io {
                            path: path
                                .map_or_else(|| name.to_string(), |p| p.display().to_string()),
                            source,
                        },
                        LineError::Bad(message) => CsvError::Bad {
                            path: name.to_string(),
                            line: n,
                            message,
                        },
                    })?;
                let start = offset;
                match line {
                    None => return Ok(None),
                    Some((l, len)) => {
                        offset += len as u64;
                        if !l.trim().is_empty() {
                            return Ok(Some((n, l.to_string(), start)));
                        }
                    }
                }
            }
        };
    let Some((_, header, _)) = next(&mut buf)? else {
        return Err(err(1, "empty file: no header line".into()));
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |n: &str| cols.iter().position(|c| *c == n);
    let need =
        |n: &str| col(n).ok_or_else(|| err(1, format!("missing column `{n}` (header: {header})")));
    let (stage_i, ep_i) = (need("stage")?, need("episode")?);
    let opt_cols = RANGES.map(|(c, _, _)| col(c));
    let mut log = TrainLog::default();
    let mut rows = 0;
    let mut test_at = None;
    while let Some((n, line, start)) = next(&mut buf)? {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != cols.len() {
            return Err(err(
                n,
                format!(
                    "{} fields, the header has {} (truncated line?)",
                    f.len(),
                    cols.len()
                ),
            ));
        }
        let num = |k: usize| -> Result<Option<f64>, CsvError> {
            let (name, lo, hi) = RANGES[k];
            match opt_cols[k].map(|k| f[k].trim()) {
                None | Some("") => Ok(None),
                Some(s) => {
                    let v: f64 = s
                        .parse()
                        .map_err(|_| err(n, format!("column `{name}`: `{s}` is not a number")))?;
                    if !v.is_finite() {
                        return Err(err(
                            n,
                            format!("column `{name}`: `{s}` is not a finite number"),
                        ));
                    }
                    if v < lo || v > hi {
                        let range = if hi == f64::MAX {
                            format!(">= {lo}")
                        } else {
                            format!("in [{lo}, {hi}]")
                        };
                        return Err(err(
                            n,
                            format!("column `{name}`: {s} is outside its range (must be {range})"),
                        ));
                    }
                    Ok(Some(v))
                }
            }
        };
        let e = f[ep_i].trim();
        let episode: usize = e
            .parse()
            .ok()
            .filter(|e| *e <= MAX_EPISODE)
            .ok_or_else(|| {
                err(
                    n,
                    format!("column `episode`: `{e}` is not a whole number in 0..={MAX_EPISODE}"),
                )
            })?;
        if let Some(w) = num(8)? {
            log.wall_seconds = Some(w);
        }
        let val = || -> Result<Validation, CsvError> {
            Ok(Validation {
                episode,
                success_rate: num(4)?,
                collision_rate: num(5)?,
                timeout_rate: num(6)?,
                total_reward: num(7)?,
            })
        };
        match f[stage_i].trim() {
            "rl" => {
                let outcome = opt_cols[0].map(|k| f[k].trim()).unwrap_or_default();
                if opt_cols[0].is_some() && !OUTCOMES.contains(&outcome) {
                    return Err(err(
                        n,
                        format!(
                            "column `outcome`: unknown outcome `{outcome}` for an rl row (one of {})",
                            OUTCOMES.join(", ")
                        ),
                    ));
                }
                log.rl.push(Episode {
                    episode,
                    outcome: outcome.to_string(),
                    discounted_return: num(1)?,
                    epsilon: num(2)?,
                    loss: num(3)?,
                })
            }
            "val" => log.val.push(val()?),
            "test" => {
                test_at.get_or_insert(start);
                log.test = Some(val()?)
            }
            "il" => log.il_episodes += 1,
            "il_epoch" => {
                if let Some(l) = num(3)? {
                    log.il_loss.push((episode, l));
                }
            }
            other => return Err(err(n, format!("column `stage`: unknown stage `{other}`"))),
        }
        rows += 1;
    }
    if rows == 0 {
        return Err(err(1, "no data rows after the header".into()));
    }
    log.bytes_before_test = test_at.unwrap_or(offset);
    Ok(log)
}
