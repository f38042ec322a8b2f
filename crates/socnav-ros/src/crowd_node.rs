//! The crowd node's decisions, apart from DDS ([`CrowdCore`]): odometry gives the robot's
//! CrowdNav state (position, world-frame velocity, heading; radius and preferred speed
//! from the env config), the goal pose its goal, and each people frame
//! (`people_msgs/People` or HuNavSim's `hunav_msgs/Agents`) the observed humans; the
//! policy decides on that scene through `socnav_policy::ObservedActor` (humans keep their
//! velocity for the look-ahead) and the action goes out as a `Twist` in the robot's frame:
//! holonomic `(vx, vy)` rotated into it (`linear.x`, `linear.y`), unicycle `(v, r)` as
//! `linear.x = v`, `angular.z = r / time_step`.

use crate::config::NodeConfig;
use crate::msgs::{Odometry, PoseStamped, Twist};
use crate::msgs_people::{Agent, Agents, People};
use socnav_policy::{ObservedActor, ObservedScene, RobotPolicy};
use socnav_sim::{Action, EnvConfig, FullState, Kinematics, ObservableState};

/// Why the crowd node cannot start.
#[derive(Debug, thiserror::Error)]
pub enum CrowdNodeError {
    /// The env config cannot make worlds.
    #[error("env config: {0}")]
    Config(#[from] socnav_sim::ConfigError),
}

/// The robot's action as a `Twist` in its frame, for heading `theta` and step `dt`.
pub fn twist_of_action(action: Action, theta: f64, dt: f64) -> Twist {
    match action {
        Action::Holonomic { vx, vy } => {
            let (s, c) = theta.sin_cos();
            Twist::planar(c * vx + s * vy, -s * vx + c * vy, 0.0)
        }
        Action::Unicycle { v, r } => Twist::planar(v, 0.0, r / dt),
    }
}

/// The action a `Twist` in the robot's frame asks of a simulated robot of `kinematics`
/// heading `theta` with step `dt` (the inverse of [`twist_of_action`]).
pub fn action_of_twist(t: &Twist, theta: f64, kinematics: Kinematics, dt: f64) -> Action {
    let fin = |x: f64| if x.is_finite() { x } else { 0.0 };
    let (lx, ly, wz) = (fin(t.linear.x), fin(t.linear.y), fin(t.angular.z));
    match kinematics {
        Kinematics::Holonomic => {
            let (s, c) = theta.sin_cos();
            Action::Holonomic {
                vx: c * lx - s * ly,
                vy: s * lx + c * ly,
            }
        }
        Kinematics::Unicycle => Action::Unicycle { v: lx, r: wz * dt },
    }
}

/// The crowd node's state between inputs.
pub struct CrowdCore {
    actor: ObservedActor,
    env: EnvConfig,
    config: NodeConfig,
    robot: Option<FullState>,
    goal: Option<(f64, f64)>,
}

/// What an input asks of the robot (as [`crate::goal_node::Answer`], with a `Twist`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CrowdAnswer {
    /// The command (None: nothing to publish).
    pub command: Option<Twist>,
    /// A problem to report (the input was skipped; `command` is then a stop).
    pub report: Option<String>,
}

fn stop(why: String) -> CrowdAnswer {
    CrowdAnswer {
        command: Some(Twist::STOP),
        report: Some(why),
    }
}

impl CrowdCore {
    /// The node deciding with `policy` for robots and worlds of `env`.
    pub fn new(
        policy: Box<dyn RobotPolicy>,
        env: &EnvConfig,
        config: &NodeConfig,
    ) -> Result<Self, CrowdNodeError> {
        Ok(Self {
            actor: ObservedActor::new(policy, env, 0)?,
            env: env.clone(),
            config: config.clone(),
            robot: None,
            goal: None,
        })
    }

    /// The policy's name.
    pub fn name(&self) -> &str {
        self.actor.name()
    }

    /// The env config's time step, seconds.
    pub fn time_step(&self) -> f64 {
        self.env.env.time_step
    }

    fn frame_ok(&self, what: &str, topic: &str, frame: &str) -> Result<(), CrowdAnswer> {
        let want = &self.config.frames.odom;
        if frame == want {
            Ok(())
        } else {
            Err(stop(format!(
                "{what} on {topic} in frame {frame:?}, expected {want:?} (no tf here): skipped"
            )))
        }
    }

    /// Odometry: the robot's state (nothing to publish unless it is unusable).
    pub fn odom(&mut self, o: &Odometry) -> CrowdAnswer {
        if let Err(a) = self.frame_ok("odometry", &self.config.topics.odom, &o.header.frame_id) {
            self.robot = None;
            return a;
        }
        let p = &o.pose.pose;
        let theta = p.orientation.yaw();
        let (s, c) = theta.sin_cos();
        let (bx, by) = (o.twist.twist.linear.x, o.twist.twist.linear.y);
        let r = &self.env.robot;
        self.robot = Some(FullState {
            px: p.position.x,
            py: p.position.y,
            vx: c * bx - s * by,
            vy: s * bx + c * by,
            radius: r.radius,
            gx: 0.0,
            gy: 0.0,
            v_pref: r.v_pref,
            theta,
        });
        CrowdAnswer::default()
    }

    /// A goal pose.
    pub fn goal(&mut self, g: &PoseStamped) -> CrowdAnswer {
        if let Err(a) = self.frame_ok("goal", &self.config.topics.goal, &g.header.frame_id) {
            return a;
        }
        self.goal = Some((g.pose.position.x, g.pose.position.y));
        CrowdAnswer::default()
    }

    /// A `people_msgs/People` frame: decide.
    pub fn people(&mut self, p: &People) -> CrowdAnswer {
        if let Err(a) = self.frame_ok("people", &self.config.topics.people, &p.header.frame_id) {
            return a;
        }
        let radius = self.env.humans.radius;
        let humans = p
            .people
            .iter()
            .map(|h| ObservableState {
                px: h.position.x,
                py: h.position.y,
                vx: h.velocity.x,
                vy: h.velocity.y,
                radius,
            })
            .collect();
        self.decide(humans)
    }

    /// A `hunav_msgs/Agents` frame: decide on its people (robots are left out; an agent
    /// without a positive radius gets the env config's).
    pub fn agents(&mut self, a: &Agents) -> CrowdAnswer {
        let topic = &self.config.topics.human_states;
        if let Err(e) = self.frame_ok("agents", topic, &a.header.frame_id) {
            return e;
        }
        let default_radius = self.env.humans.radius;
        let humans = a
            .agents
            .iter()
            .filter(|h| h.r#type != Agent::ROBOT)
            .map(|h| ObservableState {
                px: h.position.position.x,
                py: h.position.position.y,
                vx: h.velocity.linear.x,
                vy: h.velocity.linear.y,
                radius: if h.radius > 0.0 {
                    f64::from(h.radius)
                } else {
                    default_radius
                },
            })
            .collect();
        self.decide(humans)
    }

    fn decide(&mut self, mut humans: Vec<ObservableState>) -> CrowdAnswer {
        let Some(mut robot) = self.robot else {
            return stop(format!(
                "not ready: no (usable) odometry on {} yet",
                self.config.topics.odom
            ));
        };
        let Some((gx, gy)) = self.goal else {
            return stop(format!(
                "not ready: no goal yet: publish one on {}",
                self.config.topics.goal
            ));
        };
        (robot.gx, robot.gy) = (gx, gy);
        if (gx - robot.px).hypot(gy - robot.py) <= self.config.crowd.tolerance {
            return CrowdAnswer {
                command: Some(Twist::STOP),
                report: None,
            };
        }
        let max = self.config.crowd.max_people;
        if humans.len() > max {
            let d = |h: &ObservableState| (h.px - robot.px).hypot(h.py - robot.py);
            humans.sort_by(|a, b| d(a).total_cmp(&d(b)));
            humans.truncate(max);
        }
        let scene = match ObservedScene::new(robot, humans) {
            Ok(s) => s,
            Err(e) => return stop(format!("scene: {e}: skipped")),
        };
        let action = self.actor.act(&scene).action;
        let t = twist_of_action(action, robot.theta, self.time_step());
        let finite = [t.linear.x, t.linear.y, t.angular.z]
            .iter()
            .all(|x| x.is_finite());
        if !finite {
            return stop(format!("the policy gave {action:?}"));
        }
        CrowdAnswer {
            command: Some(t),
            report: None,
        }
    }
}
