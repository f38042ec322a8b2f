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

use crate::lines::LineError;
use std::path::Path;

/// Why a record CSV (`train.csv`, `predictor.csv`) could not be read.
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// The file could not be opened or read.
    #[error("reading {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file has no header, no data rows, or a bad line or field.
    #[error("{path}:{line}: {message}")]
    Bad {
        /// The file (or the label given to [`parse`]).
        path: String,
        /// 1-based line number (1 = header).
        line: usize,
        /// What is wrong, naming the column.
        message: String,
    },
}

/// The header line of `train.csv` (the columns [`Row::to_line`] writes, in order).
pub const HEADER: &str = "stage,episode,outcome,time,discounted_return,epsilon,loss,success_rate,collision_rate,timeout_rate,nav_time,total_reward,wall_seconds,steps_per_second\n";

/// The stage a row belongs to (the `stage` column).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Stage {
    /// One imitation-learning demonstration episode.
    #[default]
    Il,
    /// One imitation-learning epoch (its loss).
    IlEpoch,
    /// One reinforcement-learning episode.
    Rl,
    /// A validation run during RL.
    Val,
    /// The final test.
    Test,
}

impl Stage {
    /// Every stage, in the order a run writes them.
    pub const ALL: [Stage; 5] = [
        Stage::Il,
        Stage::IlEpoch,
        Stage::Rl,
        Stage::Val,
        Stage::Test,
    ];

    /// The name in the `stage` column.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Il => "il",
            Stage::IlEpoch => "il_epoch",
            Stage::Rl => "rl",
            Stage::Val => "val",
            Stage::Test => "test",
        }
    }
}

/// The evaluation figures of a `val` or `test` row.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RowMetrics {
    /// Success rate.
    pub success_rate: f64,
    /// Collision rate.
    pub collision_rate: f64,
    /// Timeout rate.
    pub timeout_rate: f64,
    /// Mean navigation time of successful episodes, seconds.
    pub nav_time: f64,
    /// Mean discounted return (`total_reward` column).
    pub total_reward: f64,
}

/// One line of `train.csv`, as a run writes it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Row {
    /// Stage of the row.
    pub stage: Stage,
    /// Episode (or epoch) index within the stage.
    pub episode: usize,
    /// Outcome name (episode rows).
    pub outcome: Option<&'static str>,
    /// Episode time, seconds.
    pub time: Option<f64>,
    /// Discounted return.
    pub discounted_return: Option<f64>,
    /// Exploration rate.
    pub epsilon: Option<f64>,
    /// Mean batch loss after the episode (or the epoch's loss).
    pub loss: Option<f32>,
    /// Validation / test figures.
    pub metrics: Option<RowMetrics>,
    /// Seconds since the run started (counted on across resumes).
    pub wall_seconds: f64,
    /// Environment steps per second over the last episode (episode rows).
    pub steps_per_second: Option<f64>,
}

impl Row {
    /// The row as a line of `train.csv` (with its line end), columns as in [`HEADER`].
    /// Numbers print in Rust's shortest round-trip form; the wall time to milliseconds.
    pub fn to_line(&self) -> String {
        let o = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        let m = self.metrics.as_ref();
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{:.3},{}\n",
            self.stage.name(),
            self.episode,
            self.outcome.unwrap_or(""),
            o(self.time),
            o(self.discounted_return),
            o(self.epsilon),
            self.loss.map(|l| l.to_string()).unwrap_or_default(),
            o(m.map(|m| m.success_rate)),
            o(m.map(|m| m.collision_rate)),
            o(m.map(|m| m.timeout_rate)),
            o(m.map(|m| m.nav_time)),
            o(m.map(|m| m.total_reward)),
            self.wall_seconds,
            o(self.steps_per_second),
        )
    }
}

/// One RL episode row.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode {
    /// RL episode index.
    pub episode: usize,
    /// `reach_goal`, `collision`, `timeout`.
    pub outcome: String,
    /// Discounted return.
    pub discounted_return: Option<f64>,
    /// Exploration rate.
    pub epsilon: Option<f64>,
    /// Mean batch loss after the episode.
    pub loss: Option<f64>,
}

/// One validation (or test) row.
#[derive(Clone, Debug, PartialEq)]
pub struct Validation {
    /// RL episode at which it ran.
    pub episode: usize,
    /// Success rate.
    pub success_rate: Option<f64>,
    /// Collision rate.
    pub collision_rate: Option<f64>,
    /// Timeout rate.
    pub timeout_rate: Option<f64>,
    /// Mean discounted return.
    pub total_reward: Option<f64>,
}

/// A training run's records.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrainLog {
    /// RL episodes, in order.
    pub rl: Vec<Episode>,
    /// Validations during RL.
    pub val: Vec<Validation>,
    /// Imitation-learning epoch losses `(epoch, loss)`.
    pub il_loss: Vec<(usize, f64)>,
    /// Imitation demonstration episodes.
    pub il_episodes: usize,
    /// The final test row, if the run finished.
    pub test: Option<Validation>,
    /// Wall time of the last row that logs one, seconds: the run's wall time so far,
    /// counted on across resumes (`None` without a `wall_seconds` column or value).
    pub wall_seconds: Option<f64>,
    /// Bytes of the file before its first `test` row (all of it without one): what a run
    /// that goes on keeps (it tests again at its end).
    pub bytes_before_test: u64,
}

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

/// Trailing moving average of `values` over `window` points (shorter at the start).
pub fn moving_mean(values: &[(usize, f64)], window: usize) -> Vec<(f64, f64)> {
    let w = window.max(1);
    let mut sum = 0.0;
    let mut out = Vec::with_capacity(values.len());
    for (i, &(x, v)) in values.iter().enumerate() {
        sum += v;
        if i >= w {
            sum -= values[i - w].1;
        }
        out.push((x as f64, sum / (i + 1).min(w) as f64));
    }
    out
}

impl TrainLog {
    /// Moving-window rate of RL episodes ending in `outcome`.
    pub fn rate(&self, outcome: &str, window: usize) -> Vec<(f64, f64)> {
        let v: Vec<(usize, f64)> = self
            .rl
            .iter()
            .map(|e| (e.episode, if e.outcome == outcome { 1.0 } else { 0.0 }))
            .collect();
        moving_mean(&v, window)
    }

    /// Moving-window mean of a per-episode figure (episodes without it are skipped).
    pub fn smoothed(&self, f: impl Fn(&Episode) -> Option<f64>, window: usize) -> Vec<(f64, f64)> {
        let v: Vec<(usize, f64)> = self
            .rl
            .iter()
            .filter_map(|e| f(e).map(|x| (e.episode, x)))
            .collect();
        moving_mean(&v, window)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = HEADER;

    #[test]
    fn stages_are_split_and_fields_parsed() {
        let text = format!(
            "{HEAD}il,0,reach_goal,12.75,0.26,,,,,,,,0.001,5\nil_epoch,0,,,,,0.01,,,,,,1.0,\nval,0,,,,,,0.93,0.07,0,10.9,0.24,309.0,\nrl,0,collision,4,-0.18,0.5,0.002,,,,,,310.0,700\nrl,1,reach_goal,11,0.3,0.49,0.001,,,,,,311.0,700\ntest,2,,,,,,1,0,0,10.7,0.33,400,\n"
        );
        let log = parse(&text, "t.csv").unwrap();
        assert_eq!(
            (
                log.il_episodes,
                log.il_loss.len(),
                log.rl.len(),
                log.val.len()
            ),
            (1, 1, 2, 1)
        );
        assert_eq!(log.rl[0].outcome, "collision");
        assert_eq!(log.rl[1].epsilon, Some(0.49));
        assert_eq!(log.val[0].success_rate, Some(0.93));
        assert_eq!(log.test.as_ref().unwrap().success_rate, Some(1.0));
        assert_eq!(log.wall_seconds, Some(400.0), "the last row's wall time");
        assert_eq!(log.rate("reach_goal", 10), vec![(0.0, 0.0), (1.0, 0.5)]);
    }

    #[test]
    fn wall_time_is_the_last_logged_one_and_absent_without_the_column() {
        // The last row leaves wall_seconds empty: the time before it counts.
        let text = format!(
            "{HEAD}rl,0,collision,4,-0.18,0.5,0.002,,,,,,310.0,700\nrl,1,reach_goal,11,0.3,0.49,0.001,,,,,,,\n"
        );
        assert_eq!(parse(&text, "t.csv").unwrap().wall_seconds, Some(310.0));
        let old = "stage,episode,outcome\nrl,0,timeout\n";
        assert_eq!(parse(old, "t.csv").unwrap().wall_seconds, None);
    }

    #[test]
    fn empty_or_headless_csv_is_an_error_naming_the_file() {
        let e = parse("", "runs/x/train.csv").unwrap_err().to_string();
        assert!(
            e.contains("runs/x/train.csv:1") && e.contains("empty"),
            "{e}"
        );
        let e = parse(HEAD, "t.csv").unwrap_err().to_string();
        assert!(e.contains("no data rows"), "{e}");
        let e = parse("foo,bar\n1,2\n", "t.csv").unwrap_err().to_string();
        assert!(e.contains("missing column `stage`"), "{e}");
    }

    #[test]
    fn garbled_row_names_line_and_column() {
        let e = parse(
            &format!("{HEAD}rl,0,collision,4,abc,0.5,0.002,,,,,,310.0,700\n"),
            "t.csv",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("t.csv:2") && e.contains("discounted_return") && e.contains("abc"),
            "{e}"
        );
        let e = parse(&format!("{HEAD}rl,0,collision,4\n"), "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.csv:2") && e.contains("truncated"), "{e}");
    }

    #[test]
    fn values_outside_their_range_name_line_and_column() {
        let row = |s: &str| {
            parse(&format!("{HEAD}{s}\n"), "t.csv")
                .unwrap_err()
                .to_string()
        };
        let e = row("rl,0,collision,4,NaN,0.5,0.002,,,,,,310.0,700");
        assert!(
            e.contains("t.csv:2") && e.contains("`discounted_return`") && e.contains("finite"),
            "{e}"
        );
        let e = row("val,0,,,,,,1.5,0,0,10.9,0.24,309.0,");
        assert!(e.contains("`success_rate`") && e.contains("[0, 1]"), "{e}");
        let e = row("rl,0,exploded,4,0.1,0.5,0.002,,,,,,310.0,700");
        assert!(e.contains("unknown outcome `exploded`"), "{e}");
        let e = row("rl,99999999999,collision,4,0.1,0.5,0.002,,,,,,310.0,700");
        assert!(e.contains("`episode`"), "{e}");
    }

    #[test]
    fn moving_mean_uses_a_trailing_window() {
        let v = [(0, 1.0), (1, 0.0), (2, 1.0), (3, 1.0)];
        let m = moving_mean(&v, 2);
        assert_eq!(m, vec![(0.0, 1.0), (1.0, 0.5), (2.0, 0.5), (3.0, 1.0)]);
    }

    #[test]
    fn every_row_the_writer_makes_is_read_back_as_written() {
        let m = RowMetrics {
            success_rate: 0.9,
            collision_rate: 0.05,
            timeout_rate: 0.05,
            nav_time: 10.5,
            total_reward: 0.25,
        };
        let rows = [
            Row {
                stage: Stage::Il,
                outcome: Some("reach_goal"),
                time: Some(12.75),
                wall_seconds: 0.0015,
                ..Row::default()
            },
            Row {
                stage: Stage::IlEpoch,
                loss: Some(0.01),
                wall_seconds: 1.0,
                ..Row::default()
            },
            Row {
                stage: Stage::Val,
                metrics: Some(m),
                wall_seconds: 2.0,
                ..Row::default()
            },
            Row {
                stage: Stage::Rl,
                episode: 3,
                outcome: Some("timeout"),
                discounted_return: Some(-0.1),
                epsilon: Some(0.4),
                loss: Some(0.002),
                wall_seconds: 3.25,
                steps_per_second: Some(700.0),
                ..Row::default()
            },
            Row {
                stage: Stage::Test,
                episode: 4,
                metrics: Some(m),
                wall_seconds: 4.0,
                ..Row::default()
            },
        ];
        let text: String = std::iter::once(HEADER.to_string())
            .chain(rows.iter().map(Row::to_line))
            .collect();
        assert!(text.starts_with("stage,episode,"));
        assert!(
            text.contains("\nil,0,reach_goal,12.75,,,,,,,,,0.002,\n"),
            "{text}"
        );
        let log = parse(&text, "t.csv").unwrap();
        assert_eq!(
            (log.il_episodes, log.il_loss.as_slice()),
            (1, &[(0, 0.01)][..])
        );
        assert_eq!(log.val[0].success_rate, Some(0.9));
        assert_eq!(
            log.rl[0],
            Episode {
                episode: 3,
                outcome: "timeout".into(),
                discounted_return: Some(-0.1),
                epsilon: Some(0.4),
                loss: Some(0.002)
            }
        );
        assert_eq!(log.test.unwrap().total_reward, Some(0.25));
        assert_eq!(log.wall_seconds, Some(4.0));
        assert_eq!(
            Stage::ALL.map(Stage::name),
            ["il", "il_epoch", "rl", "val", "test"]
        );
    }
}
