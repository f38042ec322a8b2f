//! Reading `train.csv` (as `socnav train` writes it, see `socnav_learn::train_log`) into
//! per-stage records, and the moving-window series the learning curves plot.
//!
//! Columns are found by header name, so added columns do not break old readers; a missing
//! required column, a row with the wrong field count or an unparsable number is an error
//! naming the file, line and column.

use crate::error::{RenderError, Result};
use std::path::Path;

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
pub fn read(path: &Path) -> Result<TrainLog> {
    let file = std::fs::File::open(path).map_err(RenderError::read(path))?;
    parse_from(
        std::io::BufReader::new(file),
        &path.display().to_string(),
        Some(path),
    )
}

/// Parses the text of a `train.csv`; `name` labels errors.
pub fn parse(text: &str, name: &str) -> Result<TrainLog> {
    parse_from(text.as_bytes(), name, None)
}

/// Parses the bytes of a `train.csv` (not necessarily UTF-8); `name` labels errors. For
/// tests and fuzzing.
pub fn parse_bytes(bytes: &[u8], name: &str) -> Result<TrainLog> {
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

fn parse_from(mut r: impl std::io::BufRead, name: &str, path: Option<&Path>) -> Result<TrainLog> {
    let err = |line: usize, message: String| RenderError::Csv {
        path: name.to_string(),
        line,
        message,
    };
    let mut buf = Vec::new();
    let mut n = 0;
    let mut next = |buf: &mut Vec<u8>| -> Result<Option<(usize, String)>> {
        loop {
            n += 1;
            match crate::episodes::next_line(&mut r, buf, MAX_CSV_LINE_BYTES, name, n, path)? {
                None => return Ok(None),
                Some(l) if l.trim().is_empty() => continue,
                Some(l) => return Ok(Some((n, l.to_string()))),
            }
        }
    };
    let Some((_, header)) = next(&mut buf)? else {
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
    while let Some((n, line)) = next(&mut buf)? {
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
        let num = |k: usize| -> Result<Option<f64>> {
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
        let val = || -> Result<Validation> {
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
            "test" => log.test = Some(val()?),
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

    const HEAD: &str = "stage,episode,outcome,time,discounted_return,epsilon,loss,success_rate,collision_rate,timeout_rate,nav_time,total_reward,wall_seconds,steps_per_second\n";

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
}
