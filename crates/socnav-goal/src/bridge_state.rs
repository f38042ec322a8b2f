//! The bridge's state between messages ([`Bridge`]): the last pose, the goal and the
//! `Range` readings of the frame being gathered; each input line updates it and answers a
//! [`BridgeReply`] under the safety rule of `crate::bridge`.

use crate::bridge_config::{
    BridgeConfig, BridgeError, BridgeReply, MAX_LINE_BYTES, MAX_POSITION, RANGE_MISSING_LIMIT,
    STALE_POSE_FRAMES,
};
use crate::bridge_json::{kind, planar_pose, quote_non_finite};
use crate::bridge_scan::{LaserScan, range_reading, scan_readings};
use crate::diff_drive::wrap_angle;
use crate::world::Observation;
use serde_json::Value;
use socnav_sim::Vec2;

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
