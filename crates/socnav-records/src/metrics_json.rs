//! `metrics.json`: the schema of an evaluation's aggregate metrics ([`Metrics`], written
//! by `socnav_eval::Evaluation::write`) and its one reader ([`read`], [`parse`],
//! [`read_dir`]), which checks every value so plots, reports and experiments can trust
//! them. The metrics are computed by `socnav_eval::aggregate`; their definitions
//! are in `docs/file-formats.md`.

use crate::json_error::describe;
use crate::names::eval::METRICS_JSON;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The metrics of one evaluated suite. Every `*_ci` is a 95 % interval `[low, high]`;
/// figures without data (e.g. nav time with no success) are `null` in JSON, except
/// `nav_time`, which is CrowdNav's time limit then (as CrowdNav prints it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Episodes evaluated.
    pub episodes: usize,
    /// Episodes reaching the goal / episodes.
    pub success_rate: f64,
    /// Wilson interval.
    pub success_rate_ci: [f64; 2],
    /// Episodes ending in collision / episodes.
    pub collision_rate: f64,
    /// Wilson interval.
    pub collision_rate_ci: [f64; 2],
    /// Episodes ending at the time limit / episodes.
    pub timeout_rate: f64,
    /// Wilson interval.
    pub timeout_rate_ci: [f64; 2],
    /// Mean time of successful episodes, seconds (the time limit when none succeeded).
    pub nav_time: f64,
    /// Normal interval (`null` when fewer than one success).
    pub nav_time_ci: Option<[f64; 2]>,
    /// Mean discounted return (CrowdNav's "total reward").
    pub discounted_reward: f64,
    /// Normal interval.
    pub discounted_reward_ci: [f64; 2],
    /// Danger steps / all steps.
    pub discomfort_frequency: f64,
    /// Cluster-bootstrap interval over episodes.
    pub discomfort_frequency_ci: Option<[f64; 2]>,
    /// Mean closest gap over Danger steps, metres.
    pub min_separation_in_danger: Option<f64>,
    /// Cluster-bootstrap interval over episodes.
    pub min_separation_in_danger_ci: Option<[f64; 2]>,
    /// Mean path length of successful episodes, metres.
    pub path_length: Option<f64>,
    /// Normal interval.
    pub path_length_ci: Option<[f64; 2]>,
    /// Success weighted by straight / max(path, straight).
    pub spl: f64,
    /// Normal interval.
    pub spl_ci: [f64; 2],
    /// Mean over episodes of the smallest robot–human gap, metres.
    pub min_distance: Option<f64>,
    /// Normal interval.
    pub min_distance_ci: Option<[f64; 2]>,
    /// Mean absolute jerk, m/s^3.
    pub jerk: Option<f64>,
    /// Normal interval.
    pub jerk_ci: Option<[f64; 2]>,
    /// Mean share of time with a human centre within 0.45 m.
    pub intimate_intrusion: f64,
    /// Mean share of time with a human centre within 1.2 m.
    pub personal_intrusion: f64,
    /// Mean over episodes of the smallest time to collision, seconds.
    pub min_time_to_collision: Option<f64>,
    /// Share of humans that never reach their goal, over timed-out episodes only (where
    /// the humans had the whole time limit).
    pub humans_stuck: Option<f64>,
    /// CrowdNav's "frequency of being in danger": Danger steps / (sum of episode times,
    /// timeouts counted as the time limit, divided by the time step).
    pub crowdnav_danger_frequency: f64,
}

/// A `metrics.json` that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum MetricsError {
    /// The file could not be opened or read.
    #[error("reading {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not a metrics file (too large, not text, not JSON of this schema).
    #[error("{path}: {message}")]
    Json {
        /// The file (or the label given to [`parse`]).
        path: String,
        /// What is wrong, with the JSON path of the bad value.
        message: String,
    },
    /// A value is outside its range.
    #[error("{path}: {message}")]
    Field {
        /// The file (or the label given to [`parse`]).
        path: String,
        /// The field (`success_rate`, `nav_time_ci[0]`, ...).
        field: String,
        /// The field, its value and the accepted range.
        message: String,
    },
}

/// `DIR/metrics.json`, else `DIR/test/metrics.json` (training runs), else `DIR` itself
/// when it is a file.
pub fn find(dir: &Path) -> Option<PathBuf> {
    if dir.is_file() {
        return Some(dir.to_path_buf());
    }
    [dir.join(METRICS_JSON), dir.join("test").join(METRICS_JSON)]
        .into_iter()
        .find(|p| p.is_file())
}

/// Largest accepted `metrics.json`, bytes (the file `socnav eval` writes is about 2 KB).
pub const MAX_METRICS_BYTES: u64 = 16 << 20;

/// Reads a `metrics.json` and checks every value the plots and reports use (see
/// [`check`]).
pub fn read(path: &Path) -> Result<Metrics, MetricsError> {
    use std::io::Read;
    let io = |source| MetricsError::Io {
        path: path.display().to_string(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(MAX_METRICS_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_METRICS_BYTES {
        return Err(MetricsError::Json {
            path: path.display().to_string(),
            message: format!(
                "larger than {} MiB, the most accepted for a metrics file (not a file `socnav eval` wrote?)",
                MAX_METRICS_BYTES >> 20
            ),
        });
    }
    parse(&bytes, &path.display().to_string())
}

/// Parses and checks the bytes of a `metrics.json`; `name` labels errors. For tests and
/// fuzzing.
pub fn parse(bytes: &[u8], name: &str) -> Result<Metrics, MetricsError> {
    let json = |message: String| MetricsError::Json {
        path: name.to_string(),
        message,
    };
    if let Some(i) = bytes.iter().position(|&b| b == 0) {
        return Err(json(format!(
            "NUL byte at byte {} (a file cut short while being written, or not a text file)",
            i + 1
        )));
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        json(format!(
            "not UTF-8 text (invalid byte at byte {})",
            e.valid_up_to() + 1
        ))
    })?;
    let m: Metrics =
        serde_json::from_str(text).map_err(|e| json(describe(text, &e, "metrics file")))?;
    check(&m).map_err(|(field, message)| MetricsError::Field {
        path: name.to_string(),
        field,
        message,
    })?;
    Ok(m)
}

/// Checks the values of `m`: at least one episode; rates, shares, their intervals and SPL
/// in [0, 1] (the rates' Wilson and bootstrap intervals too); times, distances, lengths
/// and jerk finite and >= 0 (their normal intervals finite); the return and the smallest
/// gap (negative after a collision) finite; every interval
/// `[lo, hi]` with `lo <= hi`. The error is `(field, message)`.
pub fn check(m: &Metrics) -> Result<(), (String, String)> {
    let bad = |field: &str, v: f64, range: &str| {
        Err((
            field.to_string(),
            format!("`{field}` = {v} is outside its range (must be {range})"),
        ))
    };
    if m.episodes == 0 {
        return Err((
            "episodes".into(),
            "`episodes` = 0: no episodes were evaluated".into(),
        ));
    }
    let unit = |field: &str, v: f64| {
        if v.is_finite() && (0.0..=1.0).contains(&v) {
            Ok(())
        } else {
            bad(field, v, "in [0, 1]")
        }
    };
    let non_neg = |field: &str, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            bad(field, v, "a finite number >= 0")
        }
    };
    let finite = |field: &str, v: f64| {
        if v.is_finite() {
            Ok(())
        } else {
            bad(field, v, "a finite number")
        }
    };
    type Check<'a> = &'a dyn Fn(&str, f64) -> Result<(), (String, String)>;
    let interval = |field: &str, ci: Option<[f64; 2]>, each: Check| {
        let Some([lo, hi]) = ci else {
            return Ok(());
        };
        each(&format!("{field}[0]"), lo)?;
        each(&format!("{field}[1]"), hi)?;
        if lo > hi {
            return Err((
                field.to_string(),
                format!("`{field}` = [{lo}, {hi}] has its lower end above its upper end"),
            ));
        }
        Ok(())
    };
    for (f, v, ci) in [
        ("success_rate", m.success_rate, m.success_rate_ci),
        ("collision_rate", m.collision_rate, m.collision_rate_ci),
        ("timeout_rate", m.timeout_rate, m.timeout_rate_ci),
    ] {
        unit(f, v)?;
        interval(&format!("{f}_ci"), Some(ci), &unit)?;
    }
    unit("discomfort_frequency", m.discomfort_frequency)?;
    interval("discomfort_frequency_ci", m.discomfort_frequency_ci, &unit)?;
    non_neg("nav_time", m.nav_time)?;
    interval("nav_time_ci", m.nav_time_ci, &finite)?;
    finite("discounted_reward", m.discounted_reward)?;
    interval(
        "discounted_reward_ci",
        Some(m.discounted_reward_ci),
        &finite,
    )?;
    for (f, v, ci) in [
        (
            "min_separation_in_danger",
            m.min_separation_in_danger,
            m.min_separation_in_danger_ci,
        ),
        ("path_length", m.path_length, m.path_length_ci),
        ("jerk", m.jerk, m.jerk_ci),
        ("min_time_to_collision", m.min_time_to_collision, None),
    ] {
        if let Some(v) = v {
            non_neg(f, v)?;
        }
        // Normal intervals of small samples may reach below 0.
        interval(&format!("{f}_ci"), ci, &finite)?;
    }
    // The smallest gap is negative in an episode that ends in a collision.
    if let Some(v) = m.min_distance {
        finite("min_distance", v)?;
    }
    interval("min_distance_ci", m.min_distance_ci, &finite)?;
    unit("spl", m.spl)?;
    interval("spl_ci", Some(m.spl_ci), &finite)?;
    for (f, v) in [
        ("intimate_intrusion", Some(m.intimate_intrusion)),
        ("personal_intrusion", Some(m.personal_intrusion)),
        ("humans_stuck", m.humans_stuck),
    ] {
        if let Some(v) = v {
            unit(f, v)?;
        }
    }
    non_neg("crowdnav_danger_frequency", m.crowdnav_danger_frequency)?;
    Ok(())
}

/// Reads the metrics of an evaluation (or training) directory (see [`find`]).
pub fn read_dir(dir: &Path) -> Result<Metrics, MetricsError> {
    let Some(p) = find(dir) else {
        return Err(MetricsError::Io {
            path: dir.join(METRICS_JSON).display().to_string(),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "no metrics.json (nor test/metrics.json) in this directory",
            ),
        });
    };
    read(&p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metrics() -> serde_json::Value {
        serde_json::json!({"episodes": 6, "success_rate": 0.5, "success_rate_ci": [0.2, 0.8],
            "collision_rate": 0.5, "collision_rate_ci": [0.2, 0.8], "timeout_rate": 0.0,
            "timeout_rate_ci": [0.0, 0.4], "nav_time": 10.0, "nav_time_ci": [9.0, 11.0],
            "discounted_reward": 0.1, "discounted_reward_ci": [-0.2, 0.4],
            "discomfort_frequency": 0.1, "discomfort_frequency_ci": [0.0, 0.2],
            "min_separation_in_danger": 0.1, "min_separation_in_danger_ci": [0.05, 0.15],
            "path_length": 8.0, "path_length_ci": [-1.0, 17.0], "spl": 0.4, "spl_ci": [-0.1, 0.9],
            "min_distance": -0.17, "min_distance_ci": [-0.5, 0.2], "jerk": 1.0, "jerk_ci": [-0.5, 2.5],
            "intimate_intrusion": 0.0, "personal_intrusion": 0.1, "min_time_to_collision": 0.5,
            "humans_stuck": null, "crowdnav_danger_frequency": 0.1})
    }

    #[test]
    fn collisions_negative_gaps_and_wide_small_sample_intervals_are_accepted() {
        let m = parse(metrics().to_string().as_bytes(), "m.json").unwrap();
        assert_eq!(m.min_distance, Some(-0.17));
    }

    #[test]
    fn a_rate_outside_zero_one_is_refused_naming_the_field() {
        let mut v = metrics();
        v["personal_intrusion"] = serde_json::json!(1.5);
        match parse(v.to_string().as_bytes(), "m.json") {
            Err(MetricsError::Field { field, .. }) => assert_eq!(field, "personal_intrusion"),
            other => panic!("{other:?}"),
        }
    }
}
