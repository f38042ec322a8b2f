//! The goal-seeking map file as written (TOML, see `crate::map` for an example): the
//! serde types of its sections with their documented defaults. Nothing here is checked;
//! [`crate::map::GoalMap::from_file`] checks every field once.

use crate::diff_drive::DriveLimits;
use serde::{Deserialize, Serialize};

/// An axis-aligned box written as `min = [x, y]`, `max = [x, y]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Lower-left corner, metres.
    pub min: [f64; 2],
    /// Upper-right corner, metres.
    pub max: [f64; 2],
}

/// The robot: disc radius, drive limits and the time step of the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSpec {
    /// Disc radius, metres, in (0, 2]. Default 0.2 (a small indoor base).
    pub radius: f64,
    /// Smallest linear velocity, m/s, in [-v_max, v_max]. Default 0 (no reversing).
    pub v_min: f64,
    /// Largest linear velocity, m/s, in (0, 5]. Default 1.
    pub v_max: f64,
    /// Largest |omega|, rad/s, in (0, 10]. Default 2.
    pub omega_max: f64,
    /// Simulation step, seconds, in [0.001, 1]. Default 0.2.
    pub time_step: f64,
    /// Episode time limit, seconds, in (0, 1e5] and at most [`MAX_EPISODE_STEPS`](crate::map::MAX_EPISODE_STEPS) steps.
    /// Default 60 (a 10 m room is crossed in about 12 s).
    pub time_limit: f64,
}

impl Default for RobotSpec {
    fn default() -> Self {
        let l = DriveLimits::default();
        Self {
            radius: 0.2,
            v_min: l.v_min,
            v_max: l.v_max,
            omega_max: l.omega_max,
            time_step: 0.2,
            time_limit: 60.0,
        }
    }
}

impl RobotSpec {
    /// The drive limits.
    pub fn limits(&self) -> DriveLimits {
        DriveLimits {
            v_min: self.v_min,
            v_max: self.v_max,
            omega_max: self.omega_max,
        }
    }
}

/// Where the robot starts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// Lower-left corner of the start box.
    pub min: [f64; 2],
    /// Upper-right corner of the start box.
    pub max: [f64; 2],
    /// Range of initial headings, radians (default `[-pi, pi]`).
    #[serde(default)]
    pub heading: Option<[f64; 2]>,
}

/// The goal configuration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// Lower-left corner of the goal box.
    pub min: [f64; 2],
    /// Upper-right corner of the goal box.
    pub max: [f64; 2],
    /// Position tolerance, metres, in (0, 5]. Default 0.1.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Required final heading, radians (none: any heading).
    #[serde(default)]
    pub heading: Option<f64>,
    /// Heading tolerance, radians, in (0, pi]; used with `heading`. Default 0.3.
    #[serde(default)]
    pub heading_tolerance: Option<f64>,
}

fn default_tolerance() -> f64 {
    0.1
}

/// One static polygon.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonSpec {
    /// Vertices in order around the outline (either direction), metres.
    pub vertices: Vec<[f64; 2]>,
}

/// A group of dynamic obstacles and how they move.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "motion", rename_all = "snake_case", deny_unknown_fields)]
pub enum DynamicSpec {
    /// Discs on straight lines that bounce off the walls and static obstacles.
    Linear {
        /// How many, 1..=50.
        #[serde(default = "one")]
        count: usize,
        /// Disc radius, metres, in (0, 2].
        radius: f64,
        /// Speed range `[low, high]`, m/s, 0 <= low <= high <= 5.
        speed: [f64; 2],
        /// Lower-left corner of the box they start in.
        min: [f64; 2],
        /// Upper-right corner of the box they start in.
        max: [f64; 2],
    },
    /// One disc looping through waypoints at constant speed (random phase per episode).
    Waypoints {
        /// Disc radius, metres, in (0, 2].
        radius: f64,
        /// Speed, m/s, in (0, 5].
        speed: f64,
        /// At least two points inside the bounds.
        waypoints: Vec<[f64; 2]>,
    },
    /// ORCA agents walking between random points of a box; they see the robot and the
    /// static obstacles.
    Orca {
        /// How many, 1..=50.
        #[serde(default = "one")]
        count: usize,
        /// Disc radius, metres, in (0, 2].
        radius: f64,
        /// Preferred and maximum speed, m/s, in (0, 5].
        speed: f64,
        /// Lower-left corner of their box.
        min: [f64; 2],
        /// Upper-right corner of their box.
        max: [f64; 2],
    },
}

fn one() -> usize {
    1
}

/// The map file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapFile {
    /// Short name.
    pub name: String,
    /// One line of description.
    #[serde(default)]
    pub description: String,
    /// A ROS map_server YAML file (relative to the map file) whose occupied cells become
    /// obstacles.
    #[serde(default)]
    pub static_map: Option<String>,
    /// The walls (optional with `static_map`: then the image's extent).
    #[serde(default)]
    pub bounds: Option<BoxSpec>,
    /// The robot.
    #[serde(default)]
    pub robot: RobotSpec,
    /// Start region.
    pub start: StartSpec,
    /// Goal region.
    pub goal: GoalSpec,
    /// Static polygons.
    #[serde(default)]
    pub obstacles: Vec<PolygonSpec>,
    /// Dynamic obstacles.
    #[serde(default)]
    pub dynamic: Vec<DynamicSpec>,
}
