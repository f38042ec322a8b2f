//! socnav-goal: goal seeking among static and dynamic obstacles (Khare et al., ACIRS 2018)
//! on the socnav simulator core.
//!
//! A [`GoalMap`] (TOML, optionally merging a ROS map_server map) is validated once at load;
//! [`GoalWorld::new`] draws an episode (start pose, goal, dynamic obstacles) from a seed;
//! [`GoalWorld::step`] drives the differential-drive robot and decides the
//! [`GoalOutcome`]; [`GoalWorld::observe`] casts the [`SensorLayout`]'s rays. The
//! [`Expert`] writes demonstrations ([`demos`], [`recording`]) without a person; the
//! [`game`] records a person's (drawn as text by [`game_scene`]). Every driver implements
//! [`GoalController`] (and the sensor-only ones [`SensingController`]); [`episode`] is the
//! one episode loop, [`episode_log`] the per-step episode log the viewer draws (written and
//! read by [`episode_log_io`]), and [`bridge_driver`] / [`bridge_run`] the runtime that drives a real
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

pub mod aabb;
pub mod bridge;
mod bridge_config;
pub mod bridge_driver;
mod bridge_json;
pub mod bridge_run;
mod bridge_scan;
mod bridge_state;
pub mod controller;
pub mod demos;
pub mod diff_drive;
pub mod dynamic;
pub mod episode;
pub mod episode_log;
pub mod episode_log_io;
pub mod error;
pub mod expert;
pub mod free_space;
pub mod game;
pub mod game_scene;
pub mod grid;
pub mod map;
mod map_build;
mod map_check;
mod map_file;
pub mod raycast;
pub mod recording;
pub mod reward;
pub mod ros_map;
mod sensor_presets;
pub mod sensors;
pub mod world;

pub use bridge::{Bridge, BridgeConfig, BridgeError};
pub use bridge_driver::{BridgeDriver, Bridges, DriverError, DriverSettings};
pub use bridge_run::{BridgeRunError, loopback_episode};
pub use controller::{GoalController, SensingController, observe_all};
pub use demos::{DemoFrame, DemoHeader, DemoWriter, Demos};
pub use diff_drive::{Command, DriveLimits, Pose};
pub use episode::{
    EpisodeResult, TracePose, episode_seed, run_episode, run_episode_observed, run_episodes,
};
pub use episode_log::{
    GOAL_LOG_FORMAT, GOAL_LOG_VERSION, GoalEpisodeLog, LogFrame, LogMap, LogSensors, LogStep,
    log_layout, run_logged_episode,
};
pub use episode_log_io::{
    GoalLogError, GoalLogWriter, parse_goal_log, read_goal_log, record_format, run_logged_episodes,
};
pub use error::GoalError;
pub use expert::{Expert, ExpertParams, MotionPrediction};
pub use game::{Game, GameError, Key, KeyDrive};
pub use map::{GoalMap, MapFile};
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
