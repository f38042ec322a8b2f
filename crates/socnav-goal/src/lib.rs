//! socnav-goal: goal seeking among static and dynamic obstacles (Khare et al., ACIRS 2018)
//! on the socnav simulator core.
//!
//! A [`GoalMap`] (TOML, optionally merging a ROS map_server map) is validated once at load;
//! [`GoalWorld::new`] draws an episode (start pose, goal, dynamic obstacles) from a seed;
//! [`GoalWorld::step`] drives the differential-drive robot and decides the
//! [`GoalOutcome`]; [`GoalWorld::observe`] casts the [`SensorLayout`]'s rays. The
//! [`Expert`] writes demonstrations ([`demos`]) without a person. No learning code here.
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

pub mod bridge;
pub mod demos;
pub mod diff_drive;
pub mod dynamic;
pub mod error;
pub mod expert;
pub mod grid;
pub mod map;
pub mod raycast;
pub mod reward;
pub mod ros_map;
pub mod sensors;
pub mod world;

pub use bridge::{Bridge, BridgeConfig, BridgeError};
pub use demos::{DemoFrame, DemoHeader, DemoWriter, Demos};
pub use diff_drive::{Command, DriveLimits, Pose};
pub use error::GoalError;
pub use expert::{Expert, ExpertParams, MotionPrediction};
pub use map::{GoalMap, MapFile};
pub use reward::RewardParams;
pub use ros_map::{Pgm, RosMap};
pub use sensors::{SensorLayout, SensorProfile};
pub use world::{Collider, GoalOutcome, GoalWorld, Observation, StepInfo};

/// Goal-distance normalisation of a map: its diagonal, metres.
pub fn distance_scale(map: &GoalMap) -> f64 {
    (map.bounds.max - map.bounds.min).norm()
}
