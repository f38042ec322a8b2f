//! socnav's simulated worlds as a robot's ROS messages ([`SimWorld`]): a goal-seeking
//! [`GoalSim`] (`socnav_goal::GoalWorld` on a map: odometry, goal, the bridge loopback's
//! 360-beam scan) and a crowd [`CrowdSim`] (`socnav_sim::CrowdEnv` on CrowdNav's test
//! cases: odometry, goal, the humans as `people_msgs/People` or `hunav_msgs/Agents`).
//! Each step publishes one frame and is driven by one `Twist`; both the DDS simulator
//! (`crate::sim_run`) and the in-process reference (`crate::inprocess`) use them, so the
//! two see the very same messages.

use crate::bridge_lines::scan_of_line;
use crate::crowd_node::action_of_twist;
use crate::msgs::{Header, Odometry, Pose, PoseStamped, Time, Twist};
use crate::msgs_people::{Agent, Agents, People, Person};
use crate::msgs_sensor::LaserScan;
use socnav_goal::bridge::loopback;
use socnav_goal::{Command, GoalMap, GoalWorld, episode_seed};
use socnav_sim::{CrowdEnv, EnvConfig, Phase, ResetOptions};
use std::sync::Arc;

/// The frame of one step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepFrame {
    /// The robot's odometry (`odom` -> `base_link`).
    pub odom: Odometry,
    /// The goal.
    pub goal: PoseStamped,
    /// The sensor frame: a scan (goal seeking) or people (crowd).
    pub sensor: Sensor,
}

/// A step's sensor frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Sensor {
    /// A `LaserScan`.
    Scan(LaserScan),
    /// `people_msgs/People`.
    People(People),
    /// `hunav_msgs/Agents`.
    Agents(Agents),
}

/// A simulated world driven one `Twist` per step.
pub trait SimWorld {
    /// Episodes in the run.
    fn episodes(&self) -> u64;
    /// The seed (goal: world seed; crowd: test case) of episode `k`.
    fn seed(&self, k: u64) -> u64;
    /// Starts episode `k`.
    fn begin(&mut self, k: u64);
    /// The current step's frame, stamped `stamp`.
    fn frame(&self, stamp: Time) -> StepFrame;
    /// Executes `cmd`; the outcome's name once the episode has ended.
    fn apply(&mut self, cmd: &Twist) -> Option<String>;
    /// Seconds per step.
    fn time_step(&self) -> f64;
}

fn odometry(stamp: Time, pose: Pose, twist: Twist) -> Odometry {
    let mut o = Odometry {
        header: Header::new(stamp, "odom"),
        child_frame_id: "base_link".into(),
        ..Odometry::default()
    };
    o.pose.pose = pose;
    o.twist.twist = twist;
    o
}

fn goal_pose(stamp: Time, x: f64, y: f64) -> PoseStamped {
    PoseStamped {
        header: Header::new(stamp, "odom"),
        pose: Pose::planar(x, y, 0.0),
    }
}

/// Goal seeking on a map: episode `k` is `GoalWorld::new(map, episode_seed(first, k))`,
/// as `socnav goal eval` and the bridge loopback count them.
pub struct GoalSim {
    map: Arc<GoalMap>,
    first_seed: u64,
    episodes: u64,
    world: GoalWorld,
    last: Command,
    range_max: f64,
}

impl GoalSim {
    /// `episodes` episodes of `map` from `first_seed`.
    pub fn new(map: Arc<GoalMap>, first_seed: u64, episodes: u64) -> Self {
        let world = GoalWorld::new(Arc::clone(&map), first_seed);
        // Beyond the map's diagonal nothing is out of range (as the loopback).
        let range_max = socnav_goal::distance_scale(&map) + 1.0;
        Self {
            map,
            first_seed,
            episodes,
            world,
            last: Command::default(),
            range_max,
        }
    }
}

impl SimWorld for GoalSim {
    fn episodes(&self) -> u64 {
        self.episodes
    }
    fn seed(&self, k: u64) -> u64 {
        episode_seed(self.first_seed, k)
    }
    fn begin(&mut self, k: u64) {
        self.world = GoalWorld::new(Arc::clone(&self.map), self.seed(k));
        self.last = Command::default();
    }
    fn frame(&self, stamp: Time) -> StepFrame {
        let w = &self.world;
        let p = w.pose;
        let line = loopback::scan_line(w, "/scan", 360, self.range_max);
        let scan = scan_of_line(&line, "base_link", stamp).unwrap_or_default();
        StepFrame {
            odom: odometry(
                stamp,
                Pose::planar(p.position.x, p.position.y, p.heading),
                Twist::planar(self.last.v, 0.0, self.last.omega),
            ),
            goal: goal_pose(stamp, w.goal.x, w.goal.y),
            sensor: Sensor::Scan(scan),
        }
    }
    fn apply(&mut self, cmd: &Twist) -> Option<String> {
        let c = Command {
            v: cmd.linear.x,
            omega: cmd.angular.z,
        };
        self.last = self.world.step(c).command;
        let o = self.world.outcome;
        o.is_terminal().then(|| o.name().to_string())
    }
    fn time_step(&self) -> f64 {
        self.map.robot.time_step
    }
}

/// CrowdNav's test cases: episode `k` is test case `first_case + k`.
pub struct CrowdSim {
    env: CrowdEnv,
    first_case: u64,
    episodes: u64,
    hunav: bool,
}

impl CrowdSim {
    /// `episodes` test cases of `config` from `first_case`; people as HuNavSim agents
    /// when `hunav`.
    pub fn new(
        config: EnvConfig,
        first_case: u64,
        episodes: u64,
        hunav: bool,
    ) -> Result<Self, socnav_sim::ConfigError> {
        Ok(Self {
            env: CrowdEnv::new(config)?,
            first_case,
            episodes,
            hunav,
        })
    }
}

impl SimWorld for CrowdSim {
    fn episodes(&self) -> u64 {
        self.episodes
    }
    fn seed(&self, k: u64) -> u64 {
        self.first_case + k
    }
    fn begin(&mut self, k: u64) {
        let case = self.seed(k);
        // Test cases exist for every case index the caller checked (see `sim_run`).
        let _ = self.env.reset(ResetOptions {
            phase: Phase::Test,
            case: Some(case),
            multiagent: true,
        });
    }
    fn frame(&self, stamp: Time) -> StepFrame {
        let w = self.env.world();
        let r = w.robot();
        let (s, c) = r.theta.sin_cos();
        let body = Twist::planar(c * r.vx + s * r.vy, -s * r.vx + c * r.vy, 0.0);
        let header = Header::new(stamp, "odom");
        let sensor = if self.hunav {
            let agents = w
                .human_observations()
                .enumerate()
                .map(|(i, h)| Agent {
                    id: i as i32,
                    r#type: Agent::PERSON,
                    name: format!("human{i}"),
                    group_id: -1,
                    position: Pose::planar(h.px, h.py, h.vy.atan2(h.vx)),
                    yaw: h.vy.atan2(h.vx) as f32,
                    velocity: Twist::planar(h.vx, h.vy, 0.0),
                    radius: h.radius as f32,
                    linear_vel: h.vx.hypot(h.vy) as f32,
                    ..Agent::default()
                })
                .collect();
            Sensor::Agents(Agents { header, agents })
        } else {
            let people = w
                .human_observations()
                .enumerate()
                .map(|(i, h)| Person {
                    name: format!("human{i}"),
                    position: crate::msgs::Point {
                        x: h.px,
                        y: h.py,
                        z: 0.0,
                    },
                    velocity: crate::msgs::Point {
                        x: h.vx,
                        y: h.vy,
                        z: 0.0,
                    },
                    reliability: 1.0,
                    ..Person::default()
                })
                .collect();
            Sensor::People(People { header, people })
        };
        StepFrame {
            odom: odometry(stamp, Pose::planar(r.px, r.py, r.theta), body),
            goal: goal_pose(stamp, r.gx, r.gy),
            sensor,
        }
    }
    fn apply(&mut self, cmd: &Twist) -> Option<String> {
        let w = self.env.world();
        let theta = w.robot().theta;
        let config = self.env.config();
        let (kin, dt) = (config.robot.kinematics, config.env.time_step);
        let action = action_of_twist(cmd, theta, kin, dt);
        let t = self.env.world_mut().step(action);
        t.outcome
            .is_terminal()
            .then(|| crowd_outcome_name(&t.outcome).to_string())
    }
    fn time_step(&self) -> f64 {
        self.env.config().env.time_step
    }
}

/// `success`, `collision` or `timeout`.
pub fn crowd_outcome_name(o: &socnav_sim::Outcome) -> &'static str {
    match o {
        socnav_sim::Outcome::ReachGoal => "success",
        socnav_sim::Outcome::Collision { .. } => "collision",
        socnav_sim::Outcome::Timeout => "timeout",
        _ => "running",
    }
}
