//! The goal-seeking node's decisions, apart from DDS ([`GoalCore`]): each typed input
//! (odometry, goal, scan or one `Range`) is checked for its frame, handed to
//! `socnav_goal`'s [`Bridges`] as the rosbridge line it would have been, and a completed
//! sensor frame is answered with the controller's command, exactly as `socnav goal
//! bridge` answers it (`socnav_goal::run_bridge`): a new goal restarts the
//! controller, the goal tolerance stops the robot, a non-finite command is replaced by a
//! stop, and every input that cannot be used stops the robot with its reason.

use crate::bridge_lines::{goal_line, odometry_line, range_line, scan_line};
use crate::config::NodeConfig;
use crate::msgs::{Odometry, PoseStamped};
use crate::msgs_perception::{LaserScan, Range};
use socnav_goal::{BridgeDriver, BridgeError, Bridges, Command, DriverError, DriverSettings};
use socnav_goal::{GoalMap, SensingController};
use socnav_sim::Vec2;

/// Why the goal node cannot start.
#[derive(Debug, thiserror::Error)]
pub enum GoalNodeError {
    /// A `[goal]` or topic setting the controller cannot drive with.
    #[error("node.toml [goal]/[topics]: {0}")]
    Driver(#[from] DriverError),
    /// The bridges could not be set up.
    #[error(transparent)]
    Bridge(#[from] BridgeError),
}

/// One input of the goal node.
#[derive(Clone, Copy, Debug)]
pub enum GoalInput<'a> {
    /// `nav_msgs/Odometry`.
    Odom(&'a Odometry),
    /// A goal `geometry_msgs/PoseStamped`.
    Goal(&'a PoseStamped),
    /// A `sensor_msgs/LaserScan`.
    Scan(&'a LaserScan),
    /// The `Range` of layout sensor `i`.
    Range(usize, &'a Range),
}

/// What an input asks of the robot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Answer {
    /// The command to publish (None: nothing).
    pub command: Option<Command>,
    /// A problem to report (the input was skipped; `command` is then a stop).
    pub report: Option<String>,
}

const STOP: Command = Command { v: 0.0, omega: 0.0 };

/// The goal-seeking node's state between inputs.
pub struct GoalCore {
    driver: BridgeDriver,
    bridges: Bridges,
    goal: Option<Vec2>,
    config: NodeConfig,
    last_stop: Option<String>,
}

impl GoalCore {
    /// The node driving `controller` with `config`'s topics and `[goal]` settings; with
    /// `map`, the simulated robot of that map instead (its limits, sensors on its rim),
    /// as `socnav goal bridge --loopback` drives it.
    pub fn new(
        controller: Box<dyn SensingController>,
        config: &NodeConfig,
        map: Option<&GoalMap>,
    ) -> Result<Self, GoalNodeError> {
        let g = &config.goal;
        let t = &config.topics;
        let settings = DriverSettings {
            goal: g.goal.map(|[x, y]| (x, y)),
            goal_tolerance: g.tolerance,
            scan_topic: t.scan.clone(),
            range_topics: t.ranges.clone(),
            odom_topic: t.odom.clone(),
            goal_topic: t.goal.clone(),
            cmd_topic: t.cmd_vel.clone(),
            sensor_offset: g.sensor_offset,
            profile: config.profile(),
            v_max: g.v_max,
            omega_max: g.omega_max,
        };
        let mut driver = BridgeDriver::new(controller, &settings)?;
        if let Some(m) = map {
            driver.for_map(m);
        }
        let bridges = Bridges::new(&driver, driver.goal)?;
        driver.controller.start();
        Ok(Self {
            goal: bridges.goal(),
            driver,
            bridges,
            config: config.clone(),
            last_stop: None,
        })
    }

    /// The goal driven to.
    pub fn goal(&self) -> Option<Vec2> {
        self.goal
    }

    /// Forgets the previous frame (a new episode without a new goal).
    pub fn restart(&mut self) {
        self.driver.controller.start();
    }

    /// A stop for `why`, reported once while the reason repeats.
    pub fn stop(&mut self, why: String) -> Answer {
        let report = (self.last_stop.as_deref() != Some(why.as_str())).then(|| why.clone());
        self.last_stop = Some(why);
        Answer {
            command: Some(STOP),
            report,
        }
    }

    /// Handles one input.
    pub fn handle(&mut self, input: GoalInput<'_>) -> Answer {
        let f = self.config.frames.clone();
        let t = self.config.topics.clone();
        let frame_err = |what: &str, topic: &str, got: &str, want: &str| {
            format!("{what} on {topic} in frame {got:?}, expected {want:?} (no tf here): skipped")
        };
        let line = match input {
            GoalInput::Odom(o) if o.header.frame_id != f.odom => {
                let why = frame_err("odometry", &t.odom, &o.header.frame_id, &f.odom);
                return self.stop(why);
            }
            GoalInput::Goal(g) if g.header.frame_id != f.odom => {
                let why = frame_err("goal", &t.goal, &g.header.frame_id, &f.odom);
                return self.stop(why);
            }
            GoalInput::Scan(s) if s.header.frame_id != f.scan => {
                let why = frame_err("scan", &t.scan, &s.header.frame_id, &f.scan);
                return self.stop(why);
            }
            GoalInput::Odom(o) => odometry_line(&t.odom, o),
            GoalInput::Goal(g) => goal_line(&t.goal, g),
            GoalInput::Scan(s) => scan_line(&t.scan, s),
            GoalInput::Range(i, r) => match t.ranges.get(i) {
                Some(topic) => range_line(topic, r),
                None => return self.stop(format!("range sensor {i}: no such topic")),
            },
        };
        let handled = self.bridges.handle(line.as_bytes());
        if self.bridges.goal() != self.goal {
            // A new goal starts a new run, as in `socnav goal bridge`.
            self.goal = self.bridges.goal();
            self.driver.controller.start();
        }
        match handled {
            Ok(None) => Answer::default(),
            Ok(Some(obs)) => {
                self.last_stop = None;
                let c = if obs[0].goal_distance <= self.driver.tolerance {
                    STOP
                } else {
                    self.driver
                        .controller
                        .act_observed(&obs, self.driver.limits)
                };
                if c.v.is_finite() && c.omega.is_finite() {
                    Answer {
                        command: Some(c),
                        report: None,
                    }
                } else {
                    self.stop(format!("the controller gave {c:?}"))
                }
            }
            Err(e) => self.stop(e.to_string()),
        }
    }
}
