//! Golden-data fixtures (feature `fixture`): the schema of `rvo2-reference.json`, loading
//! with clear errors, and replay against this crate's [`Simulator`].
//!
//! The schema is described in `shared/data/orca/README.md`: cases with obstacles, single-step
//! frames computed each in a fresh RVO2 simulator, and 40-step rollouts computed in one
//! simulator. Every number is a float32 value written as a JSON number (the strings
//! `"NaN"`, `"inf"`, `"-inf"` stand for non-finite values); parsing goes through `f64` and
//! rounds to `f32`, which is exact for such files.
//!
//! [`load`] / [`parse`] check `format_version` and every array length before returning, so
//! [`replay`] can assume a consistent fixture. The replay itself lives in `fixture/replay.rs`.

use std::fmt;
use std::path::Path;

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::ser::{SerializeTuple, Serializer};
use serde::{Deserialize, Serialize};

use crate::OrcaError;
use crate::params::{AgentParams, AgentState};
use crate::simulator::Simulator;
use crate::vector::Vector2;

mod replay;
mod report_table;

pub use replay::{
    CaseReport, ReplayReport, ReplayTotals, RolloutReport, replay, replay_case, step_frame,
};

/// The only `format_version` this module understands.
pub const FORMAT_VERSION: u64 = 1;

/// A whole golden-data file.
#[derive(Clone, Debug, Deserialize)]
pub struct Fixture {
    /// What produced the file.
    #[serde(default)]
    pub generator: String,
    /// Schema version; always [`FORMAT_VERSION`] after a successful [`load`].
    pub format_version: u64,
    /// The data set's name (e.g. `"developer"`).
    #[serde(default)]
    pub set: String,
    /// The scenarios.
    pub cases: Vec<Case>,
}

/// One scenario: obstacles, single-step frames and rollouts sharing a time step.
#[derive(Clone, Debug, Deserialize)]
pub struct Case {
    /// Case name.
    pub name: String,
    /// What the scenario exercises.
    #[serde(default)]
    pub description: String,
    /// Seed used by the generator.
    #[serde(default)]
    pub seed: Option<u64>,
    /// Seconds per step.
    #[serde(deserialize_with = "de_f32")]
    pub time_step: f32,
    /// Counter-clockwise polygons, added in this order.
    pub obstacles: Vec<Vec<Vector2>>,
    /// The vertex count RVO2 reported after `processObstacles`.
    pub obstacle_vertices_after_processing: usize,
    /// Single-step frames.
    pub frames: Vec<Frame>,
    /// Free-running rollouts.
    pub rollouts: Vec<Rollout>,
}

/// One `doStep` from exactly the given state, in a fresh simulator.
#[derive(Clone, Debug, Deserialize)]
pub struct Frame {
    /// The state before the step, in agent index order.
    pub agents: Vec<FixtureAgent>,
    /// RVO2's velocity of each agent after the step.
    pub new_velocities: Vec<Vector2>,
    /// RVO2's position of each agent after the step.
    pub new_positions: Vec<Vector2>,
    /// How the state was made.
    #[serde(default)]
    pub note: Option<String>,
}

/// One agent of a frame or of a rollout's initial state.
#[derive(Clone, Copy, Debug, Deserialize)]
pub struct FixtureAgent {
    /// Position, m.
    pub position: Vector2,
    /// Current velocity, m/s.
    pub velocity: Vector2,
    /// Preferred velocity, m/s.
    pub pref_velocity: Vector2,
    /// Radius, m.
    #[serde(deserialize_with = "de_f32")]
    pub radius: f32,
    /// Maximum speed, m/s.
    #[serde(deserialize_with = "de_f32")]
    pub max_speed: f32,
    /// Neighbour distance, m.
    #[serde(deserialize_with = "de_f32")]
    pub neighbor_dist: f32,
    /// Maximum number of agent neighbours.
    pub max_neighbors: usize,
    /// Agent time horizon, s.
    #[serde(deserialize_with = "de_f32")]
    pub time_horizon: f32,
    /// Obstacle time horizon, s.
    #[serde(deserialize_with = "de_f32")]
    pub time_horizon_obst: f32,
}

impl FixtureAgent {
    /// The agent as a [`Simulator`] agent state.
    pub fn state(&self) -> AgentState {
        AgentState {
            position: self.position,
            velocity: self.velocity,
            pref_velocity: self.pref_velocity,
            params: AgentParams {
                neighbor_dist: self.neighbor_dist,
                max_neighbors: self.max_neighbors,
                time_horizon: self.time_horizon,
                time_horizon_obst: self.time_horizon_obst,
                radius: self.radius,
                max_speed: self.max_speed,
            },
        }
    }
}

/// `steps` free-running `doStep`s in one simulator.
#[derive(Clone, Debug, Deserialize)]
pub struct Rollout {
    /// Rollout name (includes the seed of the start state).
    pub name: String,
    /// Number of steps.
    pub steps: usize,
    /// Goal of each agent, m.
    pub goals: Vec<Vector2>,
    /// The state before step 1.
    pub initial_agents: Vec<FixtureAgent>,
    /// The preferred velocities set before each step (`steps` x agents).
    pub pref_velocities: Vec<Vec<Vector2>>,
    /// The positions after each step (`steps` x agents).
    pub positions: Vec<Vec<Vector2>>,
    /// Step at which a fresh-simulator-per-step replay diverges (`None`: never).
    #[serde(default)]
    pub fresh_simulator_replay_diverges_at: Option<usize>,
}

impl Case {
    /// A simulator with this case's time step and obstacles, obstacles processed.
    pub fn simulator(&self) -> Result<Simulator, OrcaError> {
        let mut sim = Simulator::new(self.time_step);
        for polygon in &self.obstacles {
            sim.add_obstacle(polygon)?;
        }
        sim.process_obstacles();
        Ok(sim)
    }
}

/// Why a fixture could not be loaded.
#[derive(thiserror::Error, Debug)]
pub enum FixtureError {
    /// The file could not be read.
    #[error("cannot read ORCA fixture {path}: {source}")]
    Io {
        /// The path as given.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid JSON, or does not follow the schema.
    #[error("ORCA fixture {path}: invalid JSON at line {line}, column {column}: {message}")]
    Json {
        /// The path as given (`<string>` for [`parse`]).
        path: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// serde_json's description.
        message: String,
    },
    /// `format_version` is missing or not [`FORMAT_VERSION`].
    #[error("ORCA fixture {path}: format_version is {found}, expected {expected}")]
    FormatVersion {
        /// The path as given.
        path: String,
        /// What the file holds (`missing` if absent).
        found: String,
        /// The supported version.
        expected: u64,
    },
    /// An array does not have the length the schema requires.
    #[error(
        "ORCA fixture {path}: case `{case}`, {location}: `{field}` has {found} entries, expected {expected}"
    )]
    Length {
        /// The path as given.
        path: String,
        /// Case name.
        case: String,
        /// Where inside the case (e.g. `frame 3`, `rollout 1 (name) step 7`).
        location: String,
        /// The field whose length is wrong.
        field: &'static str,
        /// Its length.
        found: usize,
        /// The required length.
        expected: usize,
    },
    /// The file holds nothing to compare (no case, or no frame and no rollout).
    #[error(
        "ORCA fixture {path}: {what}; a fixture needs at least one case with a frame or a rollout"
    )]
    Empty {
        /// The path as given.
        path: String,
        /// What is missing.
        what: String,
    },
    /// A parameter is outside the range RVO2 accepts.
    #[error(
        "ORCA fixture {path}: case `{case}`, {location}: `{field}` is {value} (allowed: {allowed})"
    )]
    Value {
        /// The path as given.
        path: String,
        /// Case name.
        case: String,
        /// Where inside the case (e.g. `frame 3 agent 1`).
        location: String,
        /// The field.
        field: &'static str,
        /// Its value.
        value: f32,
        /// The allowed range.
        allowed: &'static str,
    },
    /// An obstacle polygon is rejected by [`Simulator::add_obstacle`].
    #[error("ORCA fixture {path}: case `{case}`, obstacle {index}: {source}")]
    Obstacle {
        /// The path as given.
        path: String,
        /// Case name.
        case: String,
        /// Index of the polygon in the case's `obstacles`.
        index: usize,
        /// Why it was rejected.
        #[source]
        source: OrcaError,
    },
}

/// Reads and checks a fixture file (see [`parse`]).
pub fn load(path: impl AsRef<Path>) -> Result<Fixture, FixtureError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    // A regular file only: a device or a pipe would be read forever.
    let text =
        socnav_records::read_regular_text(path, u64::MAX).map_err(|source| FixtureError::Io {
            path: name.clone(),
            source,
        })?;
    parse_named(&text, &name)
}

/// Parses and checks fixture text: valid JSON, `format_version` 1, the schema, every array
/// length, and every obstacle polygon.
pub fn parse(text: &str) -> Result<Fixture, FixtureError> {
    parse_named(text, "<string>")
}

fn json_error(path: &str, e: &serde_json::Error) -> FixtureError {
    FixtureError::Json {
        path: path.to_owned(),
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    }
}

fn parse_named(text: &str, path: &str) -> Result<Fixture, FixtureError> {
    // Check the version first, so a future schema reports that instead of a field error.
    #[derive(Deserialize)]
    struct Probe {
        format_version: Option<serde_json::Value>,
    }
    let probe: Probe = serde_json::from_str(text).map_err(|e| json_error(path, &e))?;
    match &probe.format_version {
        Some(v) if v.as_u64() == Some(FORMAT_VERSION) => {}
        other => {
            return Err(FixtureError::FormatVersion {
                path: path.to_owned(),
                found: other
                    .as_ref()
                    .map_or_else(|| "missing".to_owned(), |v| v.to_string()),
                expected: FORMAT_VERSION,
            });
        }
    }
    let fixture: Fixture = serde_json::from_str(text).map_err(|e| json_error(path, &e))?;
    fixture.check(path)?;
    Ok(fixture)
}

impl Fixture {
    /// Checks array lengths and obstacles (done by [`load`] and [`parse`]).
    fn check(&self, path: &str) -> Result<(), FixtureError> {
        let empty = |what: String| FixtureError::Empty {
            path: path.to_owned(),
            what,
        };
        if self.cases.is_empty() {
            return Err(empty("`cases` is empty".into()));
        }
        if self
            .cases
            .iter()
            .all(|c| c.frames.is_empty() && c.rollouts.is_empty())
        {
            return Err(empty("no case has a frame or a rollout".into()));
        }
        for case in &self.cases {
            let value = |location: &str, field, value: f32, ok: bool, allowed| {
                if ok {
                    Ok(())
                } else {
                    Err(FixtureError::Value {
                        path: path.to_owned(),
                        case: case.name.clone(),
                        location: location.to_owned(),
                        field,
                        value,
                        allowed,
                    })
                }
            };
            let ts = case.time_step;
            value(
                "case",
                "time_step",
                ts,
                ts.is_finite() && ts > 0.0,
                "a finite number > 0",
            )?;
            let agents = case
                .frames
                .iter()
                .enumerate()
                .flat_map(|(f, fr)| {
                    fr.agents
                        .iter()
                        .enumerate()
                        .map(move |(i, a)| (format!("frame {f} agent {i}"), a))
                })
                .chain(case.rollouts.iter().enumerate().flat_map(|(r, ro)| {
                    ro.initial_agents
                        .iter()
                        .enumerate()
                        .map(move |(i, a)| (format!("rollout {r} agent {i}"), a))
                }));
            for (at, a) in agents {
                let non_negative = |v: f32| v.is_finite() && v >= 0.0;
                let positive = |v: f32| v.is_finite() && v > 0.0;
                value(
                    &at,
                    "radius",
                    a.radius,
                    non_negative(a.radius),
                    "a finite number >= 0",
                )?;
                value(
                    &at,
                    "max_speed",
                    a.max_speed,
                    non_negative(a.max_speed),
                    "a finite number >= 0",
                )?;
                value(
                    &at,
                    "neighbor_dist",
                    a.neighbor_dist,
                    non_negative(a.neighbor_dist),
                    "a finite number >= 0",
                )?;
                value(
                    &at,
                    "time_horizon",
                    a.time_horizon,
                    positive(a.time_horizon),
                    "a finite number > 0",
                )?;
                value(
                    &at,
                    "time_horizon_obst",
                    a.time_horizon_obst,
                    positive(a.time_horizon_obst),
                    "a finite number > 0",
                )?;
            }
            let length = |location: String, field, found, expected| {
                if found == expected {
                    Ok(())
                } else {
                    Err(FixtureError::Length {
                        path: path.to_owned(),
                        case: case.name.clone(),
                        location,
                        field,
                        found,
                        expected,
                    })
                }
            };
            for (index, polygon) in case.obstacles.iter().enumerate() {
                let mut sim = Simulator::new(case.time_step);
                sim.add_obstacle(polygon)
                    .map_err(|source| FixtureError::Obstacle {
                        path: path.to_owned(),
                        case: case.name.clone(),
                        index,
                        source,
                    })?;
            }
            for (f, frame) in case.frames.iter().enumerate() {
                let n = frame.agents.len();
                length(
                    format!("frame {f}"),
                    "new_velocities",
                    frame.new_velocities.len(),
                    n,
                )?;
                length(
                    format!("frame {f}"),
                    "new_positions",
                    frame.new_positions.len(),
                    n,
                )?;
            }
            for (r, rollout) in case.rollouts.iter().enumerate() {
                let at = |extra: &str| format!("rollout {r} ({}){extra}", rollout.name);
                let n = rollout.initial_agents.len();
                let steps = rollout.steps;
                length(at(""), "goals", rollout.goals.len(), n)?;
                length(
                    at(""),
                    "pref_velocities",
                    rollout.pref_velocities.len(),
                    steps,
                )?;
                length(at(""), "positions", rollout.positions.len(), steps)?;
                for (k, prefs) in rollout.pref_velocities.iter().enumerate() {
                    length(at(&format!(" step {k}")), "pref_velocities", prefs.len(), n)?;
                }
                for (k, positions) in rollout.positions.iter().enumerate() {
                    length(at(&format!(" step {k}")), "positions", positions.len(), n)?;
                }
            }
        }
        Ok(())
    }
}

/// Accepts a JSON number, or one of the strings `"NaN"`, `"inf"`, `"-inf"` (also
/// `"Infinity"`, `"-Infinity"`), as an `f64`.
struct NumberVisitor;

impl Visitor<'_> for NumberVisitor {
    type Value = f64;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number or one of \"NaN\", \"inf\", \"-inf\"")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
        match v {
            "NaN" | "nan" => Ok(f64::NAN),
            "inf" | "Infinity" | "+inf" => Ok(f64::INFINITY),
            "-inf" | "-Infinity" => Ok(f64::NEG_INFINITY),
            _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
        }
    }
}

/// Deserialises a float32 field (number or non-finite string).
fn de_f32<'de, D: Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    d.deserialize_any(NumberVisitor).map(|v| v as f32)
}

/// Wrapper so sequence elements use [`NumberVisitor`].
struct Number(f32);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        de_f32(d).map(Number)
    }
}

/// `Vector2` reads and writes as a JSON pair `[x, y]` (feature `fixture`); components may
/// be the strings `"NaN"`, `"inf"`, `"-inf"` when reading.
impl<'de> Deserialize<'de> for Vector2 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct PairVisitor;
        impl<'de> Visitor<'de> for PairVisitor {
            type Value = Vector2;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a pair [x, y]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vector2, A::Error> {
                let x: Number = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let y: Number = seq
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(3, &self));
                }
                Ok(Vector2::new(x.0, y.0))
            }
        }
        d.deserialize_seq(PairVisitor)
    }
}

impl Serialize for Vector2 {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(2)?;
        t.serialize_element(&self.x)?;
        t.serialize_element(&self.y)?;
        t.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"{"format_version": 1, "cases": [{
        "name": "one", "time_step": 0.25, "obstacles": [],
        "obstacle_vertices_after_processing": 0,
        "frames": [{"agents": [{"position": [0, 0], "velocity": ["NaN", "inf"],
            "pref_velocity": [1, "-inf"], "radius": 0.5, "max_speed": 1,
            "neighbor_dist": 10, "max_neighbors": 10, "time_horizon": 5,
            "time_horizon_obst": 5}],
            "new_velocities": [[1, 0]], "new_positions": [[0.25, 0]]}],
        "rollouts": []}]}"#;

    #[test]
    fn parses_numbers_and_non_finite_strings() {
        let f = parse(MINIMAL).unwrap();
        let a = f.cases[0].frames[0].agents[0];
        assert!(a.velocity.x.is_nan());
        assert_eq!(a.velocity.y, f32::INFINITY);
        assert_eq!(a.pref_velocity.y, f32::NEG_INFINITY);
        assert_eq!(a.radius, 0.5);
    }

    #[test]
    fn reports_bad_json_with_line_and_column() {
        let err = parse("{\n  \"format_version\": 1,\n  oops\n}").unwrap_err();
        match err {
            FixtureError::Json { line, column, .. } => {
                assert_eq!(line, 3);
                assert!(column > 0);
            }
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn rejects_other_format_versions() {
        let text = MINIMAL.replace("\"format_version\": 1", "\"format_version\": 2");
        let err = parse(&text).unwrap_err();
        assert!(matches!(err, FixtureError::FormatVersion { ref found, .. } if found == "2"));
        assert!(err.to_string().contains("expected 1"));
    }

    #[test]
    fn rejects_mismatched_lengths_naming_case_and_frame() {
        let text = MINIMAL.replace("\"new_positions\": [[0.25, 0]]", "\"new_positions\": []");
        let err = parse(&text).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("case `one`") && msg.contains("frame 0"),
            "{msg}"
        );
        assert!(msg.contains("new_positions"), "{msg}");
    }

    #[test]
    fn missing_file_is_an_io_error() {
        let err = load("/nonexistent/orca.json").unwrap_err();
        assert!(matches!(err, FixtureError::Io { .. }));
        assert!(err.to_string().contains("/nonexistent/orca.json"));
    }
}
