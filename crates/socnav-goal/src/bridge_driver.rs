//! The bridge runtime's setup: a [`SensingController`] with the topics, the goal, the goal
//! tolerance and the command limits it drives a robot with ([`BridgeDriver`], every
//! setting checked once), and the [`Bridges`] that convert the robot's messages for it —
//! one [`Bridge`] per sensor layout the controller reads (an ensemble may mix them), all
//! fed the same messages. [`crate::bridge_run`] runs the message loop.

use crate::bridge::{Bridge, BridgeConfig, BridgeError, BridgeReply, MAX_POSITION};
use crate::controller::SensingController;
use crate::diff_drive::DriveLimits;
use crate::map::GoalMap;
use crate::sensors::{SensorLayout, SensorProfile};
use crate::world::Observation;
use socnav_sim::Vec2;

/// A goal position text that is not two finite numbers within [`MAX_POSITION`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{given:?}: {problem}")]
pub struct GoalTextError {
    /// The text given.
    pub given: String,
    /// What is wrong with it.
    pub problem: String,
}

/// A goal position as text, `X,Y` (spaces around the numbers allowed): two finite numbers,
/// each within [`MAX_POSITION`] (what [`DriverSettings::goal`] accepts).
pub fn parse_goal(s: &str) -> Result<(f64, f64), GoalTextError> {
    let error = |problem: String| GoalTextError {
        given: s.to_string(),
        problem,
    };
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| error("expected X,Y, e.g. 5,0 or -1,2".to_string()))?;
    let n = |t: &str| match t.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v.abs() <= MAX_POSITION => Ok(v),
        Ok(v) => Err(error(format!(
            "{v} is out of range (allowed finite values within +-{MAX_POSITION})"
        ))),
        Err(e) => Err(error(format!("{t:?} is not a number ({e}); expected X,Y"))),
    };
    Ok((n(x)?, n(y)?))
}

/// How the bridge drives: topics, conversion, goal and limits ([`Default`] is the
/// defaults). With the `clap` feature, the flags of `socnav goal bridge` (the docs are
/// their help; the sensor profile is set by the command's own `--amigobot-ranges`).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct DriverSettings {
    /// Goal position `X,Y` in the odometry frame, metres, finite within +-1e6 (otherwise
    /// the goal topic sets it), e.g. `--goal 5,0`, `--goal -1,2` or `--goal=-1.5,2`.
    #[cfg_attr(feature = "clap", arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = parse_goal))]
    pub goal: Option<(f64, f64)>,
    /// Stop (publish zero velocity) within this distance of the goal, metres, in (0, 10].
    #[cfg_attr(feature = "clap", arg(long, value_name = "M", default_value_t = DriverSettings::default().goal_tolerance))]
    pub goal_tolerance: f64,
    /// sensor_msgs/LaserScan topic.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = DriverSettings::default().scan_topic))]
    pub scan_topic: String,
    /// One sensor_msgs/Range topic per sensor of the model's layout, in its order
    /// (replaces the scan), e.g. /sonar/0,/sonar/1,/sonar/2.
    #[cfg_attr(
        feature = "clap",
        arg(long, value_delimiter = ',', value_name = "TOPICS")
    )]
    pub range_topics: Vec<String>,
    /// nav_msgs/Odometry topic.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = DriverSettings::default().odom_topic))]
    pub odom_topic: String,
    /// geometry_msgs/PoseStamped goal topic.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = DriverSettings::default().goal_topic))]
    pub goal_topic: String,
    /// geometry_msgs/Twist command topic.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = DriverSettings::default().cmd_topic))]
    pub cmd_topic: String,
    /// Distance from the robot's centre to its range sensors, metres, in [0, 5] (the
    /// simulated sensors read from the rim of the 0.2 m robot: 0.2 for a centred lidar).
    #[cfg_attr(feature = "clap", arg(long, value_name = "M", default_value_t = DriverSettings::default().sensor_offset))]
    pub sensor_offset: f64,
    /// Raw hardware units of the `Range` values (None: metres).
    #[cfg_attr(feature = "clap", arg(skip))]
    pub profile: Option<SensorProfile>,
    /// Largest forward speed sent, m/s, in (0, 10].
    #[cfg_attr(feature = "clap", arg(long, value_name = "M/S", default_value_t = DriverSettings::default().v_max))]
    pub v_max: f64,
    /// Largest turn rate sent, rad/s, in (0, 20].
    #[cfg_attr(feature = "clap", arg(long, value_name = "RAD/S", default_value_t = DriverSettings::default().omega_max))]
    pub omega_max: f64,
}

impl Default for DriverSettings {
    fn default() -> Self {
        Self {
            goal: None,
            goal_tolerance: 0.1,
            scan_topic: "/scan".into(),
            range_topics: Vec::new(),
            odom_topic: "/odom".into(),
            goal_topic: "/goal_pose".into(),
            cmd_topic: "/cmd_vel".into(),
            sensor_offset: 0.2,
            profile: None,
            v_max: 1.0,
            omega_max: 2.0,
        }
    }
}

/// A [`DriverSettings`] the controller cannot drive with.
#[derive(Clone, Debug, thiserror::Error, PartialEq)]
pub enum DriverError {
    /// A number out of its range.
    #[error("`{field}` = {value}: allowed {allowed}")]
    Range {
        /// The setting (`goal_tolerance`, `sensor_offset`, `v_max`, `omega_max`).
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed interval, e.g. `(0, 10]`.
        allowed: String,
    },
    /// Range topics for an ensemble whose members read different layouts.
    #[error(
        "the model's members read {layouts} different sensor layouts; one Range topic per sensor needs a model with one (use a LaserScan)"
    )]
    MixedLayouts {
        /// Distinct layouts of the controller.
        layouts: usize,
    },
    /// Not one range topic per sensor.
    #[error(
        "{topics} topics for a model with {sensors} sensors (one topic per sensor, in the layout's order)"
    )]
    RangeTopicCount {
        /// Topics given.
        topics: usize,
        /// Sensors of the layout.
        sensors: usize,
    },
    /// A goal that is not two finite numbers.
    #[error("goal {x},{y}: needs two finite numbers X,Y")]
    Goal {
        /// Its x.
        x: f64,
        /// Its y.
        y: f64,
    },
}

/// What the bridge drives with, checked once.
pub struct BridgeDriver {
    /// The controller.
    pub controller: Box<dyn SensingController>,
    /// Topics and conversion, with the controller's first sensor layout.
    pub config: BridgeConfig,
    /// Every sensor layout the controller reads, in its order.
    pub layouts: Vec<SensorLayout>,
    /// The fixed goal, if any.
    pub goal: Option<Vec2>,
    /// Stop within this distance of the goal, metres.
    pub tolerance: f64,
    /// Limits of the commands sent.
    pub limits: DriveLimits,
}

impl BridgeDriver {
    /// Checks `s` against the controller: ranges first (in the order of the fields),
    /// then the range topics, then the goal.
    pub fn new(
        controller: Box<dyn SensingController>,
        s: &DriverSettings,
    ) -> Result<Self, DriverError> {
        let check = |field: &'static str, value: f64, lo: f64, hi: f64, open: bool| {
            let ok =
                value.is_finite() && value <= hi && if open { value > lo } else { value >= lo };
            let l = if open { "(" } else { "[" };
            let allowed = format!("{l}{lo}, {hi}]");
            if ok {
                Ok(())
            } else {
                Err(DriverError::Range {
                    field,
                    value,
                    allowed,
                })
            }
        };
        check("goal_tolerance", s.goal_tolerance, 0.0, 10.0, true)?;
        check("sensor_offset", s.sensor_offset, 0.0, 5.0, false)?;
        check("v_max", s.v_max, 0.0, 10.0, true)?;
        check("omega_max", s.omega_max, 0.0, 20.0, true)?;
        let layouts = controller.layouts().to_vec();
        let layout = layouts[0].clone();
        if !s.range_topics.is_empty() && layouts.len() > 1 {
            return Err(DriverError::MixedLayouts {
                layouts: layouts.len(),
            });
        }
        if !s.range_topics.is_empty() && s.range_topics.len() != layout.angles.len() {
            return Err(DriverError::RangeTopicCount {
                topics: s.range_topics.len(),
                sensors: layout.angles.len(),
            });
        }
        let goal = match s.goal {
            None => None,
            Some((x, y)) if x.is_finite() && y.is_finite() => Some(Vec2::new(x, y)),
            Some((x, y)) => return Err(DriverError::Goal { x, y }),
        };
        Ok(Self {
            controller,
            config: BridgeConfig {
                layout,
                scan_topic: s.scan_topic.clone(),
                range_topics: s.range_topics.clone(),
                odom_topic: s.odom_topic.clone(),
                goal_topic: s.goal_topic.clone(),
                cmd_topic: s.cmd_topic.clone(),
                sensor_offset: s.sensor_offset,
                profile: s.profile,
            },
            layouts,
            goal,
            tolerance: s.goal_tolerance,
            limits: DriveLimits {
                v_min: 0.0,
                v_max: s.v_max,
                omega_max: s.omega_max,
            },
        })
    }

    /// Drives the simulated robot of `map` instead: its limits, and sensors read from
    /// its rim (the loopback scan is measured from the centre).
    pub fn for_map(&mut self, map: &GoalMap) {
        self.limits = map.robot.limits();
        self.config.sensor_offset = map.robot.radius;
    }
}

/// One [`Bridge`] per sensor layout of the controller, fed the same messages: a frame is
/// complete when all of them complete it (they do on the same scan).
pub struct Bridges(Vec<Bridge>);

impl Bridges {
    /// The bridges of `d`'s layouts, with `goal` fixed (None: from the goal topic).
    pub fn new(d: &BridgeDriver, goal: Option<Vec2>) -> Result<Self, BridgeError> {
        let one = |layout: &SensorLayout| {
            Bridge::new(
                BridgeConfig {
                    layout: layout.clone(),
                    ..d.config.clone()
                },
                goal,
            )
        };
        Ok(Self(d.layouts.iter().map(one).collect::<Result<_, _>>()?))
    }

    /// The subscriptions and advertisement to send first.
    pub fn opening_lines(&self) -> Vec<String> {
        self.0[0].opening_lines()
    }

    /// The current goal.
    pub fn goal(&self) -> Option<Vec2> {
        self.0[0].goal()
    }

    /// Every bridge handles `line`: the observations (one per layout) when a usable frame
    /// is done, `Err` (stop) when any bridge cannot use the line, `Ok(None)` otherwise.
    pub fn handle(&mut self, line: &[u8]) -> Result<Option<Vec<Observation>>, BridgeError> {
        let replies: Vec<_> = self.0.iter_mut().map(|b| b.handle_bytes(line)).collect();
        let mut obs = Vec::with_capacity(replies.len());
        let mut quiet = false;
        for r in replies {
            match r {
                BridgeReply::Stop(e) => return Err(e),
                BridgeReply::Drive(o) => obs.push(o),
                BridgeReply::Quiet => quiet = true,
            }
        }
        Ok((!quiet).then_some(obs))
    }
}
