//! Writing and reading goal-seeking episode logs (JSON Lines of
//! [`GoalEpisodeLog`], one episode a line).
//!
//! [`GoalLogWriter`] streams the episodes of a run into a temporary file and
//! [`GoalLogWriter::commit`] renames it into place, so the file holds a whole run or is
//! left as it was. [`run_logged_episodes`] runs and logs consecutive seeds.
//!
//! [`read_goal_log`] checks every record before anything uses it, and its error names the
//! file, the line and the field (a JSON path such as `frames[12].readings[3]`):
//!
//! | field | accepted |
//! |---|---|
//! | `format`, `version` | [`GOAL_LOG_FORMAT`], [`GOAL_LOG_VERSION`] |
//! | coordinates (bounds, obstacles, goal region, robot, goal, moving obstacles) | finite, within ±[`MAX_COORD`] m |
//! | `robot_radius`, `goal_tolerance`, moving radii | `[0, `[`MAX_COORD`]`]` m |
//! | heading, commands, rewards, `distance` | finite |
//! | `time_step` | `(0, 10]` s; `frames[k].t`, `time` in `[0, 1e7]` s |
//! | `sensors` | 1 to 64 finite bearings, `range` in `(0, 100]`; every frame one reading per sensor, in `[0, range]` |
//! | `frames`, `steps` | at most [`crate::map::MAX_EPISODE_STEPS`] steps, `frames.len() == steps.len() + 1`; the same moving obstacles in every frame |
//! | `episode` | unique in the file (what `--case K` picks) |
//! | a line | at most [`MAX_LOG_LINE_BYTES`], UTF-8, no NUL byte; a file with no record is an error |

use crate::controller::GoalController;
use crate::episode::{EpisodeResult, episode_seed};
use crate::episode_log::{
    GOAL_LOG_FORMAT, GOAL_LOG_VERSION, GoalEpisodeLog, log_layout, run_logged_episode,
};
use crate::map::{GoalMap, MAX_EPISODE_STEPS};
use crate::reward::RewardParams;
use socnav_records::AtomicFile;
use socnav_records::describe;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Largest accepted |coordinate| and length, metres.
pub const MAX_COORD: f64 = 1e5;
/// Longest accepted line, bytes (a 1e6-step episode with a dozen sensors and obstacles).
pub const MAX_LOG_LINE_BYTES: usize = 1 << 30;

/// Why a goal episode log could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum GoalLogError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// A line is not a goal episode record (not JSON, a missing or mistyped field).
    #[error("{path}:{line}: {message}")]
    BadLine {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// What is wrong, with the JSON path.
        message: String,
    },
    /// A record's value is out of range.
    #[error("{path}:{line}: episode {episode}: {message}")]
    Field {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// The record's `episode`.
        episode: u64,
        /// The field, as a JSON path.
        field: String,
        /// The message, starting with the field.
        message: String,
    },
    /// The file holds no record.
    #[error("{path}: holds no goal episode records")]
    Empty {
        /// The file.
        path: String,
    },
}

/// Streams episodes into a log; nothing appears at the path before [`GoalLogWriter::commit`].
#[derive(Debug)]
pub struct GoalLogWriter {
    file: AtomicFile,
    written: usize,
}

impl GoalLogWriter {
    /// Starts writing `path`.
    pub fn create(path: &Path) -> Result<Self, GoalLogError> {
        let file = AtomicFile::create(path).map_err(|e| io(path, e))?;
        Ok(Self { file, written: 0 })
    }

    /// Appends one episode (one line).
    pub fn write(&mut self, log: &GoalEpisodeLog) -> Result<(), GoalLogError> {
        let path = self.file.path().to_path_buf();
        serde_json::to_writer(&mut self.file, log)
            .map_err(std::io::Error::other)
            .and_then(|()| self.file.write_all(b"\n"))
            .map_err(|e| io(&path, e))?;
        self.written += 1;
        Ok(())
    }

    /// Episodes written so far.
    pub fn written(&self) -> usize {
        self.written
    }

    /// Puts the file in place (flushed, synced, renamed).
    pub fn commit(self) -> Result<PathBuf, GoalLogError> {
        let path = self.file.path().to_path_buf();
        self.file.commit().map_err(|e| io(&path, e))?;
        Ok(path)
    }
}

fn io(path: &Path, source: std::io::Error) -> GoalLogError {
    GoalLogError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Runs `episodes` episodes of `controller` on `map` from seed `first` (episode `k` on
/// [`episode_seed`]`(first, k)`, as [`crate::run_episodes`]) and writes each one's log
/// to `out`, through the controller's sensors ([`log_layout`]) with the default reward
/// weights; `before_each` is called before each episode.
pub fn run_logged_episodes(
    map: &Arc<GoalMap>,
    first: u64,
    episodes: u64,
    controller: &mut dyn GoalController,
    policy: &str,
    out: &mut GoalLogWriter,
    mut before_each: impl FnMut(u64),
) -> Result<Vec<EpisodeResult>, GoalLogError> {
    let layout = log_layout(controller);
    let reward = RewardParams::default();
    let mut results = Vec::with_capacity(episodes.min(1 << 20) as usize);
    for k in 0..episodes {
        before_each(k);
        let seed = episode_seed(first, k);
        let (r, log) = run_logged_episode(map, k, seed, controller, &layout, &reward, policy);
        out.write(&log)?;
        results.push(r);
    }
    Ok(results)
}

/// Whether a record's first line is a goal episode record (its `format` field): how a
/// reader of several log kinds (the viewer) tells them apart. `Some(format)` for any
/// record with a string `format` field, `None` for one without (a crowd `episodes.jsonl`).
pub fn record_format(line: &str) -> Option<String> {
    #[derive(serde::Deserialize)]
    struct Probe {
        format: Option<serde_json::Value>,
    }
    serde_json::from_str::<Probe>(line)
        .ok()
        .and_then(|p| p.format)
        .and_then(|f| f.as_str().map(str::to_string))
}

/// Reads and checks every record of a goal episode log (module docs).
pub fn read_goal_log(path: &Path) -> Result<Vec<GoalEpisodeLog>, GoalLogError> {
    let file = socnav_records::open_regular(path).map_err(|e| io(path, e))?;
    read_from(
        std::io::BufReader::new(file),
        &path.display().to_string(),
        path,
    )
}

/// [`read_goal_log`] on bytes; `name` labels errors.
pub fn parse_goal_log(bytes: &[u8], name: &str) -> Result<Vec<GoalEpisodeLog>, GoalLogError> {
    read_from(bytes, name, Path::new(name))
}

fn read_from(
    mut r: impl BufRead,
    name: &str,
    path: &Path,
) -> Result<Vec<GoalEpisodeLog>, GoalLogError> {
    let mut logs = Vec::new();
    let mut seen = std::collections::HashMap::new();
    let mut buf = Vec::new();
    let mut n = 0;
    loop {
        n += 1;
        let bad_line = |message: String| GoalLogError::BadLine {
            path: name.to_string(),
            line: n,
            message,
        };
        let line = match socnav_records::next_line(&mut r, &mut buf, MAX_LOG_LINE_BYTES) {
            Ok(Some(l)) => l,
            Ok(None) => break,
            Err(socnav_records::LineError::Io(e)) => return Err(io(path, e)),
            Err(socnav_records::LineError::Bad(m)) => return Err(bad_line(m)),
        };
        if line.trim().is_empty() {
            continue;
        }
        let log: GoalEpisodeLog = serde_json::from_str(line)
            .map_err(|e| bad_line(describe(line, &e, "goal episode record")))?;
        let at = |(field, message): (String, String)| GoalLogError::Field {
            path: name.to_string(),
            line: n,
            episode: log.episode,
            field,
            message,
        };
        check(&log).map_err(at)?;
        if let Some(first) = seen.insert(log.episode, n) {
            return Err(at((
                "episode".into(),
                format!(
                    "episode = {}: also on line {first}; each episode may appear once",
                    log.episode
                ),
            )));
        }
        logs.push(log);
    }
    if logs.is_empty() {
        return Err(GoalLogError::Empty {
            path: name.to_string(),
        });
    }
    Ok(logs)
}

type Problem = (String, String);

fn bad(field: String, value: f64, allowed: &str) -> Problem {
    let message = format!("{field} = {value}: allowed {allowed}");
    (field, message)
}

fn within(
    field: impl FnOnce() -> String,
    v: f64,
    lo: f64,
    hi: f64,
    allowed: &str,
) -> Result<(), Problem> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(bad(field(), v, allowed))
    }
}

fn coord(field: impl FnOnce() -> String, v: f64) -> Result<(), Problem> {
    within(field, v, -MAX_COORD, MAX_COORD, "finite, within ±1e5 m")
}

fn finite(field: impl FnOnce() -> String, v: f64) -> Result<(), Problem> {
    within(field, v, f64::MIN, f64::MAX, "finite")
}

fn length(field: impl FnOnce() -> String, v: f64) -> Result<(), Problem> {
    within(field, v, 0.0, MAX_COORD, "in [0, 1e5] m")
}

fn problem(field: &str, message: String) -> Problem {
    (field.to_string(), format!("{field}: {message}"))
}

/// Checks one record's values (module docs).
fn check(log: &GoalEpisodeLog) -> Result<(), Problem> {
    if log.format != GOAL_LOG_FORMAT {
        return Err(problem(
            "format",
            format!("{:?}: allowed {GOAL_LOG_FORMAT:?}", log.format),
        ));
    }
    if log.version != GOAL_LOG_VERSION {
        return Err(problem(
            "version",
            format!(
                "{}: this program reads version {GOAL_LOG_VERSION}",
                log.version
            ),
        ));
    }
    if log.policy.chars().count() > 256 {
        return Err(problem("policy", "longer than 256 characters".into()));
    }
    let m = &log.map;
    for (i, v) in m.bounds.iter().enumerate() {
        coord(|| format!("map.bounds[{i}]"), *v)?;
    }
    for (i, v) in m.goal_region.iter().enumerate() {
        coord(|| format!("map.goal_region[{i}]"), *v)?;
    }
    for (i, poly) in m.obstacles.iter().enumerate() {
        for (j, p) in poly.iter().enumerate() {
            for (c, v) in p.iter().enumerate() {
                coord(|| format!("map.obstacles[{i}][{j}][{c}]"), *v)?;
            }
        }
    }
    length(|| "map.goal_tolerance".into(), m.goal_tolerance)?;
    length(|| "robot_radius".into(), log.robot_radius)?;
    within(
        || "time_step".into(),
        log.time_step,
        f64::MIN_POSITIVE,
        10.0,
        "in (0, 10] s",
    )?;
    within(|| "time".into(), log.time, 0.0, 1e7, "in [0, 1e7] s")?;
    finite(|| "distance".into(), log.distance)?;
    let s = &log.sensors;
    if s.bearings.is_empty() || s.bearings.len() > 64 {
        return Err(problem(
            "sensors.bearings",
            format!("{} sensors: allowed 1 to 64", s.bearings.len()),
        ));
    }
    for (i, b) in s.bearings.iter().enumerate() {
        finite(|| format!("sensors.bearings[{i}]"), *b)?;
    }
    within(
        || "sensors.range".into(),
        s.range,
        f64::MIN_POSITIVE,
        100.0,
        "in (0, 100] m",
    )?;
    finite(|| "sensors.sweep".into(), s.sweep)?;
    if log.steps.len() as f64 > MAX_EPISODE_STEPS {
        return Err(problem(
            "steps",
            format!("{} steps: allowed at most 1e6", log.steps.len()),
        ));
    }
    if log.frames.len() != log.steps.len() + 1 {
        return Err(problem(
            "frames",
            format!(
                "{} frames for {} steps: a log has one frame per step and the end state",
                log.frames.len(),
                log.steps.len()
            ),
        ));
    }
    let moving = log.frames[0].moving.len();
    let range = format!("in [0, {}] m (the sensors' range)", s.range);
    for (k, f) in log.frames.iter().enumerate() {
        within(|| format!("frames[{k}].t"), f.t, 0.0, 1e7, "in [0, 1e7] s")?;
        for (c, v) in f.robot[..2].iter().chain(&f.goal).enumerate() {
            let name = ["robot[0]", "robot[1]", "goal[0]", "goal[1]"][c];
            coord(|| format!("frames[{k}].{name}"), *v)?;
        }
        finite(|| format!("frames[{k}].robot[2]"), f.robot[2])?;
        if f.moving.len() != moving {
            return Err(problem(
                &format!("frames[{k}].moving"),
                format!(
                    "{} moving obstacles, frame 0 has {moving}: allowed the same in every frame",
                    f.moving.len()
                ),
            ));
        }
        for (i, d) in f.moving.iter().enumerate() {
            coord(|| format!("frames[{k}].moving[{i}][0]"), d[0])?;
            coord(|| format!("frames[{k}].moving[{i}][1]"), d[1])?;
            length(|| format!("frames[{k}].moving[{i}][2]"), d[2])?;
        }
        if f.readings.len() != s.bearings.len() {
            return Err(problem(
                &format!("frames[{k}].readings"),
                format!(
                    "{} readings for {} sensors: allowed one per sensor",
                    f.readings.len(),
                    s.bearings.len()
                ),
            ));
        }
        for (i, r) in f.readings.iter().enumerate() {
            within(
                || format!("frames[{k}].readings[{i}]"),
                *r,
                0.0,
                s.range * (1.0 + 1e-9),
                &range,
            )?;
        }
    }
    for (k, st) in log.steps.iter().enumerate() {
        finite(|| format!("steps[{k}].command[0]"), st.command[0])?;
        finite(|| format!("steps[{k}].command[1]"), st.command[1])?;
        finite(|| format!("steps[{k}].reward"), st.reward)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_format_tells_goal_records_from_crowd_ones() {
        assert_eq!(
            record_format(r#"{"format":"socnav-goal-episode","version":1}"#).as_deref(),
            Some(GOAL_LOG_FORMAT)
        );
        assert_eq!(record_format(r#"{"case":{"case":3}}"#), None);
        assert_eq!(record_format("not json"), None);
    }
}
