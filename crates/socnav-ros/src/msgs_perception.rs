//! What the robot perceives, as ROS 2 messages, field for field in the order of their
//! `.msg` definitions: range sensors (`sensor_msgs/LaserScan`, a lidar or a simulated
//! ring of beams; `sensor_msgs/Range`, one sonar or infrared sensor, as on the paper's
//! AmigoBot) and tracked people, the crowd policies' input (`people_msgs/People` of the
//! ROS people stack on `/people`, HuNavSim's `hunav_msgs/Agents` on `/human_states`).
//!
//! `hunav_msgs/Agent` is as in robotics-upo/hunav_sim's `hunav_msgs/msg/Agent.msg` with
//! `skin`. DDS matches by type name only: a revision with other fields does not decode,
//! and each such sample is reported and skipped.

use crate::msgs::{Header, Point, Pose, Twist, ros_type};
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

/// `people_msgs/Person`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Person {
    /// Track name.
    pub name: String,
    /// Position in the header's frame, metres.
    pub position: Point,
    /// Velocity in the header's frame, m/s.
    pub velocity: Point,
    /// Tracker confidence in [0, 1].
    pub reliability: f64,
    /// Tag names.
    pub tagnames: Vec<String>,
    /// Tag values.
    pub tags: Vec<String>,
}

/// `people_msgs/People`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct People {
    /// Stamp and the frame of every person's position and velocity.
    pub header: Header,
    /// The tracked people.
    pub people: Vec<Person>,
}
ros_type!(People, "people_msgs", "People");

/// `hunav_msgs/Agent`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Agent {
    /// Agent id.
    pub id: i32,
    /// `PERSON` (1), `ROBOT` (2) or `OTHER` (3).
    pub r#type: u8,
    /// Appearance.
    pub skin: u8,
    /// Behaviour (`BEH_REGULAR` 1 ... `BEH_THREATENING` 6).
    pub behavior: u8,
    /// Name.
    pub name: String,
    /// Behaviour state.
    pub behavior_state: u8,
    /// Group (-1: none).
    pub group_id: i8,
    /// Pose in the header's frame.
    pub position: Pose,
    /// Heading, radians.
    pub yaw: f32,
    /// Velocity in the header's frame (linear x, y; angular z).
    pub velocity: Twist,
    /// Preferred speed, m/s.
    pub desired_velocity: f32,
    /// Radius, metres.
    pub radius: f32,
    /// Speed, m/s.
    pub linear_vel: f32,
    /// Turn rate, rad/s.
    pub angular_vel: f32,
    /// Goals.
    pub goals: Vec<Pose>,
    /// Whether the goals repeat.
    pub cyclic_goals: bool,
    /// Goal radius, metres.
    pub goal_radius: f32,
    /// Closest obstacle points.
    pub closest_obs: Vec<Point>,
}

impl Agent {
    /// `type` of a person.
    pub const PERSON: u8 = 1;
    /// `type` of a robot.
    pub const ROBOT: u8 = 2;
}

/// `hunav_msgs/Agents`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Agents {
    /// Stamp and frame.
    pub header: Header,
    /// The agents.
    pub agents: Vec<Agent>,
}
ros_type!(Agents, "hunav_msgs", "Agents");
