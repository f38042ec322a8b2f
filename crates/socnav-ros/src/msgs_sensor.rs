//! Range sensor messages: `sensor_msgs/LaserScan` (a lidar, or a simulated ring of
//! beams) and `sensor_msgs/Range` (one sonar or infrared sensor, as on the paper's
//! AmigoBot), field for field as in their `.msg` definitions.

use crate::msgs::{Header, ros_type};
use serde::{Deserialize, Serialize};

/// `sensor_msgs/LaserScan`. Angles counter-clockwise from the frame's x axis; ranges in
/// metres by REP 117 (`+inf`: nothing within `range_max`, `-inf`: too close, `NaN`: no
/// return).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LaserScan {
    /// Stamp of the first beam, and the sensor's frame.
    pub header: Header,
    /// Angle of the first beam, radians.
    pub angle_min: f32,
    /// Angle of the last beam, radians.
    pub angle_max: f32,
    /// Angle between beams, radians.
    pub angle_increment: f32,
    /// Time between beams, seconds.
    pub time_increment: f32,
    /// Time between scans, seconds.
    pub scan_time: f32,
    /// Shortest valid range, metres.
    pub range_min: f32,
    /// Longest valid range, metres.
    pub range_max: f32,
    /// One range per beam, metres.
    pub ranges: Vec<f32>,
    /// Intensities (may be empty).
    pub intensities: Vec<f32>,
}
ros_type!(LaserScan, "sensor_msgs", "LaserScan");

/// `sensor_msgs/Range`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Range {
    /// Stamp and the sensor's frame.
    pub header: Header,
    /// `ULTRASOUND` (0) or `INFRARED` (1).
    pub radiation_type: u8,
    /// Arc of the reading, radians.
    pub field_of_view: f32,
    /// Shortest valid range, metres.
    pub min_range: f32,
    /// Longest valid range, metres.
    pub max_range: f32,
    /// The reading (metres, or raw units under a sensor profile).
    pub range: f32,
}
ros_type!(Range, "sensor_msgs", "Range");

impl Range {
    /// `radiation_type` of a sonar.
    pub const ULTRASOUND: u8 = 0;
    /// `radiation_type` of an infrared sensor.
    pub const INFRARED: u8 = 1;
}
