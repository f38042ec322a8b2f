//! Tracked people, the crowd policies' input: `people_msgs/People` (the ROS people stack,
//! `/people`) and HuNavSim's `hunav_msgs/Agents` (`/human_states`), field for field as in
//! their `.msg` definitions (`hunav_msgs/Agent` as in robotics-upo/hunav_sim's
//! `hunav_msgs/msg/Agent.msg` with `skin`; DDS matches by type name only, so a revision
//! with other fields is refused sample by sample as undecodable, never misread silently
//! unless it has the same layout).

use crate::msgs::{Header, Point, Pose, Twist, ros_type};
use serde::{Deserialize, Serialize};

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
