//! The goal-seeking episode log: one JSON object per episode ([`GoalEpisodeLog`]), what
//! the episode viewer (`socnav view`) draws and `socnav goal eval --log-episodes FILE`
//! writes, one line per episode (JSON Lines, [`crate::episode_log_io`]).
//!
//! ```text
//! {"format": "socnav-goal-episode", "version": 1,
//!  "policy": "expert", "episode": 0, "seed": 1000000,
//!  "map": {"name": "cluttered", "bounds": [0, 0, 10, 10],
//!          "obstacles": [[[4, 4], [5, 4], [5, 5]], ...],
//!          "goal_region": [8, 4, 9, 6], "goal_tolerance": 0.1},
//!  "robot_radius": 0.2, "time_step": 0.2,
//!  "sensors": {"bearings": [1.745, ...], "range": 3.0, "sweep": 0.698},
//!  "frames": [{"t": 0.0, "robot": [x, y, heading], "goal": [x, y],
//!              "moving": [[x, y, radius], ...], "readings": [2.1, ...]}, ...],
//!  "steps": [{"command": [v, omega], "reward": -0.03, "outcome": "running"}, ...],
//!  "outcome": "reached", "collider": null, "distance": 9.8, "time": 31.4}
//! ```
//!
//! `frames[k]` is the state before step `k` (so there is one frame more than steps; the
//! last is the end state); `steps[k]` the command executed from it (after the robot's
//! limits clamped it), the reward of that transition and the outcome after it. Sensor
//! bearings are radians relative to the heading (positive: left) and readings metres
//! from the robot's rim along the bearing, clipped at the range (a sweeping sensor reads
//! the nearest of its rays). The reward is the paper's frame reward with the default
//! weights ([`RewardParams::default`], the DQN's training reward) through the logged
//! sensors. `episode` is the index in the run (what `socnav view --case K` picks),
//! `seed` the world's seed ([`crate::episode_seed`]). Angles in radians, lengths in
//! metres, times in seconds.

use crate::controller::GoalController;
use crate::episode::{EpisodeResult, run_episode_observed};
use crate::map::GoalMap;
use crate::reward::RewardParams;
use crate::sensors::SensorLayout;
use crate::world::{Collider, GoalOutcome, GoalWorld, Observation, StepInfo};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The `format` of every record.
pub const GOAL_LOG_FORMAT: &str = "socnav-goal-episode";
/// The record version this code writes and reads.
pub const GOAL_LOG_VERSION: u32 = 1;

/// The static part of the map, as the viewer draws it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogMap {
    /// The map's name.
    pub name: String,
    /// The walls `[xmin, ymin, xmax, ymax]`.
    pub bounds: [f64; 4],
    /// Static polygons (counter-clockwise vertices `[x, y]`).
    pub obstacles: Vec<Vec<[f64; 2]>>,
    /// The box goals are drawn from `[xmin, ymin, xmax, ymax]`.
    pub goal_region: [f64; 4],
    /// How close the robot's centre must come to the goal, metres.
    pub goal_tolerance: f64,
}

impl LogMap {
    /// The static part of `map`.
    pub fn of(map: &GoalMap) -> Self {
        let b = |a: crate::map::Aabb| [a.min.x, a.min.y, a.max.x, a.max.y];
        Self {
            name: map.name.clone(),
            bounds: b(map.bounds),
            obstacles: map
                .polygons
                .iter()
                .map(|p| p.iter().map(|v| [v.x, v.y]).collect())
                .collect(),
            goal_region: b(map.goal),
            goal_tolerance: map.goal_spec.tolerance,
        }
    }
}

/// The sensors whose readings the frames carry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogSensors {
    /// Each sensor's bearing relative to the heading, radians (positive: left).
    pub bearings: Vec<f64>,
    /// The range every reading is clipped at, metres.
    pub range: f64,
    /// The sector each sensor sweeps, radians (0: a single ray).
    pub sweep: f64,
}

impl LogSensors {
    /// The logged part of `layout`.
    pub fn of(layout: &SensorLayout) -> Self {
        Self {
            bearings: layout.angles.clone(),
            range: layout.range,
            sweep: layout.sweep,
        }
    }
}

/// The world at one instant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogFrame {
    /// Simulated time, seconds.
    pub t: f64,
    /// The robot `[x, y, heading]`.
    pub robot: [f64; 3],
    /// The goal `[x, y]`.
    pub goal: [f64; 2],
    /// The moving obstacles `[x, y, radius]`.
    pub moving: Vec<[f64; 3]>,
    /// One reading per sensor, metres.
    pub readings: Vec<f64>,
}

/// One step: the command and what it led to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogStep {
    /// The command executed `[v, omega]` (m/s, rad/s), after the robot's limits.
    pub command: [f64; 2],
    /// The frame reward of the transition.
    pub reward: f64,
    /// The outcome after the step.
    pub outcome: GoalOutcome,
}

/// One goal-seeking episode (module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalEpisodeLog {
    /// Always [`GOAL_LOG_FORMAT`].
    pub format: String,
    /// Always [`GOAL_LOG_VERSION`].
    pub version: u32,
    /// The controller that drove (`expert`, `sl`, `dqn`).
    pub policy: String,
    /// The episode's index in its run.
    pub episode: u64,
    /// The world's seed.
    pub seed: u64,
    /// The static map.
    pub map: LogMap,
    /// The robot's radius, metres.
    pub robot_radius: f64,
    /// Seconds per step.
    pub time_step: f64,
    /// The sensors of `frames[k].readings`.
    pub sensors: LogSensors,
    /// The world before each step, and the end state.
    pub frames: Vec<LogFrame>,
    /// One per step.
    pub steps: Vec<LogStep>,
    /// How the episode ended.
    pub outcome: GoalOutcome,
    /// What the robot hit, after a collision.
    pub collider: Option<Collider>,
    /// Path length, metres.
    pub distance: f64,
    /// Simulated time at the end, seconds.
    pub time: f64,
}

/// The frame of `world` with `obs` (its observation through the logged sensors).
fn frame_of(world: &GoalWorld, obs: &Observation) -> LogFrame {
    LogFrame {
        t: world.time,
        robot: [
            world.pose.position.x,
            world.pose.position.y,
            world.pose.heading,
        ],
        goal: [world.goal.x, world.goal.y],
        moving: world
            .dynamic()
            .discs()
            .iter()
            .map(|d| [d.position.x, d.position.y, d.radius])
            .collect(),
        readings: obs.readings.clone(),
    }
}

/// The sensors an episode of `controller` is logged through: its own when it drives from
/// sensors, else [`SensorLayout::fan6`] (the supervised robot's and the demonstrations'
/// default).
pub fn log_layout(controller: &dyn GoalController) -> SensorLayout {
    controller
        .sensors()
        .cloned()
        .unwrap_or_else(SensorLayout::fan6)
}

/// Runs episode `episode` (world seed `seed`) of `controller` on `map` and logs it through
/// `layout` with `reward`'s weights; `policy` names the controller in the log. Logging only
/// reads the world: the result is [`crate::run_episode`]'s.
#[allow(clippy::too_many_arguments)]
pub fn run_logged_episode(
    map: &Arc<GoalMap>,
    episode: u64,
    seed: u64,
    controller: &mut dyn GoalController,
    layout: &SensorLayout,
    reward: &RewardParams,
    policy: &str,
) -> (EpisodeResult, GoalEpisodeLog) {
    let mut frames = Vec::new();
    let mut steps = Vec::new();
    let mut last: Option<Observation> = None;
    let mut time = 0.0;
    let mut observe = |w: &GoalWorld, info: Option<&StepInfo>| {
        let obs = w.observe(layout);
        if let (Some(info), Some(before)) = (info, last.as_ref()) {
            steps.push(LogStep {
                command: [info.command.v, info.command.omega],
                reward: reward.frame(before, &obs, info.outcome, layout.range),
                outcome: info.outcome,
            });
        }
        frames.push(frame_of(w, &obs));
        time = w.time;
        last = Some(obs);
    };
    let result = run_episode_observed(map, seed, controller, &mut observe);
    let log = GoalEpisodeLog {
        format: GOAL_LOG_FORMAT.into(),
        version: GOAL_LOG_VERSION,
        policy: policy.into(),
        episode,
        seed,
        map: LogMap::of(map),
        robot_radius: map.robot.radius,
        time_step: map.robot.time_step,
        sensors: LogSensors::of(layout),
        frames,
        steps,
        outcome: result.outcome,
        collider: result.collider,
        distance: result.distance,
        time,
    };
    (result, log)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Expert, ExpertParams, run_episode};

    fn map() -> Arc<GoalMap> {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/cluttered.toml");
        Arc::new(GoalMap::load(&p).unwrap())
    }

    #[test]
    fn a_logged_episode_is_the_same_episode_with_a_frame_per_state_and_a_step_per_command() {
        let map = map();
        let mut expert = Expert::new(&map, ExpertParams::default());
        let plain = run_episode(&map, 11, &mut expert, None);
        let layout = log_layout(&expert);
        assert_eq!(layout, SensorLayout::fan6());
        let (result, log) = run_logged_episode(
            &map,
            4,
            11,
            &mut expert,
            &layout,
            &RewardParams::default(),
            "expert",
        );
        assert_eq!(result, plain);
        assert_eq!((log.episode, log.seed), (4, 11));
        assert_eq!(log.steps.len(), result.steps);
        assert_eq!(log.frames.len(), result.steps + 1);
        assert_eq!(log.outcome, result.outcome);
        assert_eq!(log.steps.last().unwrap().outcome, result.outcome);
        assert!(
            log.steps[..log.steps.len() - 1]
                .iter()
                .all(|s| s.outcome == GoalOutcome::Running)
        );
        let end = log.frames.last().unwrap();
        assert_eq!([end.robot[0], end.robot[1]], [result.end[0], result.end[1]]);
        assert!(log.frames.iter().all(|f| f.readings.len() == 6
            && f.readings.iter().all(|r| (0.0..=3.0).contains(r))
            && f.moving.len() == map.dynamic_count()));
        assert_eq!(log.map.obstacles.len(), map.polygons.len());
    }
}
