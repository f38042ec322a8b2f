//! The node's settings, `node.toml`: topic names, QoS, frame ids, rates, the ROS 2
//! distribution (its GID size), DDS domain and network, and the goal-seeking and crowd
//! controllers' driving settings. Every field has a default (`socnav-ros config` prints
//! them all); `NodeConfig::load` (in [`crate::config_check`]) refuses unknown fields and
//! checks every value, the error naming the field and its allowed range.

use serde::{Deserialize, Serialize};
use socnav_goal::SensorProfile;

/// A `node.toml` that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// Not TOML of the settings' shape (an unknown field, a wrong type).
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message (it names the field).
        message: String,
    },
    /// A value out of its range.
    #[error("`{field}` = {value}: allowed {allowed}")]
    Value {
        /// The field, e.g. `qos.depth`.
        field: &'static str,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
}

/// Delivery of a topic's samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Delivery {
    /// Samples may be lost, never resent (ROS's sensor-data profile).
    BestEffort,
    /// Lost samples are resent (ROS's default profile).
    Reliable,
}

/// Topic names (absolute ROS names).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Topics {
    /// `sensor_msgs/LaserScan` in.
    pub scan: String,
    /// One `sensor_msgs/Range` topic per layout sensor, in the layout's order (replaces
    /// the scan when not empty).
    pub ranges: Vec<String>,
    /// `nav_msgs/Odometry` in.
    pub odom: String,
    /// `geometry_msgs/PoseStamped` goal in.
    pub goal: String,
    /// `geometry_msgs/Twist` out.
    pub cmd_vel: String,
    /// `people_msgs/People` in (crowd node, `crowd.people_source = "people"`).
    pub people: String,
    /// `hunav_msgs/Agents` in (crowd node, `crowd.people_source = "hunav"`).
    pub human_states: String,
    /// `rosgraph_msgs/Clock` (published by `socnav-ros sim`).
    pub clock: String,
}

impl Default for Topics {
    fn default() -> Self {
        Self {
            scan: "/scan".into(),
            ranges: Vec::new(),
            odom: "/odom".into(),
            goal: "/goal_pose".into(),
            cmd_vel: "/cmd_vel".into(),
            people: "/people".into(),
            human_states: "/human_states".into(),
            clock: "/clock".into(),
        }
    }
}

/// Quality of service per kind of topic.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Qos {
    /// Scan, ranges, odometry, people: ROS's sensor-data profile is best effort.
    pub sensor: Delivery,
    /// The goal pose (rviz and nav2 publish it reliable).
    pub goal: Delivery,
    /// `cmd_vel`: reliable, as ROS's default profile.
    pub command: Delivery,
    /// Keep-last history depth of every topic, 1..=1000.
    pub depth: usize,
}

impl Default for Qos {
    fn default() -> Self {
        Self {
            sensor: Delivery::BestEffort,
            goal: Delivery::Reliable,
            command: Delivery::Reliable,
            depth: 10,
        }
    }
}

/// Frame ids.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Frames {
    /// Frame of odometry poses, goals and tracked people (`header.frame_id`); a goal or
    /// people message in another frame is reported and skipped (no tf here).
    pub odom: String,
    /// The robot's frame (`child_frame_id` of odometry; `cmd_vel` is in it).
    pub base: String,
    /// Frame of the scan; its angles are taken as the robot's (x forward, y left).
    pub scan: String,
}

impl Default for Frames {
    fn default() -> Self {
        Self {
            odom: "odom".into(),
            base: "base_link".into(),
            scan: "base_link".into(),
        }
    }
}

/// Timing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Rates {
    /// An input older than this (wall clock since it arrived) is stale: the node
    /// publishes zero velocity and says which, seconds in (0, 60].
    pub stale_after_s: f64,
    /// Rate of those zero commands while inputs are stale or missing, Hz in (0, 100].
    pub watchdog_hz: f64,
}

impl Default for Rates {
    fn default() -> Self {
        Self {
            stale_after_s: 1.0,
            watchdog_hz: 5.0,
        }
    }
}

/// Lock-step with `socnav-ros sim`: act on a frame only once the odometry (and goal) of
/// the same stamp has arrived, and never publish watchdog stops (the simulator is the
/// clock and steps on each command). Off on a robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Lockstep {
    /// On: wait for same-stamp inputs.
    pub enabled: bool,
    /// Longest wait for them, seconds in (0, 60]; then the frame stops the robot.
    pub wait_s: f64,
}

impl Default for Lockstep {
    fn default() -> Self {
        Self {
            enabled: false,
            wait_s: 5.0,
        }
    }
}

/// A sensor profile: a preset name (`"amigobot"`) or its three numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ProfileSetting {
    /// `"amigobot"`.
    Preset(String),
    /// `{ raw_max, sim_min, sim_max }`.
    Custom(SensorProfile),
}

/// The goal-seeking node's driving (checked by `socnav_goal::BridgeDriver::new` when the
/// node starts, as `socnav goal bridge` checks its flags).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GoalSettings {
    /// A fixed goal `[x, y]` in the odometry frame (absent: from the goal topic).
    pub goal: Option<[f64; 2]>,
    /// Stop within this distance of the goal, metres in (0, 10].
    pub tolerance: f64,
    /// Distance from the robot's centre to its range sensors, metres in [0, 5].
    pub sensor_offset: f64,
    /// Raw `Range` units to the simulated scale (absent: metres).
    pub profile: Option<ProfileSetting>,
    /// Largest forward speed sent, m/s in (0, 10].
    pub v_max: f64,
    /// Largest turn rate sent, rad/s in (0, 20].
    pub omega_max: f64,
}

impl Default for GoalSettings {
    fn default() -> Self {
        let d = socnav_goal::DriverSettings::default();
        Self {
            goal: None,
            tolerance: d.goal_tolerance,
            sensor_offset: d.sensor_offset,
            profile: None,
            v_max: d.v_max,
            omega_max: d.omega_max,
        }
    }
}

/// Where the crowd node reads tracked people.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PeopleSource {
    /// `people_msgs/People` on `topics.people`.
    People,
    /// HuNavSim's `hunav_msgs/Agents` on `topics.human_states`.
    Hunav,
}

/// The crowd node's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CrowdSettings {
    /// Where people come from.
    pub people_source: PeopleSource,
    /// Stop within this distance of the goal, metres in (0, 10].
    pub tolerance: f64,
    /// Most people acted on (the nearest are kept), 1..=1000.
    pub max_people: usize,
}

impl Default for CrowdSettings {
    fn default() -> Self {
        Self {
            people_source: PeopleSource::People,
            tolerance: 0.3,
            max_people: 50,
        }
    }
}

/// Everything in `node.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodeConfig {
    /// The ROS 2 distribution of the graph: `humble` (24-byte GIDs in the graph
    /// information) or `iron`, `jazzy`, `kilted` (16-byte). Must match the build (the
    /// default build is Jazzy's; `--no-default-features --features humble` is Humble's).
    pub ros_distro: String,
    /// DDS domain (`ROS_DOMAIN_ID`), 0..=232.
    pub domain_id: u16,
    /// Discovery and data on 127.0.0.1 only (no multicast or traffic on other
    /// interfaces); off to reach a robot on the network.
    pub loopback_only: bool,
    /// The node's name.
    pub node_name: String,
    /// The node's namespace (absolute).
    pub namespace: String,
    /// Topic names.
    pub topics: Topics,
    /// QoS.
    pub qos: Qos,
    /// Frame ids.
    pub frames: Frames,
    /// Timing.
    pub rates: Rates,
    /// Lock-step with the simulator.
    pub lockstep: Lockstep,
    /// Goal-seeking node.
    pub goal: GoalSettings,
    /// Crowd node.
    pub crowd: CrowdSettings,
}

impl Default for NodeConfig {
    fn default() -> Self {
        Self {
            ros_distro: "jazzy".into(),
            domain_id: 0,
            loopback_only: false,
            node_name: "socnav".into(),
            namespace: "/".into(),
            topics: Topics::default(),
            qos: Qos::default(),
            frames: Frames::default(),
            rates: Rates::default(),
            lockstep: Lockstep::default(),
            goal: GoalSettings::default(),
            crowd: CrowdSettings::default(),
        }
    }
}

/// Distributions this crate knows, with their GID size in bytes.
pub const DISTROS: [(&str, usize); 4] =
    [("humble", 24), ("iron", 16), ("jazzy", 16), ("kilted", 16)];

impl NodeConfig {
    /// The whole file, every default written out.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// The sensor profile, the preset resolved.
    pub fn profile(&self) -> Option<SensorProfile> {
        match &self.goal.profile {
            None => None,
            Some(ProfileSetting::Custom(p)) => Some(*p),
            Some(ProfileSetting::Preset(_)) => Some(SensorProfile::AMIGOBOT),
        }
    }
}
