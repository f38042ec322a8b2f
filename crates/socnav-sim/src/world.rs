//! The world and its step: CrowdNav's `CrowdSim.step`, as a deterministic, infallible
//! transition with a separate look-ahead.
//!
//! A step has two halves. [`World::plan`] computes every human's velocity from the current
//! state (once per step: it is the expensive part). [`World::lookahead`] then scores any
//! candidate robot action against that plan without changing anything (CrowdNav's
//! `step(action, update=False)`), and [`World::apply`] commits one with the plan. Both produce the same
//! [`Transition`] (scalar reward, reward vector, outcome), so a one-step look-ahead over 81
//! actions costs one crowd solve, not 82.

use crate::agent::{Action, FullState, ObservableState};
use crate::config::{EnvConfig, Kinematics, OrcaSection, RewardSection};
use crate::crowd::{CrowdSolver, Human};
use crate::geometry::{Vec2, point_to_segment_dist, segment_polygon_dist};
use crate::obstacles::Obstacles;
use crate::outcome::{Collider, Outcome};
use crate::reward::{RewardVector, StepFacts};
use std::f64::consts::{PI, TAU};
use std::sync::Arc;

/// The constants of a world, taken from a validated [`EnvConfig`].
#[derive(Clone, Debug, PartialEq)]
pub struct WorldParams {
    /// Seconds per step.
    pub time_step: f64,
    /// Time limit, seconds (timeout once `time >= time_limit - 1`).
    pub time_limit: f64,
    /// Scalar reward constants.
    pub reward: RewardSection,
    /// Whether humans see and avoid the robot.
    pub robot_visible: bool,
    /// Robot kinematics.
    pub kinematics: Kinematics,
    /// Largest heading change of a unicycle robot per step, radians.
    pub max_rotation: f64,
    /// ORCA parameters.
    pub orca: OrcaSection,
}

impl WorldParams {
    /// The parameters of a validated configuration.
    pub fn from_config(c: &EnvConfig) -> Self {
        Self {
            time_step: c.env.time_step,
            time_limit: c.env.time_limit,
            reward: c.reward.clone(),
            robot_visible: c.robot.visible,
            kinematics: c.robot.kinematics,
            max_rotation: c.robot.max_rotation,
            orca: c.orca.clone(),
        }
    }
}

/// The humans' velocities for the coming step and the states they lead to.
#[derive(Clone, Debug, Default)]
pub struct HumanPlan {
    /// Velocity of each human during the step.
    pub velocities: Vec<Vec2>,
    /// Each human's observable state after the step (what a look-ahead sees).
    pub next_states: Vec<ObservableState>,
}

/// What one step (applied or looked ahead) produces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// Outcome in CrowdNav's check order.
    pub outcome: Outcome,
    /// CrowdNav's scalar reward.
    pub reward: f64,
    /// The named reward vector.
    pub reward_vector: RewardVector,
    /// Closest robot–human gap during the step (infinite without humans; negative on collision).
    pub d_min: f64,
    /// The robot's velocity during the step.
    pub robot_velocity: Vec2,
    /// The robot's position after the step.
    pub robot_position: Vec2,
    /// The robot's heading after the step.
    pub robot_theta: f64,
}

impl Transition {
    /// The robot's full state after the step (goal, radius and v_pref unchanged).
    pub fn robot_state(&self, before: &FullState) -> FullState {
        FullState {
            px: self.robot_position.x,
            py: self.robot_position.y,
            vx: self.robot_velocity.x,
            vy: self.robot_velocity.y,
            theta: self.robot_theta,
            ..*before
        }
    }
}

/// The robot command resolved to motion.
#[derive(Clone, Copy, Debug)]
struct Motion {
    velocity: Vec2,
    end: Vec2,
    theta: f64,
}

/// The simulated world: robot, humans, static obstacles and time.
#[derive(Clone, Debug)]
pub struct World {
    params: Arc<WorldParams>,
    obstacles: Arc<Obstacles>,
    robot: FullState,
    humans: Vec<Human>,
    time: f64,
    steps: u32,
    human_goal_times: Vec<Option<f64>>,
    solver: CrowdSolver,
}

impl World {
    /// A world at time 0.
    pub fn new(
        params: Arc<WorldParams>,
        obstacles: Arc<Obstacles>,
        robot: FullState,
        humans: Vec<Human>,
    ) -> Self {
        let solver = CrowdSolver::new(params.time_step, &params.orca, &obstacles);
        let human_goal_times = vec![None; humans.len()];
        Self {
            params,
            obstacles,
            robot,
            humans,
            time: 0.0,
            steps: 0,
            human_goal_times,
            solver,
        }
    }

    /// The world's constants.
    pub fn params(&self) -> &WorldParams {
        &self.params
    }
    /// The robot's state.
    pub fn robot(&self) -> &FullState {
        &self.robot
    }
    /// The humans.
    pub fn humans(&self) -> &[Human] {
        &self.humans
    }
    /// What the robot observes of each human.
    pub fn human_observations(&self) -> impl ExactSizeIterator<Item = ObservableState> + '_ {
        self.humans.iter().map(|h| h.state.observable())
    }
    /// Static obstacles (counter-clockwise polygons).
    pub fn obstacles(&self) -> &Obstacles {
        &self.obstacles
    }
    /// Simulated time, seconds.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps applied so far.
    pub fn steps(&self) -> u32 {
        self.steps
    }
    /// For each human, the first time it was within its radius of its goal.
    pub fn human_goal_times(&self) -> &[Option<f64>] {
        &self.human_goal_times
    }

    /// Computes the humans' velocities for the coming step (each human sees the other
    /// humans, and the robot when it is visible).
    pub fn plan(&mut self) -> HumanPlan {
        let mut plan = HumanPlan::default();
        self.plan_into(&mut plan);
        plan
    }

    /// As [`World::plan`], reusing `plan`'s buffers.
    pub fn plan_into(&mut self, plan: &mut HumanPlan) {
        let robot = self.params.robot_visible.then_some(&self.robot);
        self.solver.plan(&self.humans, robot, &mut plan.velocities);
        let dt = self.params.time_step;
        plan.next_states.clear();
        plan.next_states
            .extend(
                self.humans
                    .iter()
                    .zip(&plan.velocities)
                    .map(|(h, v)| ObservableState {
                        px: h.state.px + v.x * dt,
                        py: h.state.py + v.y * dt,
                        vx: v.x,
                        vy: v.y,
                        radius: h.state.radius,
                    }),
            );
    }

    fn motion(&self, action: Action) -> Motion {
        let dt = self.params.time_step;
        let r = &self.robot;
        let unicycle = |v: f64, rot: f64| {
            let heading = r.theta + rot;
            Motion {
                velocity: Vec2::new(v * (rot + r.theta).cos(), v * (rot + r.theta).sin()),
                end: Vec2::new(r.px + heading.cos() * v * dt, r.py + heading.sin() * v * dt),
                theta: heading.rem_euclid(TAU),
            }
        };
        match (self.params.kinematics, action) {
            (Kinematics::Holonomic, Action::Holonomic { vx, vy }) => Motion {
                velocity: Vec2::new(vx, vy),
                end: Vec2::new(r.px + vx * dt, r.py + vy * dt),
                theta: r.theta,
            },
            (_, Action::Unicycle { v, r: rot }) => unicycle(v, rot),
            (Kinematics::Unicycle, Action::Holonomic { vx, vy }) => {
                let (v, rot) = holonomic_to_unicycle(vx, vy, r.theta, self.params.max_rotation);
                unicycle(v, rot)
            }
        }
    }

    /// Scores `action` without changing the world (CrowdNav's look-ahead). The outcome and
    /// rewards depend only on the current state (CrowdNav checks collisions with the humans'
    /// current velocities); the humans' next states for a look-ahead are the plan's
    /// [`HumanPlan::next_states`], shared by every candidate action.
    pub fn lookahead(&self, action: Action) -> Transition {
        let p = &*self.params;
        let dt = p.time_step;
        let m = self.motion(action);
        let robot = &self.robot;

        let mut d_min = f64::INFINITY;
        let mut collider = None;
        // CrowdNav checks the relative motion with the humans' *current* (pre-step)
        // velocities, not the planned ones.
        for (i, h) in self.humans.iter().enumerate() {
            let rel = Vec2::new(h.state.px - robot.px, h.state.py - robot.py);
            let vel = Vec2::new(h.state.vx - m.velocity.x, h.state.vy - m.velocity.y);
            let end = Vec2::new(rel.x + vel.x * dt, rel.y + vel.y * dt);
            let gap = point_to_segment_dist(rel, end, Vec2::ZERO) - h.state.radius - robot.radius;
            if gap < 0.0 && collider.is_none() {
                collider = Some(Collider::Human(i));
            }
            d_min = d_min.min(gap);
        }
        if collider.is_none() {
            let start = robot.position();
            collider = self
                .obstacles
                .polygons()
                .iter()
                .position(|poly| segment_polygon_dist(start, m.end, poly) < robot.radius)
                .map(Collider::Obstacle);
        }

        let goal = robot.goal();
        let reached_goal = Vec2::new(m.end.x - goal.x, m.end.y - goal.y).norm() < robot.radius;
        let timed_out = self.time >= p.time_limit - 1.0;
        let rw = &p.reward;
        let (outcome, reward) = if timed_out {
            (Outcome::Timeout, 0.0)
        } else if let Some(c) = collider {
            (Outcome::Collision { collider: c }, rw.collision_penalty)
        } else if reached_goal {
            (Outcome::ReachGoal, rw.success_reward)
        } else if d_min < rw.discomfort_dist {
            (
                Outcome::Danger { d_min },
                (d_min - rw.discomfort_dist) * rw.discomfort_penalty_factor * dt,
            )
        } else {
            (Outcome::Nothing, 0.0)
        };
        let facts = StepFacts {
            collided: collider.is_some(),
            reached_goal,
            timed_out,
            d_min,
            goal_distance_before: robot.goal_distance(),
            goal_distance_after: Vec2::new(m.end.x - goal.x, m.end.y - goal.y).norm(),
        };
        Transition {
            outcome,
            reward,
            reward_vector: RewardVector::from_step(&facts, rw.discomfort_dist, dt),
            d_min,
            robot_velocity: m.velocity,
            robot_position: m.end,
            robot_theta: m.theta,
        }
    }

    /// Commits `action` with the humans moving as in `plan`; time advances one step.
    pub fn apply(&mut self, plan: &HumanPlan, action: Action) -> Transition {
        let t = self.lookahead(action);
        self.robot = t.robot_state(&self.robot);
        let dt = self.params.time_step;
        for (h, v) in self.humans.iter_mut().zip(&plan.velocities) {
            h.state.px += v.x * dt;
            h.state.py += v.y * dt;
            h.state.vx = v.x;
            h.state.vy = v.y;
        }
        self.time += dt;
        self.steps += 1;
        for (h, at) in self.humans.iter().zip(self.human_goal_times.iter_mut()) {
            if at.is_none() && h.state.reached_goal() {
                *at = Some(self.time);
            }
        }
        t
    }

    /// Plans the humans and applies `action` (one full CrowdNav step).
    pub fn step(&mut self, action: Action) -> Transition {
        let plan = self.plan();
        self.apply(&plan, action)
    }
}

/// Turns a velocity command into a unicycle command: turn towards the commanded heading by
/// at most `max_rotation`, and drive at the commanded speed projected on the new heading
/// (never backwards). A zero command is (0, 0).
pub fn holonomic_to_unicycle(vx: f64, vy: f64, theta: f64, max_rotation: f64) -> (f64, f64) {
    let speed = (vx * vx + vy * vy).sqrt();
    if speed == 0.0 {
        return (0.0, 0.0);
    }
    let heading = vy.atan2(vx);
    let error = (heading - theta + PI).rem_euclid(TAU) - PI;
    let rot = error.clamp(-max_rotation, max_rotation);
    let v = speed * (error - rot).cos().max(0.0);
    (v, rot)
}
