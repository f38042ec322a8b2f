//! The bridge's bounds and vocabulary: the limits every input is checked against, where
//! it listens and publishes ([`BridgeConfig`]), why an input cannot be used
//! ([`BridgeError`]) and what a line asks of the robot ([`BridgeReply`]). Apart from the
//! parsers and the state so that each of them imports it, and it imports none of them.

use crate::sensors::{SensorLayout, SensorProfile};
use crate::world::Observation;
use std::f64::consts::PI;

/// Largest `|angle_min|` of a scan, radians (4 pi: angles are wrapped anyway; a larger
/// value is not an angle any driver writes).
pub const MAX_SCAN_ANGLE: f64 = 4.0 * PI;
/// Smallest `angle_increment` of a scan, radians (1e-4: 62,832 beams per turn).
pub const MIN_ANGLE_INCREMENT: f64 = 1e-4;
/// Most beams of one scan.
pub const MAX_BEAMS: usize = 100_000;
/// Largest `range_max` (`max_range`) of a scan (range reading) in metres.
pub const MAX_RANGE: f64 = 1e4;
/// Largest `|x|`, `|y|` of an odometry position or a goal, metres.
pub const MAX_POSITION: f64 = 1e6;
/// Sensor frames one odometry message may serve; the next frame finds the pose stale and
/// stops the robot until new odometry arrives.
pub const STALE_POSE_FRAMES: u32 = 5;
/// Reports of one `Range` topic, while another topic of the frame stays silent, after
/// which the frame is given up and the robot stopped.
pub const RANGE_MISSING_LIMIT: u32 = 3;
/// Longest input line read, bytes (16 MiB: a 100,000-beam scan is about 2 MB of JSON);
/// a longer line is skipped (and stops the robot).
pub const MAX_LINE_BYTES: usize = 16 << 20;

/// Where the bridge listens and publishes, and how readings are scaled.
#[derive(Clone, Debug, PartialEq)]
pub struct BridgeConfig {
    /// The controller's sensors.
    pub layout: SensorLayout,
    /// `sensor_msgs/LaserScan` topic (used when `range_topics` is empty).
    pub scan_topic: String,
    /// One `sensor_msgs/Range` topic per layout sensor, in the layout's order.
    pub range_topics: Vec<String>,
    /// `nav_msgs/Odometry` topic.
    pub odom_topic: String,
    /// `geometry_msgs/PoseStamped` goal topic.
    pub goal_topic: String,
    /// `geometry_msgs/Twist` command topic.
    pub cmd_topic: String,
    /// Distance from the robot's centre to the sensors, metres, subtracted from every
    /// return (the robot's radius for a centred lidar, 0 for sonars on the rim).
    pub sensor_offset: f64,
    /// Raw hardware units of the `Range` messages to the simulated scale (None: metres).
    pub profile: Option<SensorProfile>,
}

/// An input the bridge cannot drive from (each one stops the robot), or a bad config.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
pub enum BridgeError {
    /// A line that is not UTF-8, or longer than [`MAX_LINE_BYTES`].
    #[error("bridge line: {problem}")]
    Encoding {
        /// What is wrong.
        problem: String,
    },
    /// Not a rosbridge JSON object, or a message without the fields its type needs or
    /// with the wrong types.
    #[error("bridge message {what}: {message}")]
    Message {
        /// Which message (topic or "line").
        what: String,
        /// The parser's complaint (it names the field).
        message: String,
    },
    /// A `LaserScan` that cannot be used: angles or limits out of bounds, or no usable
    /// return for a sensor.
    #[error("scan on {topic}: {problem}")]
    Scan {
        /// The topic.
        topic: String,
        /// What is wrong.
        problem: String,
    },
    /// A `Range` reading that cannot be used.
    #[error("range on {topic}: {problem}")]
    Range {
        /// The topic.
        topic: String,
        /// What is wrong.
        problem: String,
    },
    /// An odometry or goal pose that cannot be used (the pose or goal is forgotten).
    #[error("pose on {topic}: {problem}")]
    Pose {
        /// The topic.
        topic: String,
        /// What is wrong.
        problem: String,
    },
    /// A complete sensor frame, but no (fresh) pose or no goal to drive to.
    #[error("not ready: {problem}")]
    NotReady {
        /// What is missing.
        problem: String,
    },
    /// A [`BridgeConfig`] that cannot work.
    #[error("bridge config `{field}`: {problem}")]
    Config {
        /// The field.
        field: &'static str,
        /// What is wrong and what is allowed.
        problem: String,
    },
}

/// What one input line asks of the robot.
#[derive(Clone, Debug, PartialEq)]
pub enum BridgeReply {
    /// Nothing to publish: odometry, a goal, another operation or topic, or a frame of
    /// `Range` readings not yet complete.
    Quiet,
    /// A complete, usable sensor frame with a fresh pose and a goal: the controller drives.
    Drive(Observation),
    /// Publish zero velocity: the input cannot be used, for this reason.
    Stop(BridgeError),
}
