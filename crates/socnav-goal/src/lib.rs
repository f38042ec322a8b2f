//! socnav-goal: goal seeking among static and dynamic obstacles (Khare et al., ACIRS 2018)
//! on the socnav simulator core.
//!
//! A [`GoalMap`] (TOML, optionally merging a ROS map_server map) is validated once at load;
//! [`GoalWorld::new`] draws an episode (start pose, goal, dynamic obstacles) from a seed;
//! [`GoalWorld::step`] drives the differential-drive robot and decides the
//! [`GoalOutcome`]; [`GoalWorld::observe`] casts the [`SensorLayout`]'s rays. The
//! [`Expert`] writes demonstrations (`demos`, `recording`) without a person; the
//! `game` records a person's (its keys in `game_input`, its rules in `game_session`, drawn
//! as text by `game_scene`). Every driver implements [`GoalController`] (and the
//! sensor-only ones [`SensingController`]); `episode` is the one episode loop,
//! `episode_log` the per-step episode log the viewer draws (written and read by
//! `episode_log_io`), and `bridge_driver` / `bridge_run` the runtime that drives a real
//! robot through rosbridge ([`bridge`]). The named sensor layouts are [`LayoutPreset`]s.
//! No learning code here. With the `clap` feature, [`LayoutPreset`] is a `clap::ValueEnum`
//! and [`DriverSettings`] the `socnav goal bridge` flags.
//!
//! ```
//! use socnav_goal::{GoalMap, GoalWorld, SensorLayout, Command};
//! use std::sync::Arc;
//! let map = Arc::new(GoalMap::load(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../maps/open.toml"))).unwrap());
//! let mut world = GoalWorld::new(map, 7);
//! let obs = world.observe(&SensorLayout::front3());
//! assert_eq!(obs.readings.len(), 3);
//! world.step(Command { v: 0.5, omega: 0.0 });
//! ```

mod aabb;
pub mod bridge;
mod bridge_config;
mod bridge_driver;
mod bridge_json;
mod bridge_run;
mod bridge_scan;
mod bridge_state;
mod controller;
mod demos;
mod diff_drive;
mod dynamic;
mod episode;
mod episode_log;
mod episode_log_io;
mod error;
mod expert;
mod free_space;
mod game;
mod game_input;
mod game_scene;
mod game_session;
mod grid;
mod map;
mod map_build;
mod map_check;
mod map_file;
mod raycast;
mod recording;
mod reward;
mod ros_map;
mod sensor_presets;
mod sensors;
mod world;

pub use aabb::{Aabb, GRID_CELL, MAX_COORDINATE};
pub use bridge::{Bridge, BridgeConfig, BridgeError};
pub use bridge_driver::{
    BridgeDriver, Bridges, DriverError, DriverSettings, GoalTextError, parse_goal,
};
pub use bridge_run::{BridgeRunError, loopback_episode};
pub use bridge_run::{loopback_run as run_bridge_loopback, run as run_bridge};
pub use controller::{GoalController, SensingController, observe_all};
pub use demos::{DEMO_FORMAT, MAX_DISTANCE_SCALE, MAX_OMEGA, MAX_V};
pub use demos::{DemoFrame, DemoHeader, DemoWriter, Demos};
pub use diff_drive::wrap_angle;
pub use diff_drive::{Command, DriveLimits, Pose};
pub use dynamic::{DynamicObstacles, MovingDisc};
pub use episode::{
    EpisodeResult, TracePose, episode_seed, run_episode, run_episode_observed, run_episodes,
};
pub use episode_log::{
    GOAL_LOG_FORMAT, GOAL_LOG_VERSION, GoalEpisodeLog, LogFrame, LogMap, LogSensors, LogStep,
    log_layout, run_logged_episode,
};
pub use episode_log_io::MAX_LOG_LINE_BYTES as MAX_GOAL_LOG_LINE_BYTES;
pub use episode_log_io::{
    GoalLogError, GoalLogWriter, parse_goal_log, read_goal_log, record_format, run_logged_episodes,
};
pub use error::GoalError;
pub use expert::{Expert, ExpertParams, LOOKAHEAD, MotionPrediction};
pub use game::Game;
pub use game_input::{GameError, Key, KeyDrive, SCRIPT_KEYS, parse_script};
pub use game_scene::scene as game_scene;
pub use game_session::{GameSession, Tick};
pub use grid::OccupancyGrid;
pub use map::{
    GoalMap, MAX_DYNAMIC_GROUPS, MAX_EPISODE_STEPS, MAX_GRID_CELLS, MAX_POLYGONS, MAX_VERTICES,
    MAX_WAYPOINTS,
};
pub use map_file::{BoxSpec, DynamicSpec, GoalSpec, MapFile, PolygonSpec, RobotSpec, StartSpec};
pub use raycast::{point_polygon_edge_dist, ray_box_inside, ray_circle, ray_polygon};
pub use recording::{ExpertRecording, Recorded, demo_header, expert_source, record_expert};
pub use reward::RewardParams;
pub use ros_map::{Pgm, RosMap};
pub use sensor_presets::{LayoutPreset, UnknownLayout};
pub use sensors::{SensorLayout, SensorProfile};
pub use world::{Collider, GoalOutcome, GoalWorld, Observation, StepInfo};

/// Goal-distance normalisation of a map: its diagonal, metres.
pub fn distance_scale(map: &GoalMap) -> f64 {
    (map.bounds.max - map.bounds.min).norm()
}
