//! The hardware path (paper IV): robot middleware messages in, velocity commands out, in
//! the JSON of the rosbridge v2 protocol, so a controller trained here drives a ROS 2 robot
//! through `rosbridge_server` (one WebSocket relay, e.g. `websocat`) without ROS in this
//! project.
//!
//! In: `sensor_msgs/LaserScan` on one topic, or one `sensor_msgs/Range` per sensor (sonar
//! rings such as the paper's AmigoBot), `nav_msgs/Odometry` (pose), and the goal as
//! `geometry_msgs/PoseStamped` (or fixed at start). Out: `geometry_msgs/Twist` on
//! `/cmd_vel`. [`Bridge::handle_bytes`] takes one input line and answers a
//! [`BridgeReply`]: drive with the [`Observation`](crate::world::Observation) of a completed, usable sensor frame,
//! stop, or nothing to send; the controller's command goes back with [`twist_line`].
//!
//! Readings are made exactly as in simulation: each layout sensor reads the nearest return
//! within its sector (`angle +- sweep / 2`, the nearest beam when the sweep is 0), less the
//! sensor's offset from the robot's centre (the simulated rays start at the rim), clipped
//! at the layout's range, with the beyond-the-goal exception. Raw `Range` values in
//! hardware units go through a [`SensorProfile`](crate::sensors::SensorProfile) first.
//!
//! # The safety rule
//!
//! The bridge never lets an unusable input produce motion: every line it cannot use
//! answers [`BridgeReply::Stop`] (publish zero velocity) with the reason, which
//! `socnav goal bridge` prints on stderr. That covers a line that is not UTF-8 or not
//! JSON, a message without the fields its type needs or with the wrong types, a scan or
//! range reading with no usable return, angles, poses and limits outside the bounds below,
//! a frame before odometry or a goal is known, and a stale pose.
//!
//! Single returns follow ROS REP 117. rosbridge writes NaN and infinities as `null`; the
//! bare tokens `NaN`, `Infinity`, `-Infinity` (Python's `json.dumps`) and the strings
//! `"NaN"`, `"inf"`, `"-inf"` (also `"Infinity"`, `"-Infinity"`) are read as well:
//!
//! | value | meaning | used as |
//! |---|---|---|
//! | finite, in `[range_min, range_max]` | a return at that distance | the distance |
//! | `+inf` | nothing within `range_max` | free (the layout's range) |
//! | `-inf` | something too close to measure | 0 (touching) |
//! | `NaN`, `null`, any other finite value (negative, below `range_min`, above `range_max`) | no usable return | nothing |
//!
//! A layout sensor needs at least one usable return in its sector (or, for a sector
//! narrower than the beam spacing, a usable nearest beam within one increment of it);
//! otherwise the frame stops the robot, naming the sensor. So an all-`null`, empty or
//! all-negative scan stops the robot, and so does a scan that does not cover a sensor
//! (e.g. a 180-degree lidar under a layout that looks backwards). `null` is ambiguous in
//! rosbridge (+inf and NaN both become `null`): a sector that reads only `null` stops the
//! robot rather than guess that it is free.
//!
//! Bounds (constants below): `|angle_min|` within [`MAX_SCAN_ANGLE`] (4 pi),
//! `angle_increment` in [[`MIN_ANGLE_INCREMENT`], 2 pi] (counter-clockwise scans; 0,
//! negative and absurdly small increments are refused), at most [`MAX_BEAMS`] beams spanning
//! at most a full circle plus one increment, `0 <= range_min < range_max <=` [`MAX_RANGE`];
//! positions of odometry and goals within [`MAX_POSITION`] of the origin, finite
//! orientation quaternions of non-zero norm; a pose older than [`STALE_POSE_FRAMES`] sensor
//! frames is stale. `Range` messages: `0 <= min_range <= max_range <= MAX_RANGE` when
//! given; with a [`SensorProfile`](crate::sensors::SensorProfile), raw values in `[0, inf]`. A sensor whose `Range` topic
//! stays silent while another one has reported [`RANGE_MISSING_LIMIT`] times stops the
//! robot, naming the silent topics.
//!
//! # Where it lives
//!
//! This module is the bridge's public face; its parts are files of one concept each:
//! `bridge_config` (the bounds above, [`BridgeConfig`], [`BridgeError`], [`BridgeReply`]),
//! `bridge_json` (reading rosbridge's JSON: fields, numbers, poses), `bridge_scan`
//! ([`LaserScan`], [`scan_readings`] and the `Range` reading), `bridge_state` ([`Bridge`],
//! the state between messages) and [`loopback`] (the messages of a simulated robot).

use crate::Command;
pub use crate::bridge_config::{
    BridgeConfig, BridgeError, BridgeReply, MAX_BEAMS, MAX_LINE_BYTES, MAX_POSITION, MAX_RANGE,
    MAX_SCAN_ANGLE, MIN_ANGLE_INCREMENT, RANGE_MISSING_LIMIT, STALE_POSE_FRAMES,
};
pub use crate::bridge_scan::{LaserScan, scan_readings};
pub use crate::bridge_state::{Bridge, goal_terms};

#[path = "bridge_loopback.rs"]
pub mod loopback;

/// The `geometry_msgs/Twist` publication of a command, one JSON line. A non-finite
/// component is sent as 0.
pub fn twist_line(topic: &str, cmd: Command) -> String {
    let fin = |x: f64| if x.is_finite() { x } else { 0.0 };
    serde_json::json!({
        "op": "publish",
        "topic": topic,
        "msg": {
            "linear": {"x": fin(cmd.v), "y": 0.0, "z": 0.0},
            "angular": {"x": 0.0, "y": 0.0, "z": fin(cmd.omega)},
        }
    })
    .to_string()
}

#[cfg(test)]
#[path = "bridge_tests.rs"]
mod tests;
