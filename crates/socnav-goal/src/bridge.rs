//! The hardware path (paper IV): robot middleware messages in, velocity commands out, in
//! the JSON of the rosbridge v2 protocol, so a controller trained here drives a ROS 2 robot
//! through `rosbridge_server` (one WebSocket relay, e.g. `websocat`) without ROS in this
//! project.
//!
//! In: `sensor_msgs/LaserScan` on one topic, or one `sensor_msgs/Range` per sensor (sonar
//! rings such as the paper's AmigoBot), `nav_msgs/Odometry` (pose), and the goal as
//! `geometry_msgs/PoseStamped` (or fixed at start). Out: `geometry_msgs/Twist` on
//! `/cmd_vel`. [`Bridge::handle`] takes one JSON line and returns the [`Observation`] of a
//! completed sensor frame (a scan, or every range topic once) when the pose and the goal
//! are known; the controller's command goes back with [`twist_line`].
//!
//! Readings are made exactly as in simulation: each layout sensor reads the nearest return
//! within its sector (`angle +- sweep / 2`, the nearest beam when the sweep is 0), less the
//! sensor's offset from the robot's centre (the simulated rays start at the rim), clipped
//! at the layout's range, with the beyond-the-goal exception. Raw `Range` values in
//! hardware units go through a [`SensorProfile`] first.

use crate::Command;
use crate::diff_drive::wrap_angle;
use crate::sensors::{SensorLayout, SensorProfile};
use crate::world::Observation;
use serde::Deserialize;
use socnav_sim::Vec2;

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

/// A message that cannot be used.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BridgeError {
    /// Not a rosbridge JSON object, or a message without the fields its type needs.
    #[error("bridge message {what}: {message}")]
    Message {
        /// Which message (topic or "line").
        what: String,
        /// The parser's complaint.
        message: String,
    },
    /// A `LaserScan` whose angles cannot be used.
    #[error("scan on {topic}: {problem}")]
    Scan {
        /// The topic.
        topic: String,
        /// What is wrong.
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

#[derive(Deserialize)]
struct Envelope {
    op: String,
    #[serde(default)]
    topic: String,
    #[serde(default)]
    msg: serde_json::Value,
}

#[derive(Deserialize)]
struct Xy {
    #[serde(default)]
    x: f64,
    #[serde(default)]
    y: f64,
}

#[derive(Deserialize)]
struct Quaternion {
    #[serde(default)]
    x: f64,
    #[serde(default)]
    y: f64,
    #[serde(default)]
    z: f64,
    #[serde(default = "one")]
    w: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Deserialize)]
struct RosPose {
    position: Xy,
    orientation: Quaternion,
}

#[derive(Deserialize)]
struct PoseHolder {
    pose: RosPose,
}

/// `nav_msgs/Odometry`: the pose is `pose.pose` (a `PoseWithCovariance`).
#[derive(Deserialize)]
struct NestedPose {
    pose: PoseHolder,
}

/// `geometry_msgs/PoseStamped`: the pose is `pose` (header alongside).
#[derive(Deserialize)]
struct StampedPose {
    pose: RosPose,
}

/// Position and yaw of a ROS pose.
fn planar(p: &RosPose) -> (Vec2, f64) {
    let q = &p.orientation;
    let yaw = (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z));
    (Vec2::new(p.position.x, p.position.y), yaw)
}

/// `sensor_msgs/LaserScan`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct LaserScan {
    /// Angle of the first beam, radians (0: straight ahead, positive: left).
    pub angle_min: f64,
    /// Angle between beams, radians.
    pub angle_increment: f64,
    /// Returns below this are invalid.
    #[serde(default)]
    pub range_min: f64,
    /// Returns above this are "nothing seen".
    pub range_max: f64,
    /// One return per beam, metres (`null` for rosbridge's NaN / inf).
    pub ranges: Vec<Option<f64>>,
}

#[derive(Deserialize)]
struct RangeMsg {
    range: Option<f64>,
    #[serde(default)]
    max_range: Option<f64>,
}

/// The bridge's state between messages.
#[derive(Clone, Debug)]
pub struct Bridge {
    config: BridgeConfig,
    pose: Option<(Vec2, f64)>,
    goal: Option<Vec2>,
    ranges: Vec<Option<f64>>,
}

impl Bridge {
    /// A bridge with no pose yet and `goal` (None: wait for the goal topic). Refuses range
    /// topics that are not one per layout sensor, and a negative or non-finite sensor
    /// offset.
    pub fn new(config: BridgeConfig, goal: Option<Vec2>) -> Result<Self, BridgeError> {
        let n = config.range_topics.len();
        let sensors = config.layout.angles.len();
        if n != 0 && n != sensors {
            return Err(BridgeError::Config {
                field: "range_topics",
                problem: format!(
                    "{n} topics for {sensors} sensors: give one per sensor, or none to read a LaserScan"
                ),
            });
        }
        if !(config.sensor_offset.is_finite() && config.sensor_offset >= 0.0) {
            return Err(BridgeError::Config {
                field: "sensor_offset",
                problem: format!("{} m: allowed a finite value >= 0", config.sensor_offset),
            });
        }
        Ok(Self {
            config,
            pose: None,
            goal,
            ranges: vec![None; n],
        })
    }

    /// The rosbridge operations to send first: subscriptions and the command topic's
    /// advertisement, one JSON line each.
    pub fn opening_lines(&self) -> Vec<String> {
        let c = &self.config;
        let sub = |topic: &str, ty: &str| {
            serde_json::json!({"op": "subscribe", "topic": topic, "type": ty}).to_string()
        };
        let mut out = vec![
            sub(&c.odom_topic, "nav_msgs/msg/Odometry"),
            sub(&c.goal_topic, "geometry_msgs/msg/PoseStamped"),
        ];
        if c.range_topics.is_empty() {
            out.push(sub(&c.scan_topic, "sensor_msgs/msg/LaserScan"));
        } else {
            out.extend(
                c.range_topics
                    .iter()
                    .map(|t| sub(t, "sensor_msgs/msg/Range")),
            );
        }
        out.push(
            serde_json::json!({"op": "advertise", "topic": c.cmd_topic, "type": "geometry_msgs/msg/Twist"})
                .to_string(),
        );
        out
    }

    /// The goal (from the goal topic, or fixed at start).
    pub fn goal(&self) -> Option<Vec2> {
        self.goal
    }

    /// The robot's position and heading from the last odometry, and the goal.
    pub fn pose_and_goal(&self) -> Option<((Vec2, f64), Vec2)> {
        Some((self.pose?, self.goal?))
    }

    /// Goal distance (from the centre), heading error and goal distance from the sensors,
    /// once the pose and the goal are known.
    fn goal_frame(&self) -> Option<(f64, f64, f64)> {
        let ((p, heading), goal) = self.pose_and_goal()?;
        let (d, err) = goal_terms(p, heading, goal);
        Some((d, err, (d - self.config.sensor_offset).max(0.0)))
    }

    /// Takes one rosbridge JSON line; returns the observation when it completes a
    /// sensor frame and the pose and goal are known. Other operations (e.g. status) and
    /// topics are ignored.
    pub fn handle(&mut self, line: &str) -> Result<Option<Observation>, BridgeError> {
        let env: Envelope = serde_json::from_str(line).map_err(|e| BridgeError::Message {
            what: "line".into(),
            message: e.to_string(),
        })?;
        if env.op != "publish" {
            return Ok(None);
        }
        let parse_err = |e: serde_json::Error| BridgeError::Message {
            what: env.topic.clone(),
            message: e.to_string(),
        };
        let c = &self.config;
        if env.topic == c.odom_topic {
            let p: NestedPose = serde_json::from_value(env.msg).map_err(parse_err)?;
            self.pose = Some(planar(&p.pose.pose));
            return Ok(None);
        }
        if env.topic == c.goal_topic {
            let p: StampedPose = serde_json::from_value(env.msg).map_err(parse_err)?;
            self.goal = Some(planar(&p.pose).0);
            return Ok(None);
        }
        if c.range_topics.is_empty() && env.topic == c.scan_topic {
            let scan: LaserScan = serde_json::from_value(env.msg).map_err(parse_err)?;
            let Some((d, err, from_rim)) = self.goal_frame() else {
                return Ok(None);
            };
            let readings =
                scan_readings(&scan, &self.config, from_rim, err).map_err(|problem| {
                    BridgeError::Scan {
                        topic: self.config.scan_topic.clone(),
                        problem,
                    }
                })?;
            return Ok(Some(Observation {
                goal_distance: d,
                heading_error: err,
                readings,
            }));
        }
        if let Some(i) = c.range_topics.iter().position(|t| *t == env.topic) {
            let r: RangeMsg = serde_json::from_value(env.msg).map_err(parse_err)?;
            let metres = match (self.config.profile, r.range) {
                (Some(p), Some(raw)) => p.to_normalised(raw) * self.config.layout.range,
                (None, Some(m)) if m.is_finite() && r.max_range.is_none_or(|mx| m <= mx) => m,
                _ => f64::INFINITY,
            };
            self.ranges[i] = Some(metres - self.config.sensor_offset);
            if self.ranges.iter().all(Option::is_some) {
                let Some((d, err, from_rim)) = self.goal_frame() else {
                    return Ok(None);
                };
                let layout = &self.config.layout;
                let readings = layout
                    .angles
                    .iter()
                    .zip(std::mem::replace(
                        &mut self.ranges,
                        vec![None; layout.angles.len()],
                    ))
                    .map(|(a, r)| {
                        layout.reading(r.unwrap_or(f64::INFINITY), from_rim, wrap_angle(err - a))
                    })
                    .collect();
                return Ok(Some(Observation {
                    goal_distance: d,
                    heading_error: err,
                    readings,
                }));
            }
        }
        Ok(None)
    }
}

/// Goal distance and heading error (goal direction minus heading) of a pose.
pub fn goal_terms(position: Vec2, heading: f64, goal: Vec2) -> (f64, f64) {
    let to = goal - position;
    (to.norm(), wrap_angle(to.y.atan2(to.x) - heading))
}

/// The layout's readings from a scan (see the module docs); `goal_distance` is measured
/// from the sensors (the robot's centre distance less the sensor offset).
pub fn scan_readings(
    scan: &LaserScan,
    config: &BridgeConfig,
    goal_distance: f64,
    heading_error: f64,
) -> Result<Vec<f64>, String> {
    let usable = scan.angle_increment.is_finite()
        && scan.angle_increment != 0.0
        && scan.angle_min.is_finite();
    if !usable {
        return Err(format!(
            "angle_min {} / angle_increment {}: need finite values and a non-zero increment",
            scan.angle_min, scan.angle_increment
        ));
    }
    let layout = &config.layout;
    let beams: Vec<(f64, f64)> = scan
        .ranges
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let a = wrap_angle(scan.angle_min + i as f64 * scan.angle_increment);
            let hit = match r {
                Some(r) if r.is_finite() && *r >= scan.range_min && *r <= scan.range_max => {
                    (r - config.sensor_offset).max(0.0)
                }
                _ => f64::INFINITY,
            };
            (a, hit)
        })
        .collect();
    let half = layout.sweep / 2.0 + 1e-9;
    Ok(layout
        .angles
        .iter()
        .map(|&a| {
            let in_sector = beams
                .iter()
                .filter(|(b, _)| wrap_angle(b - a).abs() <= half)
                .map(|&(b, hit)| layout.reading(hit, goal_distance, wrap_angle(heading_error - b)))
                .fold(f64::INFINITY, f64::min);
            if in_sector.is_finite() {
                in_sector
            } else {
                // No beam inside the sector (a narrow sweep between beams): the nearest beam.
                beams
                    .iter()
                    .min_by(|x, y| {
                        wrap_angle(x.0 - a)
                            .abs()
                            .total_cmp(&wrap_angle(y.0 - a).abs())
                    })
                    .map_or(layout.range, |&(b, hit)| {
                        layout.reading(hit, goal_distance, wrap_angle(heading_error - b))
                    })
            }
        })
        .collect())
}

/// The `geometry_msgs/Twist` publication of a command, one JSON line.
pub fn twist_line(topic: &str, cmd: Command) -> String {
    serde_json::json!({
        "op": "publish",
        "topic": topic,
        "msg": {
            "linear": {"x": cmd.v, "y": 0.0, "z": 0.0},
            "angular": {"x": 0.0, "y": 0.0, "z": cmd.omega},
        }
    })
    .to_string()
}

/// The messages a robot would publish, made from a simulated world: a 360-beam
/// `LaserScan` from the robot's centre, its `Odometry` and its goal. With these the bridge
/// runs end to end without a robot (tests, `socnav goal bridge --loopback`).
pub mod loopback {
    use crate::GoalWorld;
    use socnav_sim::Vec2;

    /// A `LaserScan` publication: `beams` beams over the full circle from straight
    /// behind, measured from the robot's centre, `range_max` metres.
    pub fn scan_line(world: &GoalWorld, topic: &str, beams: usize, range_max: f64) -> String {
        let inc = std::f64::consts::TAU / beams as f64;
        let min = -std::f64::consts::PI;
        let ranges: Vec<Option<f64>> = (0..beams)
            .map(|i| {
                let th = world.pose.heading + min + i as f64 * inc;
                let t = world.cast(world.pose.position, Vec2::new(th.cos(), th.sin()));
                (t <= range_max).then_some(t)
            })
            .collect();
        serde_json::json!({"op": "publish", "topic": topic, "msg": {
            "angle_min": min, "angle_max": min + inc * (beams - 1) as f64,
            "angle_increment": inc, "range_min": 0.0, "range_max": range_max,
            "ranges": ranges,
        }})
        .to_string()
    }

    /// A `geometry_msgs/Pose` at `p` facing `yaw`.
    fn pose(p: Vec2, yaw: f64) -> serde_json::Value {
        serde_json::json!({
            "position": {"x": p.x, "y": p.y, "z": 0.0},
            "orientation": {"x": 0.0, "y": 0.0, "z": (yaw / 2.0).sin(), "w": (yaw / 2.0).cos()},
        })
    }

    /// An `Odometry` publication of the robot's pose (`msg.pose.pose`).
    pub fn odometry_line(world: &GoalWorld, topic: &str) -> String {
        let msg = serde_json::json!({
            "header": {"frame_id": "odom"},
            "child_frame_id": "base_link",
            "pose": {"pose": pose(world.pose.position, world.pose.heading)},
        });
        serde_json::json!({"op": "publish", "topic": topic, "msg": msg}).to_string()
    }

    /// A `PoseStamped` publication of the goal (`msg.pose`).
    pub fn goal_line(world: &GoalWorld, topic: &str) -> String {
        let msg = serde_json::json!({
            "header": {"frame_id": "odom"},
            "pose": pose(world.goal, 0.0),
        });
        serde_json::json!({"op": "publish", "topic": topic, "msg": msg}).to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(layout: SensorLayout) -> BridgeConfig {
        BridgeConfig {
            layout,
            scan_topic: "/scan".into(),
            range_topics: Vec::new(),
            odom_topic: "/odom".into(),
            goal_topic: "/goal_pose".into(),
            cmd_topic: "/cmd_vel".into(),
            sensor_offset: 0.0,
            profile: None,
        }
    }

    #[test]
    fn a_scan_waits_for_pose_and_goal_and_bad_lines_name_the_problem() {
        let mut b = Bridge::new(config(SensorLayout::front3()), None).unwrap();
        let scan = r#"{"op":"publish","topic":"/scan","msg":{"angle_min":-1.0,"angle_increment":0.5,"range_max":5.0,"ranges":[1.0,2.0,null,4.0,5.0]}}"#;
        assert_eq!(b.handle(scan), Ok(None));
        let odom = r#"{"op":"publish","topic":"/odom","msg":{"pose":{"pose":{"position":{"x":0,"y":0,"z":0},"orientation":{"x":0,"y":0,"z":0,"w":1}}}}}"#;
        b.handle(odom).unwrap();
        let goal = r#"{"op":"publish","topic":"/goal_pose","msg":{"header":{"frame_id":"odom"},"pose":{"position":{"x":0,"y":2},"orientation":{"w":1}}}}"#;
        b.handle(goal).unwrap();
        assert_eq!(b.goal(), Some(Vec2::new(0.0, 2.0)));
        // The goal is a PoseStamped (`msg.pose`), not an Odometry (`msg.pose.pose`).
        let e = b
            .handle(&odom.replace("/odom", "/goal_pose"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("/goal_pose") && e.contains("position"), "{e}");
        let o = b.handle(scan).unwrap().unwrap();
        assert!((o.goal_distance - 2.0).abs() < 1e-12);
        assert!((o.heading_error - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // front3 sweeps 45 degrees around +45, 0 and -45 degrees: the left sensor sees
        // the beams at 0.5 and 1 rad (4 and 5 m, clipped at 3), the middle one only the
        // null beam at 0 (nothing seen), the right one the beams at -1 and -0.5 (1, 2 m).
        assert_eq!(o.readings, vec![3.0, 3.0, 1.0]);
        let e = b.handle("not json").unwrap_err().to_string();
        assert!(e.contains("bridge message line"), "{e}");
        let bad = r#"{"op":"publish","topic":"/scan","msg":{"angle_min":0,"angle_increment":0,"range_max":5,"ranges":[1]}}"#;
        let e = b.handle(bad).unwrap_err().to_string();
        assert!(e.contains("non-zero increment"), "{e}");
        assert_eq!(b.handle(r#"{"op":"status","level":"info"}"#), Ok(None));
    }

    #[test]
    fn raw_sonar_ranges_go_through_the_profile_and_complete_a_frame_when_all_arrive() {
        let mut c = config(SensorLayout::front3());
        c.range_topics = vec!["/s0".into(), "/s1".into(), "/s2".into()];
        c.profile = Some(SensorProfile::AMIGOBOT);
        let mut wrong = c.clone();
        wrong.range_topics.pop();
        let e = Bridge::new(wrong, None).unwrap_err().to_string();
        assert!(e.contains("`range_topics`: 2 topics for 3 sensors"), "{e}");
        let mut b = Bridge::new(c, Some(Vec2::new(10.0, 0.0))).unwrap();
        b.handle(r#"{"op":"publish","topic":"/odom","msg":{"pose":{"pose":{"position":{"x":0,"y":0},"orientation":{"w":1}}}}}"#).unwrap();
        let range = |t: &str, raw: f64| {
            format!(r#"{{"op":"publish","topic":"{t}","msg":{{"range":{raw}}}}}"#)
        };
        assert_eq!(b.handle(&range("/s0", 4820.0)), Ok(None));
        assert_eq!(b.handle(&range("/s1", 2410.0)), Ok(None));
        let o = b.handle(&range("/s2", 0.0)).unwrap().unwrap();
        assert_eq!(o.readings, vec![3.0, 1.5, 0.0]);
        let subs = b.opening_lines();
        assert!(
            subs.iter()
                .any(|l| l.contains("sensor_msgs/msg/Range") && l.contains("/s2"))
        );
        assert!(subs.last().unwrap().contains("\"advertise\""));
    }

    #[test]
    fn twist_line_carries_v_and_omega() {
        let l = twist_line(
            "/cmd_vel",
            Command {
                v: 0.4,
                omega: -1.5,
            },
        );
        let v: serde_json::Value = serde_json::from_str(&l).unwrap();
        assert_eq!(v["topic"], "/cmd_vel");
        assert_eq!(v["msg"]["linear"]["x"], 0.4);
        assert_eq!(v["msg"]["angular"]["z"], -1.5);
    }
}
