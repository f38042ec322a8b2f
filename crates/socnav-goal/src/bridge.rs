//! The hardware path (paper IV): robot middleware messages in, velocity commands out, in
//! the JSON of the rosbridge v2 protocol, so a controller trained here drives a ROS 2 robot
//! through `rosbridge_server` (one WebSocket relay, e.g. `websocat`) without ROS in this
//! project.
//!
//! In: `sensor_msgs/LaserScan` on one topic, or one `sensor_msgs/Range` per sensor (sonar
//! rings such as the paper's AmigoBot), `nav_msgs/Odometry` (pose), and the goal as
//! `geometry_msgs/PoseStamped` (or fixed at start). Out: `geometry_msgs/Twist` on
//! `/cmd_vel`. [`Bridge::handle_bytes`] takes one input line and answers a
//! [`BridgeReply`]: drive with the [`Observation`] of a completed, usable sensor frame,
//! stop, or nothing to send; the controller's command goes back with [`twist_line`].
//!
//! Readings are made exactly as in simulation: each layout sensor reads the nearest return
//! within its sector (`angle +- sweep / 2`, the nearest beam when the sweep is 0), less the
//! sensor's offset from the robot's centre (the simulated rays start at the rim), clipped
//! at the layout's range, with the beyond-the-goal exception. Raw `Range` values in
//! hardware units go through a [`SensorProfile`] first.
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
//! given; with a [`SensorProfile`], raw values in `[0, inf]`. A sensor whose `Range` topic
//! stays silent while another one has reported [`RANGE_MISSING_LIMIT`] times stops the
//! robot, naming the silent topics.

use crate::Command;
use crate::diff_drive::wrap_angle;
use crate::sensors::{SensorLayout, SensorProfile};
use crate::world::Observation;
use serde_json::Value;
use socnav_sim::Vec2;
use std::borrow::Cow;
use std::f64::consts::{PI, TAU};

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

/// `sensor_msgs/LaserScan`, the fields the bridge reads.
#[derive(Clone, Debug, PartialEq)]
pub struct LaserScan {
    /// Angle of the first beam, radians (0: straight ahead, positive: left).
    pub angle_min: f64,
    /// Angle between beams, radians.
    pub angle_increment: f64,
    /// Returns below this are out of range (default 0 when absent).
    pub range_min: f64,
    /// Returns above this are out of range.
    pub range_max: f64,
    /// One return per beam, metres, with REP 117's NaN and infinities (`null`: NaN).
    pub ranges: Vec<f64>,
}

/// Replaces the bare tokens `NaN`, `Infinity` and `-Infinity` outside JSON strings (what
/// Python's `json.dumps` writes for non-finite floats) by strings, so the line parses.
fn quote_non_finite(line: &str) -> Cow<'_, str> {
    if !line.contains("NaN") && !line.contains("Infinity") {
        return Cow::Borrowed(line);
    }
    let mut out = String::with_capacity(line.len() + 16);
    let (mut in_string, mut escaped) = (false, false);
    let mut rest = line;
    while let Some(c) = rest.chars().next() {
        if in_string {
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_string = false;
            }
        } else if c == '"' {
            in_string = true;
        } else if let Some(tok) = ["-Infinity", "Infinity", "NaN"]
            .into_iter()
            .find(|t| rest.starts_with(t))
        {
            out.push('"');
            out.push_str(tok);
            out.push('"');
            rest = &rest[tok.len()..];
            continue;
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    Cow::Owned(out)
}

/// The value at `path` below `v` (`"msg"` names the root in errors).
fn at<'a>(v: &'a Value, path: &[&str]) -> Result<&'a Value, String> {
    let mut cur = v;
    for (k, key) in path.iter().enumerate() {
        cur = match cur {
            Value::Object(o) => o
                .get(*key)
                .ok_or_else(|| format!("`msg.{}` missing", path[..=k].join(".")))?,
            other => {
                return Err(format!(
                    "`msg.{}`: expected an object, found {}",
                    path[..k].join("."),
                    kind(other)
                ));
            }
        };
    }
    Ok(cur)
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// A number as rosbridge may write it: a JSON number, `null` (NaN), or one of the strings
/// of non-finite values; `name` names it in the error.
fn number(v: &Value, name: &str) -> Result<f64, String> {
    match v {
        Value::Number(n) => n
            .as_f64()
            .ok_or_else(|| format!("`{name}` = {n}: not a number")),
        Value::Null => Ok(f64::NAN),
        Value::String(s) => match s.as_str() {
            "NaN" | "nan" | "-nan" | "-NaN" => Ok(f64::NAN),
            "Infinity" | "+Infinity" | "inf" | "+inf" | "Inf" | "infinity" => Ok(f64::INFINITY),
            "-Infinity" | "-inf" | "-Inf" | "-infinity" => Ok(f64::NEG_INFINITY),
            _ => Err(format!("`{name}` = {s:?}: expected a number")),
        },
        other => Err(format!(
            "`{name}`: expected a number, found {}",
            kind(other)
        )),
    }
}

/// The number at `path` of `msg`.
fn number_at(msg: &Value, path: &[&str]) -> Result<f64, String> {
    number(at(msg, path)?, &format!("msg.{}", path.join(".")))
}

/// A planar pose (position, yaw) from a `geometry_msgs/Pose` at `path` of `msg`, checked:
/// finite position within [`MAX_POSITION`], finite quaternion of non-zero norm (any scale:
/// the yaw formula does not need a unit quaternion).
fn planar_pose<'p>(msg: &Value, path: &[&'p str]) -> Result<(Vec2, f64), String> {
    let sub = |tail: &[&'p str]| -> Vec<&'p str> { [path, tail].concat() };
    let x = number_at(msg, &sub(&["position", "x"]))?;
    let y = number_at(msg, &sub(&["position", "y"]))?;
    let name = format!("msg.{}.position", path.join("."));
    if !(x.is_finite() && y.is_finite() && x.abs() <= MAX_POSITION && y.abs() <= MAX_POSITION) {
        return Err(format!(
            "`{name}` = ({x:?}, {y:?}): allowed finite coordinates within +-{MAX_POSITION} m"
        ));
    }
    let q = |c: &'p str| -> Result<f64, String> {
        match at(msg, &sub(&["orientation", c])) {
            Ok(v) => number(v, &format!("msg.{}.orientation.{c}", path.join("."))),
            // ROS always writes all four; a hand-written goal may leave out the zeros.
            Err(e) if e.ends_with("missing") && at(msg, &sub(&["orientation"])).is_ok() => {
                Ok(if c == "w" { 1.0 } else { 0.0 })
            }
            Err(e) => Err(e),
        }
    };
    let (qx, qy, qz, qw) = (q("x")?, q("y")?, q("z")?, q("w")?);
    let norm2 = qx * qx + qy * qy + qz * qz + qw * qw;
    if !(norm2.is_finite() && norm2 > 1e-12) {
        return Err(format!(
            "`msg.{}.orientation` = ({qx:?}, {qy:?}, {qz:?}, {qw:?}): allowed a finite quaternion of non-zero norm",
            path.join(".")
        ));
    }
    let yaw = (2.0 * (qw * qz + qx * qy)).atan2(qw * qw + qx * qx - qy * qy - qz * qz);
    Ok((Vec2::new(x, y), yaw))
}

impl LaserScan {
    /// The fields of a `LaserScan` message (`msg` of the publication); the error names the
    /// field that is missing or of the wrong type.
    pub fn from_msg(msg: &Value) -> Result<Self, String> {
        let range_min = match at(msg, &["range_min"]) {
            Ok(v) => number(v, "msg.range_min")?,
            Err(_) => 0.0,
        };
        let ranges = match at(msg, &["ranges"])? {
            Value::Array(a) => {
                if a.len() > MAX_BEAMS {
                    return Err(format!(
                        "`msg.ranges`: {} beams, allowed at most {MAX_BEAMS}",
                        a.len()
                    ));
                }
                a.iter()
                    .enumerate()
                    .map(|(i, v)| number(v, &format!("msg.ranges[{i}]")))
                    .collect::<Result<Vec<f64>, String>>()?
            }
            other => {
                return Err(format!(
                    "`msg.ranges`: expected an array, found {}",
                    kind(other)
                ));
            }
        };
        Ok(Self {
            angle_min: number_at(msg, &["angle_min"])?,
            angle_increment: number_at(msg, &["angle_increment"])?,
            range_min,
            range_max: number_at(msg, &["range_max"])?,
            ranges,
        })
    }

    /// Checks the angles and limits against the module's bounds.
    pub fn check(&self) -> Result<(), String> {
        let (a, inc) = (self.angle_min, self.angle_increment);
        if !(a.is_finite() && a.abs() <= MAX_SCAN_ANGLE) {
            return Err(format!(
                "angle_min {a:?}: allowed a finite angle within +-{MAX_SCAN_ANGLE:.4} rad (4 pi)"
            ));
        }
        if !(inc.is_finite() && (MIN_ANGLE_INCREMENT..=TAU).contains(&inc)) {
            return Err(format!(
                "angle_increment {inc:?}: allowed [{MIN_ANGLE_INCREMENT}, {TAU:.4}] rad (a counter-clockwise scan; 0, negative or tinier increments are refused)"
            ));
        }
        let n = self.ranges.len();
        if n == 0 {
            return Err("no beams (`ranges` is empty): no usable reading".into());
        }
        if n > MAX_BEAMS {
            return Err(format!("{n} beams: allowed at most {MAX_BEAMS}"));
        }
        let span = (n - 1) as f64 * inc;
        if span > TAU + inc + 1e-9 {
            return Err(format!(
                "{n} beams of {inc:?} rad span {span:.3} rad: allowed at most one turn (2 pi) plus one increment"
            ));
        }
        let (lo, hi) = (self.range_min, self.range_max);
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo < hi && hi <= MAX_RANGE) {
            return Err(format!(
                "range_min {lo:?} / range_max {hi:?}: allowed 0 <= range_min < range_max <= {MAX_RANGE} m"
            ));
        }
        Ok(())
    }

    /// A beam's return under REP 117 (see the module docs): `Some(distance)` (0 for -inf,
    /// +inf for nothing within range) or `None` for no usable return.
    fn usable(&self, r: f64) -> Option<f64> {
        if r == f64::INFINITY {
            Some(f64::INFINITY)
        } else if r == f64::NEG_INFINITY {
            Some(0.0)
        } else if r.is_finite() && r >= self.range_min && r <= self.range_max {
            Some(r)
        } else {
            None
        }
    }
}

/// The bridge's state between messages.
#[derive(Clone, Debug)]
pub struct Bridge {
    config: BridgeConfig,
    pose: Option<(Vec2, f64)>,
    /// Sensor frames since the last odometry message.
    frames_on_pose: u32,
    goal: Option<Vec2>,
    ranges: Vec<Option<f64>>,
    /// Reports of each `Range` topic since the frame began.
    reports: Vec<u32>,
}

/// The reading of one `Range` message in metres (with a profile: on the layout's scale),
/// REP 117 as for scans; `Err` says why it is unusable.
fn range_reading(msg: &Value, profile: Option<SensorProfile>, scale: f64) -> Result<f64, String> {
    let r = number_at(msg, &["range"])?;
    if let Some(p) = profile {
        return match r {
            r if r == f64::INFINITY => Ok(f64::INFINITY),
            r if r == f64::NEG_INFINITY => Ok(0.0),
            r if r.is_finite() && r >= 0.0 => Ok(p.to_normalised(r) * scale),
            r => Err(format!(
                "`msg.range` = {r:?}: no usable reading (raw sonar units are in [0, {}])",
                p.raw_max
            )),
        };
    }
    let bound = |name: &str, default: f64| -> Result<f64, String> {
        match at(msg, &[name]) {
            Ok(v) => number(v, &format!("msg.{name}")),
            Err(_) => Ok(default),
        }
    };
    let lo = bound("min_range", 0.0)?;
    let hi = bound("max_range", MAX_RANGE)?;
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && lo <= hi && hi <= MAX_RANGE) {
        return Err(format!(
            "min_range {lo:?} / max_range {hi:?}: allowed 0 <= min_range <= max_range <= {MAX_RANGE} m"
        ));
    }
    match r {
        r if r == f64::INFINITY => Ok(f64::INFINITY),
        r if r == f64::NEG_INFINITY => Ok(0.0),
        r if r.is_finite() && r >= lo && r <= hi => Ok(r),
        r => Err(format!(
            "`msg.range` = {r:?}: no usable reading (NaN, null or outside [{lo}, {hi}] m)"
        )),
    }
}

impl Bridge {
    /// A bridge with no pose yet and `goal` (None: wait for the goal topic). Refuses range
    /// topics that are not one per layout sensor, an invalid layout, a negative or
    /// non-finite sensor offset, and a fixed goal that is not finite within
    /// [`MAX_POSITION`].
    pub fn new(config: BridgeConfig, goal: Option<Vec2>) -> Result<Self, BridgeError> {
        let n = config.range_topics.len();
        let sensors = config.layout.angles.len();
        config
            .layout
            .validate()
            .map_err(|problem| BridgeError::Config {
                field: "layout",
                problem,
            })?;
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
        if let Some(g) = goal
            && !(g.is_finite() && g.x.abs() <= MAX_POSITION && g.y.abs() <= MAX_POSITION)
        {
            return Err(BridgeError::Config {
                field: "goal",
                problem: format!(
                    "({:?}, {:?}): allowed finite coordinates within +-{MAX_POSITION} m",
                    g.x, g.y
                ),
            });
        }
        Ok(Self {
            config,
            pose: None,
            frames_on_pose: 0,
            goal,
            ranges: vec![None; n],
            reports: vec![0; n],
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

    /// Goal distance (from the centre), heading error and goal distance from the sensors
    /// of a completed sensor frame: the pose must be known and fresh, and the goal known.
    /// Counts the frame against the pose.
    fn goal_frame(&mut self) -> Result<(f64, f64, f64), BridgeError> {
        let not_ready = |problem: String| BridgeError::NotReady { problem };
        let Some((p, heading)) = self.pose else {
            return Err(not_ready(format!(
                "no odometry on {} yet (or the last one was unusable)",
                self.config.odom_topic
            )));
        };
        let Some(goal) = self.goal else {
            return Err(not_ready(format!(
                "no goal yet (or the last one was unusable): publish one on {} or give --goal",
                self.config.goal_topic
            )));
        };
        self.frames_on_pose += 1;
        if self.frames_on_pose > STALE_POSE_FRAMES {
            return Err(not_ready(format!(
                "odometry on {} is stale: no message over the last {} sensor frames",
                self.config.odom_topic, STALE_POSE_FRAMES
            )));
        }
        let (d, err) = goal_terms(p, heading, goal);
        Ok((d, err, (d - self.config.sensor_offset).max(0.0)))
    }

    /// Takes one rosbridge JSON line (a `&str`); see [`Bridge::handle_bytes`]. `Ok(None)`
    /// is [`BridgeReply::Quiet`], `Err` is [`BridgeReply::Stop`] with its reason.
    pub fn handle(&mut self, line: &str) -> Result<Option<Observation>, BridgeError> {
        match self.handle_bytes(line.as_bytes()) {
            BridgeReply::Quiet => Ok(None),
            BridgeReply::Drive(o) => Ok(Some(o)),
            BridgeReply::Stop(e) => Err(e),
        }
    }

    /// Takes one input line (any bytes; a trailing newline is ignored) and answers what
    /// to publish under the module's safety rule: `Drive` when the line completes a usable
    /// sensor frame with a fresh pose and a goal, `Stop` (zero velocity, with the reason)
    /// for any line that cannot be used, `Quiet` otherwise. A bad odometry or goal message
    /// also forgets the pose or goal, so no later frame drives on it. Other operations
    /// (e.g. status) and topics are ignored.
    pub fn handle_bytes(&mut self, line: &[u8]) -> BridgeReply {
        match self.reply(line) {
            Ok(Some(o)) => BridgeReply::Drive(o),
            Ok(None) => BridgeReply::Quiet,
            Err(e) => BridgeReply::Stop(e),
        }
    }

    fn reply(&mut self, line: &[u8]) -> Result<Option<Observation>, BridgeError> {
        if line.len() > MAX_LINE_BYTES {
            return Err(BridgeError::Encoding {
                problem: format!(
                    "{} bytes, allowed at most {MAX_LINE_BYTES}: skipped",
                    line.len()
                ),
            });
        }
        let text = std::str::from_utf8(line).map_err(|e| BridgeError::Encoding {
            problem: format!("not UTF-8 ({e}): skipped"),
        })?;
        let text = text.trim();
        if text.is_empty() {
            return Ok(None);
        }
        let line_err = |message: String| BridgeError::Message {
            what: "line".into(),
            message,
        };
        let env: Value =
            serde_json::from_str(&quote_non_finite(text)).map_err(|e| line_err(e.to_string()))?;
        let Value::Object(env) = env else {
            return Err(line_err(format!(
                "expected a JSON object, found {}",
                kind(&env)
            )));
        };
        match env.get("op") {
            Some(Value::String(op)) if op == "publish" => {}
            Some(Value::String(_)) => return Ok(None),
            _ => {
                return Err(line_err(
                    "no `op` string (not a rosbridge operation)".into(),
                ));
            }
        }
        let Some(Value::String(topic)) = env.get("topic") else {
            return Err(line_err("a publication without a `topic` string".into()));
        };
        let c = &self.config;
        let ours = *topic == c.odom_topic
            || *topic == c.goal_topic
            || (c.range_topics.is_empty() && *topic == c.scan_topic)
            || c.range_topics.contains(topic);
        if !ours {
            return Ok(None);
        }
        let Some(msg) = env.get("msg") else {
            return Err(BridgeError::Message {
                what: topic.clone(),
                message: "a publication without `msg`".into(),
            });
        };
        let topic = topic.clone();
        if topic == self.config.odom_topic {
            // nav_msgs/Odometry: the pose is `pose.pose` (a PoseWithCovariance).
            return match planar_pose(msg, &["pose", "pose"]) {
                Ok(p) => {
                    self.pose = Some(p);
                    self.frames_on_pose = 0;
                    Ok(None)
                }
                Err(problem) => {
                    self.pose = None;
                    Err(BridgeError::Pose { topic, problem })
                }
            };
        }
        if topic == self.config.goal_topic {
            // geometry_msgs/PoseStamped: the pose is `pose` (header alongside).
            return match planar_pose(msg, &["pose"]) {
                Ok((g, _)) => {
                    self.goal = Some(g);
                    Ok(None)
                }
                Err(problem) => {
                    self.goal = None;
                    Err(BridgeError::Pose { topic, problem })
                }
            };
        }
        if self.config.range_topics.is_empty() {
            let scan_err = |problem: String| BridgeError::Scan {
                topic: topic.clone(),
                problem,
            };
            let scan = LaserScan::from_msg(msg).map_err(scan_err)?;
            scan.check().map_err(scan_err)?;
            let (d, err, from_rim) = self.goal_frame()?;
            let readings = scan_readings(&scan, &self.config, from_rim, err).map_err(scan_err)?;
            return Ok(Some(Observation {
                goal_distance: d,
                heading_error: err,
                readings,
            }));
        }
        let i = self
            .config
            .range_topics
            .iter()
            .position(|t| *t == topic)
            .unwrap_or_default();
        let metres = match range_reading(msg, self.config.profile, self.config.layout.range) {
            Ok(m) => m,
            Err(problem) => {
                self.reset_ranges();
                return Err(BridgeError::Range { topic, problem });
            }
        };
        self.ranges[i] = Some(metres - self.config.sensor_offset);
        self.reports[i] += 1;
        if self.reports[i] >= RANGE_MISSING_LIMIT && self.ranges.iter().any(Option::is_none) {
            let silent: Vec<&str> = self
                .config
                .range_topics
                .iter()
                .zip(&self.ranges)
                .filter(|(_, r)| r.is_none())
                .map(|(t, _)| t.as_str())
                .collect();
            let problem = format!(
                "no reading from {} while {topic} reported {} times",
                silent.join(", "),
                self.reports[i]
            );
            self.reset_ranges();
            return Err(BridgeError::Range { topic, problem });
        }
        if self.ranges.iter().any(Option::is_none) {
            return Ok(None);
        }
        let ranges = std::mem::take(&mut self.ranges);
        self.reset_ranges();
        let (d, err, from_rim) = self.goal_frame()?;
        let layout = &self.config.layout;
        let readings = layout
            .angles
            .iter()
            .zip(ranges)
            .map(|(a, r)| layout.reading(r.unwrap_or(0.0), from_rim, wrap_angle(err - a)))
            .collect();
        Ok(Some(Observation {
            goal_distance: d,
            heading_error: err,
            readings,
        }))
    }

    fn reset_ranges(&mut self) {
        let n = self.config.range_topics.len();
        self.ranges = vec![None; n];
        self.reports = vec![0; n];
    }
}

/// Goal distance and heading error (goal direction minus heading) of a pose.
pub fn goal_terms(position: Vec2, heading: f64, goal: Vec2) -> (f64, f64) {
    let to = goal - position;
    (to.norm(), wrap_angle(to.y.atan2(to.x) - heading))
}

/// The layout's readings from a scan (see the module docs); `goal_distance` is measured
/// from the sensors (the robot's centre distance less the sensor offset). `Err` says why
/// the scan cannot be used: it fails [`LaserScan::check`], or a sensor has no usable return.
pub fn scan_readings(
    scan: &LaserScan,
    config: &BridgeConfig,
    goal_distance: f64,
    heading_error: f64,
) -> Result<Vec<f64>, String> {
    scan.check()?;
    let layout = &config.layout;
    // (angle, hit from the sensors or None for no usable return)
    let beams: Vec<(f64, Option<f64>)> = scan
        .ranges
        .iter()
        .enumerate()
        .map(|(i, &r)| {
            let a = wrap_angle(scan.angle_min + i as f64 * scan.angle_increment);
            (
                a,
                scan.usable(r).map(|r| (r - config.sensor_offset).max(0.0)),
            )
        })
        .collect();
    if beams.iter().all(|(_, h)| h.is_none()) {
        return Err(format!(
            "no usable return among {} beams (all NaN / null or outside [range_min {}, range_max {}]): no usable reading",
            beams.len(),
            scan.range_min,
            scan.range_max
        ));
    }
    let half = layout.sweep / 2.0 + 1e-9;
    let deg = 180.0 / PI;
    layout
        .angles
        .iter()
        .enumerate()
        .map(|(k, &a)| {
            let read = |b: f64, hit: f64| layout.reading(hit, goal_distance, wrap_angle(heading_error - b));
            let mut in_sector = 0usize;
            let mut best: Option<f64> = None;
            for &(b, hit) in beams.iter().filter(|(b, _)| wrap_angle(b - a).abs() <= half) {
                in_sector += 1;
                if let Some(h) = hit {
                    let r = read(b, h);
                    best = Some(best.map_or(r, |x: f64| x.min(r)));
                }
            }
            if let Some(r) = best {
                return Ok(r);
            }
            if in_sector > 0 {
                return Err(format!(
                    "sensor {k} at {:.0} deg: none of its {in_sector} beams has a usable return (NaN / null or outside [range_min, range_max]): no usable reading",
                    a * deg
                ));
            }
            // No beam inside the sector (a sweep narrower than the beam spacing): the
            // nearest beam, when it is within one increment of the sector.
            let (b, hit) = beams
                .iter()
                .copied()
                .min_by(|x, y| wrap_angle(x.0 - a).abs().total_cmp(&wrap_angle(y.0 - a).abs()))
                .unwrap_or((0.0, None));
            if wrap_angle(b - a).abs() > half + scan.angle_increment {
                return Err(format!(
                    "sensor {k} at {:.0} deg: the scan does not cover it (nearest beam at {:.0} deg): no usable reading",
                    a * deg,
                    b * deg
                ));
            }
            match hit {
                Some(h) => Ok(read(b, h)),
                None => Err(format!(
                    "sensor {k} at {:.0} deg: its nearest beam has no usable return: no usable reading",
                    a * deg
                )),
            }
        })
        .collect()
}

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
        // +inf as Python's json.dumps writes it: nothing within range_max.
        let scan = r#"{"op":"publish","topic":"/scan","msg":{"angle_min":-1.0,"angle_increment":0.5,"range_max":5.0,"ranges":[1.0,2.0,Infinity,4.0,5.0]}}"#;
        // Before the pose and the goal: stop, saying what is missing.
        let e = b.handle(scan).unwrap_err().to_string();
        assert!(e.contains("no odometry on /odom"), "{e}");
        let odom = r#"{"op":"publish","topic":"/odom","msg":{"pose":{"pose":{"position":{"x":0,"y":0,"z":0},"orientation":{"x":0,"y":0,"z":0,"w":1}}}}}"#;
        b.handle(odom).unwrap();
        let e = b.handle(scan).unwrap_err().to_string();
        assert!(e.contains("no goal yet"), "{e}");
        b.handle(odom).unwrap();
        let goal = r#"{"op":"publish","topic":"/goal_pose","msg":{"header":{"frame_id":"odom"},"pose":{"position":{"x":0,"y":2},"orientation":{"w":1}}}}"#;
        b.handle(goal).unwrap();
        assert_eq!(b.goal(), Some(Vec2::new(0.0, 2.0)));
        // The goal is a PoseStamped (`msg.pose`), not an Odometry (`msg.pose.pose`): the
        // bad goal is forgotten and the robot stops.
        let e = b
            .handle(&odom.replace("/odom", "/goal_pose"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/goal_pose") && e.contains("msg.pose.position"),
            "{e}"
        );
        assert_eq!(b.goal(), None);
        b.handle(goal).unwrap();
        let o = b.handle(scan).unwrap().unwrap();
        assert!((o.goal_distance - 2.0).abs() < 1e-12);
        assert!((o.heading_error - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // front3 sweeps 45 degrees around +45, 0 and -45 degrees: the left sensor sees
        // the beams at 0.5 and 1 rad (4 and 5 m, clipped at 3), the middle one only the
        // +inf beam at 0 (nothing within range), the right one the beams at -1 and -0.5
        // (1, 2 m).
        assert_eq!(o.readings, vec![3.0, 3.0, 1.0]);
        // The same beam as null (rosbridge's NaN or inf): that sensor has no usable return.
        let e = b
            .handle(&scan.replace("Infinity", "null"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("sensor 1 at 0 deg") && e.contains("no usable"),
            "{e}"
        );
        let e = b.handle("not json").unwrap_err().to_string();
        assert!(e.contains("bridge message line"), "{e}");
        let bad = r#"{"op":"publish","topic":"/scan","msg":{"angle_min":0,"angle_increment":0,"range_max":5,"ranges":[1]}}"#;
        let e = b.handle(bad).unwrap_err().to_string();
        assert!(e.contains("angle_increment 0.0: allowed"), "{e}");
        assert_eq!(b.handle(r#"{"op":"status","level":"info"}"#), Ok(None));
        // One odometry message serves STALE_POSE_FRAMES frames; the next one stops.
        b.handle(odom).unwrap();
        for _ in 0..STALE_POSE_FRAMES {
            b.handle(scan).unwrap().unwrap();
        }
        let e = b.handle(scan).unwrap_err().to_string();
        assert!(e.contains("stale"), "{e}");
    }

    #[test]
    fn non_finite_tokens_are_quoted_outside_strings_only() {
        assert_eq!(
            quote_non_finite(r#"{"a":[NaN,-Infinity,Infinity],"s":"NaN \" Infinity"}"#),
            r#"{"a":["NaN","-Infinity","Infinity"],"s":"NaN \" Infinity"}"#
        );
        assert!(matches!(quote_non_finite("{}"), Cow::Borrowed(_)));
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
