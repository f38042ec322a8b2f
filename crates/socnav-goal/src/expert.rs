//! The scripted expert that produces demonstrations without a person: a shortest path over
//! the static map (8-connected Dijkstra on an occupancy grid inflated by the robot radius
//! plus a safety margin) followed by a dynamic-window search over (v, omega) that rolls
//! each candidate forward for [`ExpertParams::horizon`] seconds against the dynamic
//! obstacles (assumed to keep their velocity) and picks the one that gets closest along
//! the path while keeping clear.

use crate::diff_drive::{Command, integrate};
use crate::grid::OccupancyGrid;
use crate::map::{GRID_CELL, GoalMap};

/// Distance of the pure-pursuit look-ahead point along the path, metres.
pub const LOOKAHEAD: f64 = 1.0;
use crate::world::GoalWorld;
use socnav_sim::Vec2;
use socnav_sim::segment_polygon_dist;

/// Expert settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExpertParams {
    /// Extra clearance kept from static obstacles by the path, metres. Default 0.15.
    pub margin: f64,
    /// Look-ahead of the rollouts, seconds. Default 1.6.
    pub horizon: f64,
    /// Linear velocity samples from 0 to v_max. Default 6.
    pub v_samples: usize,
    /// Angular velocity samples over [-omega_max, omega_max]. Default 11.
    pub omega_samples: usize,
    /// Plan only locally: head for the goal itself and score rollouts by straight-line
    /// distance (no path over the static map). Its choices depend only on what is near
    /// the robot, which the sensors see, so a regressor imitates it far better; it can
    /// be trapped behind walls (the corner map). Default false.
    pub local: bool,
    /// Perceive like the robot: obstacles are the hit points of 72 rays (3 m) around the
    /// robot, taken as static, instead of the true geometry and velocities; implies
    /// `local`. Its choices are then a function of what rays see, which a regressor on
    /// the robot's sensors can imitate. Default false.
    pub sensed: bool,
    /// Distance the rollout of the pure-pursuit command must keep from static obstacles
    /// for the expert to follow its path, metres; the dynamic-window search then asks
    /// for 0.6 of it. Default 0.2.
    pub static_gap: f64,
    /// The same for moving obstacles (predicted for `dynamic_horizon`); the search asks for
    /// 0.625 of it. Default 0.4.
    pub dynamic_gap: f64,
    /// Lowest linear speed the expert commands, m/s (the DQN's actions never go below
    /// 0.2). An expert that may not wait has to steer around a moving obstacle — which
    /// the sensors show — instead of waiting for it to pass, a choice made on velocities
    /// the sensors do not show. Capped at the robot's v_max. Default 0.
    pub min_speed: f64,
    /// How the rollouts move the dynamic obstacles. Default [`MotionPrediction::Full`].
    pub prediction: MotionPrediction,
    /// How far ahead the rollouts hold the gap to moving obstacles, seconds, in (0, 10]
    /// (beyond it only the static gap counts). Default 1: a constant-velocity guess
    /// goes wrong further out (a disc bounces, a walker turns). With
    /// [`MotionPrediction::Simulated`] set it to the horizon: 1000 cluttered episodes,
    /// success 94.9 % at 1 s, 97.6 % at 1.6 s (constant velocity: 94.6 / 96.0 %).
    pub dynamic_horizon: f64,
}

/// How the expert predicts a moving obstacle over its rollouts (for
/// [`ExpertParams::dynamic_horizon`]; see [`ExpertParams::dynamic_gap`]).
///
/// The robot's range sensors measure how fast an obstacle's distance changes (the reading
/// changes are inputs of the learned controllers) but not how fast it moves across the
/// line of sight. An expert that decides on the full velocity decides on something its
/// student cannot see; one that predicts only the range rate decides on what the student's
/// inputs show.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MotionPrediction {
    /// Constant velocity: the obstacle's true velocity.
    #[default]
    Full,
    /// Constant velocity along the line from the robot to the obstacle only: the component
    /// of its velocity a range sensor measures (the range rate, the robot held still).
    RangeRate,
    /// None: every obstacle held where it is now (purely reactive avoidance).
    Still,
    /// The world's own motion models stepped forward ([`GoalWorld::predict_dynamic`]):
    /// bounces and ORCA steering included, the robot assumed to keep its velocity. A
    /// privileged teacher: it knows where a bouncing disc turns, which constant velocity
    /// does not.
    Simulated,
}

impl MotionPrediction {
    /// The velocity the rollouts give an obstacle at `position` moving at `velocity`, seen
    /// from a robot at `robot`.
    pub fn predicted(self, robot: Vec2, position: Vec2, velocity: Vec2) -> Vec2 {
        match self {
            // Simulated positions replace the constant-velocity ones in the rollouts; the
            // velocity stands for the prediction where a caller has no world to step.
            Self::Full | Self::Simulated => velocity,
            Self::Still => Vec2::new(0.0, 0.0),
            Self::RangeRate => {
                let line = position - robot;
                let n = line.norm();
                if n < 1e-9 {
                    return Vec2::new(0.0, 0.0);
                }
                let u = line * (1.0 / n);
                u * (velocity.x * u.x + velocity.y * u.y)
            }
        }
    }
}

impl Default for ExpertParams {
    fn default() -> Self {
        Self {
            margin: 0.15,
            horizon: 1.6,
            v_samples: 6,
            omega_samples: 11,
            local: false,
            sensed: false,
            static_gap: 0.2,
            dynamic_gap: 0.4,
            min_speed: 0.0,
            prediction: MotionPrediction::Full,
            dynamic_horizon: 1.0,
        }
    }
}

impl ExpertParams {
    /// Checks the settings: margin in [0, 1] m, horizon in (0, 10] s, 2..=50 v and 3..=101
    /// omega samples, gaps in [0, 1] m (static) and [0, 2] m (dynamic), dynamic_horizon
    /// in (0, 10] s, min_speed in [0, 1] m/s. The error names the field and says what is wrong.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let range = |name: &'static str, v: f64, lo: f64, hi: f64, open_lo: bool| {
            let ok = v.is_finite() && v <= hi && if open_lo { v > lo } else { v >= lo };
            let l = if open_lo { "(" } else { "[" };
            if ok {
                Ok(())
            } else {
                Err((name, format!("{v}: allowed {l}{lo}, {hi}]")))
            }
        };
        range("margin", self.margin, 0.0, 1.0, false)?;
        range("horizon", self.horizon, 0.0, 10.0, true)?;
        range("static_gap", self.static_gap, 0.0, 1.0, false)?;
        range("dynamic_gap", self.dynamic_gap, 0.0, 2.0, false)?;
        range("dynamic_horizon", self.dynamic_horizon, 0.0, 10.0, true)?;
        range("min_speed", self.min_speed, 0.0, 1.0, false)?;
        if !(2..=50).contains(&self.v_samples) {
            return Err(("v_samples", format!("{}: allowed 2..=50", self.v_samples)));
        }
        if !(3..=101).contains(&self.omega_samples) {
            return Err((
                "omega_samples",
                format!("{}: allowed 3..=101", self.omega_samples),
            ));
        }
        Ok(())
    }
}

/// The expert for one map; [`Expert::reset`] plans for an episode's goal.
#[derive(Clone, Debug)]
pub struct Expert {
    params: ExpertParams,
    inflated: OccupancyGrid,
    field: Vec<f64>,
    goal: Vec2,
}

impl Expert {
    /// Builds the inflated planning grid of `map`.
    pub fn new(map: &GoalMap, params: ExpertParams) -> Self {
        let inflated = OccupancyGrid::build(
            map.bounds,
            &map.polygons,
            map.robot.radius + params.margin,
            GRID_CELL,
        );
        Self {
            params,
            inflated,
            field: Vec::new(),
            goal: Vec2::ZERO,
        }
    }

    /// Plans the cost-to-go field towards the world's goal (falls back to the uninflated
    /// grid when the margin walls the goal or the start in).
    pub fn reset(&mut self, world: &GoalWorld) {
        self.goal = world.goal;
        let field = self.inflated.distance_field(world.goal);
        let start_ok = !self
            .inflated
            .path_from(world.pose.position, &field)
            .is_empty();
        self.field = if start_ok && !self.inflated.is_blocked(self.inflated.cell_of(world.goal)) {
            field
        } else {
            self.inflated = world.map().grid.clone();
            self.inflated.distance_field(world.goal)
        };
    }

    fn cost_to_go(&self, p: Vec2) -> f64 {
        let d = p.distance(self.goal);
        if d < 1.0 || self.params.local || self.params.sensed {
            return d;
        }
        let f = self.field[self.inflated.cell_of(p)];
        if f.is_finite() { f.max(d) } else { d + 20.0 }
    }

    /// The point [`LOOKAHEAD`] metres ahead along the planned path (the goal when closer).
    pub fn lookahead(&self, world: &GoalWorld) -> Vec2 {
        let p = world.pose.position;
        if self.params.local || self.params.sensed || p.distance(self.goal) <= LOOKAHEAD {
            return self.goal;
        }
        let path = self.inflated.path_from(p, &self.field);
        let mut prev = p;
        let mut left = LOOKAHEAD;
        for q in path.iter().skip(1) {
            let d = prev.distance(*q);
            if d >= left {
                return prev + (*q - prev) * (left / d);
            }
            left -= d;
            prev = *q;
        }
        self.goal
    }

    /// Pure pursuit of the look-ahead point: turn in proportion to the heading error, slow
    /// down when the point is off to the side and in the last metre before the goal.
    pub fn nominal(&self, world: &GoalWorld) -> Command {
        let limits = world.map().robot.limits();
        let target = self.lookahead(world);
        let d = target - world.pose.position;
        let err = d.y.atan2(d.x) - world.pose.heading;
        let err = crate::diff_drive::wrap_angle(err);
        let omega = (2.5 * err).clamp(-limits.omega_max, limits.omega_max);
        let v_cap = limits.v_max.min(0.15 + 0.8 * world.goal_distance());
        let v = v_cap * err.cos().max(0.0).powi(2);
        Command {
            v: v.max(self.v_floor(world)),
            omega,
        }
    }

    /// The lowest speed the expert drives at: the robot's `v_min` (never reversing) or
    /// [`ExpertParams::min_speed`], whichever is higher, at most `v_max`.
    fn v_floor(&self, world: &GoalWorld) -> f64 {
        let limits = world.map().robot.limits();
        limits
            .v_min
            .max(0.0)
            .max(self.params.min_speed)
            .min(limits.v_max)
    }

    /// The expert's command for the current state of `world`: pure pursuit along the
    /// planned path when its rollout keeps a comfortable distance
    /// ([`ExpertParams::static_gap`], [`ExpertParams::dynamic_gap`]); otherwise the best
    /// dynamic-window command keeping 0.6 of those distances, then the best one that
    /// merely avoids contact.
    pub fn act(&self, world: &GoalWorld) -> Command {
        let hits = self.params.sensed.then(|| sensed_points(world));
        let hits = hits.as_deref();
        let future = (self.params.prediction == MotionPrediction::Simulated)
            .then(|| world.predict_dynamic(self.rollout_steps(world)));
        let seen = Seen {
            hits,
            future: future.as_deref(),
        };
        let nominal = self.nominal(world);
        let (s, d) = (self.params.static_gap, self.params.dynamic_gap);
        if self.rollout(world, nominal, s, d, seen).is_some() {
            return nominal;
        }
        self.search(world, 0.6 * s, 0.625 * d, seen)
            .or_else(|| self.search(world, 0.02, 0.05, seen))
            .unwrap_or_else(|| {
                // Every move collides soon: turn on the spot towards the goal.
                let limits = world.map().robot.limits();
                let omega = if world.heading_error() >= 0.0 {
                    limits.omega_max
                } else {
                    -limits.omega_max
                };
                Command {
                    v: self.v_floor(world),
                    omega,
                }
            })
    }

    /// Rolls `cmd` out over the horizon with the dynamic obstacles moving at constant
    /// velocity; `None` when it comes closer than the gaps, else the cost: the best
    /// cost-to-go along the rollout plus 0.15 per second to get there, minus a bonus for
    /// clearance.
    fn rollout(
        &self,
        world: &GoalWorld,
        cmd: Command,
        static_gap: f64,
        dynamic_gap: f64,
        seen: Seen,
    ) -> Option<f64> {
        let map = world.map();
        let robot = map.robot;
        let dt = robot.time_step;
        let steps = self.rollout_steps(world);
        let sensed = seen.hits;
        let discs = world.dynamic().discs();
        let robot_at = world.pose.position;
        let prediction = self.params.prediction;
        let r = robot.radius;
        let b = map.bounds;
        let mut pose = world.pose;
        let mut best_here = f64::INFINITY;
        let mut clearance = f64::INFINITY;
        for k in 1..=steps {
            let next = integrate(pose, cmd, dt);
            let t = k as f64 * dt;
            let p = next.position;
            let wall = (p.x - b.min.x)
                .min(p.y - b.min.y)
                .min(b.max.x - p.x)
                .min(b.max.y - p.y)
                - r;
            let (stat, dynamic) = match sensed {
                Some(hits) => (
                    hits.iter()
                        .map(|h| h.distance(p) - r)
                        .fold(f64::INFINITY, f64::min),
                    f64::INFINITY,
                ),
                None => (
                    map.polygons
                        .iter()
                        .map(|poly| segment_polygon_dist(pose.position, p, poly) - r)
                        .fold(wall, f64::min),
                    discs
                        .iter()
                        .enumerate()
                        .map(|(i, d)| {
                            let at = match seen.future {
                                Some(future) => future[k - 1][i],
                                None => {
                                    d.position
                                        + prediction.predicted(robot_at, d.position, d.velocity) * t
                                }
                            };
                            at.distance(p) - r - d.radius
                        })
                        .fold(f64::INFINITY, f64::min),
                ),
            };
            // Moving obstacles are predicted for `dynamic_horizon` only.
            if stat < static_gap || (dynamic < dynamic_gap && t <= self.params.dynamic_horizon) {
                return None;
            }
            clearance = clearance.min(stat).min(dynamic + 0.1);
            best_here = best_here.min(self.cost_to_go(p) + 0.15 * t);
            if p.distance(self.goal) <= map.goal_spec.tolerance * 0.5 {
                break;
            }
            pose = next;
        }
        Some(best_here - 0.5 * clearance.min(0.6))
    }

    /// Time steps in one rollout of [`ExpertParams::horizon`].
    fn rollout_steps(&self, world: &GoalWorld) -> usize {
        ((self.params.horizon / world.map().robot.time_step).ceil() as usize).max(1)
    }

    fn search(
        &self,
        world: &GoalWorld,
        static_gap: f64,
        dynamic_gap: f64,
        seen: Seen,
    ) -> Option<Command> {
        let limits = world.map().robot.limits();
        let goal_d = world.goal_distance();
        let nominal = self.nominal(world);
        let mut best = (f64::INFINITY, Command { v: 0.0, omega: 0.0 });
        let nv = self.params.v_samples.max(2);
        let nw = self.params.omega_samples.max(3);
        let v_lo = self.v_floor(world);
        // Slow down near the goal so the tolerance is not overshot.
        let v_cap = limits.v_max.min(0.3 + goal_d).max(v_lo);
        for iv in 0..nv {
            let v = v_lo + (v_cap - v_lo) * iv as f64 / (nv - 1) as f64;
            for iw in 0..nw {
                let omega =
                    -limits.omega_max + 2.0 * limits.omega_max * iw as f64 / (nw - 1) as f64;
                let cmd = Command { v, omega };
                if let Some(cost) = self.rollout(world, cmd, static_gap, dynamic_gap, seen) {
                    // Prefer commands close to pure pursuit: smoother, easier to imitate.
                    let score = cost + 0.05 * (omega - nominal.omega).abs();
                    if score < best.0 {
                        best = (score, cmd);
                    }
                }
            }
        }
        best.0.is_finite().then_some(best.1)
    }
}

/// What one expert decision sees besides the map: the sensed hit points (sensed expert)
/// and the simulated positions of the dynamic obstacles ([`MotionPrediction::Simulated`]).
#[derive(Clone, Copy)]
struct Seen<'a> {
    hits: Option<&'a [Vec2]>,
    future: Option<&'a [Vec<Vec2>]>,
}

/// Hit points of 72 rays (3 m) cast from the robot's rim: what a ring of range sensors sees.
fn sensed_points(world: &GoalWorld) -> Vec<Vec2> {
    let r = world.map().robot.radius;
    let p = world.pose.position;
    (0..72)
        .filter_map(|k| {
            let th = world.pose.heading + k as f64 * std::f64::consts::TAU / 72.0;
            let dir = Vec2::new(th.cos(), th.sin());
            let start = p + dir * r;
            let t = world.cast(start, dir);
            (t < 3.0).then(|| start + dir * t)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_rate_prediction_keeps_only_the_velocity_along_the_line_of_sight() {
        let robot = Vec2::new(0.0, 0.0);
        let at = Vec2::new(2.0, 0.0);
        // Coming straight at the robot: all of it is range rate.
        let v = MotionPrediction::RangeRate.predicted(robot, at, Vec2::new(-0.5, 0.0));
        assert!((v.x + 0.5).abs() < 1e-12 && v.y.abs() < 1e-12);
        // Crossing the line of sight: none of it is.
        let v = MotionPrediction::RangeRate.predicted(robot, at, Vec2::new(0.0, 0.7));
        assert!(v.norm() < 1e-12);
        // At 45 degrees: the projection, cos(45) of the speed.
        let v = MotionPrediction::RangeRate.predicted(robot, at, Vec2::new(-0.3, 0.3));
        assert!((v.x + 0.3).abs() < 1e-12 && v.y.abs() < 1e-12);
        // A disc on the robot's centre has no line of sight: held still.
        let v = MotionPrediction::RangeRate.predicted(robot, robot, Vec2::new(1.0, 1.0));
        assert_eq!(v, Vec2::new(0.0, 0.0));
    }

    #[test]
    fn full_prediction_is_the_true_velocity_and_still_is_none() {
        let (robot, at, vel) = (
            Vec2::new(1.0, 1.0),
            Vec2::new(3.0, -2.0),
            Vec2::new(0.2, 0.4),
        );
        assert_eq!(MotionPrediction::Full.predicted(robot, at, vel), vel);
        assert_eq!(
            MotionPrediction::Still.predicted(robot, at, vel),
            Vec2::new(0.0, 0.0)
        );
        assert_eq!(ExpertParams::default().prediction, MotionPrediction::Full);
    }
}
