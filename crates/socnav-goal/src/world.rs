//! The goal-seeking world: one robot (differential drive disc), static polygons, walls and
//! dynamic obstacles, stepped at the map's time step. An episode is drawn from a map and a
//! seed: start pose, goal and dynamic obstacles; the same seed gives the same episode.
//!
//! A step clamps the command, drives the arc, moves the dynamic obstacles, then decides the
//! outcome in this order: collision (the swept chord of the robot's move within its radius
//! of a wall or polygon, or its disc overlapping a dynamic obstacle), goal (the chord passes
//! within the position tolerance, and the heading is within its tolerance when the map
//! asks for one), timeout.

use crate::diff_drive::{Command, Pose, integrate, wrap_angle};
use crate::dynamic::DynamicObstacles;
use crate::map::GoalMap;
use crate::raycast::{ray_box_inside, ray_circle, ray_polygon};
use crate::sensors::SensorLayout;
use serde::{Deserialize, Serialize};
use socnav_sim::{NumpyRandom, Vec2};
use socnav_sim::{point_to_segment_dist, segment_polygon_dist};
use std::sync::Arc;

/// How an episode stands after a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalOutcome {
    /// Still going.
    Running,
    /// Reached the goal configuration.
    Reached,
    /// Hit a wall, a static or a dynamic obstacle.
    Collision,
    /// Ran out of time.
    Timeout,
}

impl GoalOutcome {
    /// Every outcome.
    pub const ALL: [GoalOutcome; 4] = [
        GoalOutcome::Running,
        GoalOutcome::Reached,
        GoalOutcome::Collision,
        GoalOutcome::Timeout,
    ];

    /// The snake_case name (the serde name).
    pub fn name(self) -> &'static str {
        match self {
            GoalOutcome::Running => "running",
            GoalOutcome::Reached => "reached",
            GoalOutcome::Collision => "collision",
            GoalOutcome::Timeout => "timeout",
        }
    }

    /// True for every outcome but `Running`.
    pub fn is_terminal(self) -> bool {
        self != GoalOutcome::Running
    }
}
socnav_sim::impl_from_name!(GoalOutcome, "goal outcome");

/// What the robot senses: goal distance, heading error and ray readings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Distance from the robot's centre to the goal, metres.
    pub goal_distance: f64,
    /// Goal direction minus heading, radians in (-pi, pi] (positive: goal on the left).
    pub heading_error: f64,
    /// Ray readings, metres, clipped at the range (beyond-goal exception applied).
    pub readings: Vec<f64>,
}

impl Observation {
    /// Features that encode the goal (before the readings), see [`Observation::features`].
    pub const GOAL_FEATURES: usize = 4;

    /// Width of the feature vector for `rays` sensors.
    pub fn feature_width(rays: usize) -> usize {
        Self::GOAL_FEATURES + 2 * rays
    }

    /// The network input: goal distance twice — over `distance_scale` (clipped to 1) for
    /// the far field and squashed as `d / (1 + d)` so the last metres stay visible — the
    /// heading error as its sine and cosine (no jump behind the robot), then each reading
    /// twice: over the range, and as the proximity `exp(-r / 0.3 m)`, which spreads the
    /// last decimetres before contact that the first encoding squeezes near 0.
    pub fn features(&self, distance_scale: f64, range: f64) -> Vec<f32> {
        let d = self.goal_distance;
        let mut f = Vec::with_capacity(Self::feature_width(self.readings.len()));
        f.push((d / distance_scale).min(1.0) as f32);
        f.push((d / (1.0 + d)) as f32);
        f.push(self.heading_error.sin() as f32);
        f.push(self.heading_error.cos() as f32);
        f.extend(self.readings.iter().map(|r| (r / range) as f32));
        f.extend(self.readings.iter().map(|r| (-r / 0.3).exp() as f32));
        f
    }

    /// The observation a feature vector of [`Observation::features`] encodes, for sensors
    /// of `range` metres: the distance from its squashed copy `d / (1 + d)` (the other copy
    /// is clipped), the heading error from its sine and cosine, each reading from its
    /// fraction of the range. `None` when `features` is no such vector: a length other
    /// than `4 + 2 * rays`, a non-finite value, or a value outside its encoding's range
    /// (squashed distance in [0, 1), readings in [0, 1] of the range).
    pub fn from_features(features: &[f64], range: f64) -> Option<Observation> {
        let n = features.len().checked_sub(Self::GOAL_FEATURES)?;
        if !n.is_multiple_of(2)
            || !features.iter().all(|v| v.is_finite())
            || range.is_nan()
            || range <= 0.0
        {
            return None;
        }
        let squashed = features[1];
        if !(0.0..1.0).contains(&squashed) {
            return None;
        }
        let fractions = &features[Self::GOAL_FEATURES..Self::GOAL_FEATURES + n / 2];
        if fractions.iter().any(|f| !(0.0..=1.0).contains(f)) {
            return None;
        }
        Some(Observation {
            goal_distance: squashed / (1.0 - squashed),
            heading_error: features[2].atan2(features[3]),
            readings: fractions.iter().map(|f| f * range).collect(),
        })
    }

    /// The smallest reading, metres.
    pub fn min_reading(&self) -> f64 {
        self.readings.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

/// The result of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// The command after clamping.
    pub command: Command,
    /// Outcome after the step.
    pub outcome: GoalOutcome,
    /// Path length of this step, metres.
    pub travelled: f64,
}

/// One episode's world.
#[derive(Clone, Debug)]
pub struct GoalWorld {
    map: Arc<GoalMap>,
    /// The robot's pose.
    pub pose: Pose,
    /// The goal position.
    pub goal: Vec2,
    dynamic: DynamicObstacles,
    rng: NumpyRandom,
    velocity: Vec2,
    /// Simulated time, seconds.
    pub time: f64,
    /// Steps taken.
    pub steps: usize,
    /// Path length so far, metres.
    pub distance: f64,
    /// Current outcome.
    pub outcome: GoalOutcome,
    /// What the robot hit, after a collision.
    pub collider: Option<Collider>,
}

/// What a collision was with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Collider {
    /// The map's bounds.
    Wall,
    /// Static polygon `i`.
    Obstacle(usize),
    /// Dynamic obstacle `i`.
    Dynamic(usize),
}

fn rng_from(seed: u64) -> NumpyRandom {
    NumpyRandom::new((seed ^ (seed >> 32)) as u32)
}

impl GoalWorld {
    /// Draws episode `seed` of a map: start pose, goal, dynamic obstacles.
    pub fn new(map: Arc<GoalMap>, seed: u64) -> Self {
        let mut rng = rng_from(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(1));
        let grid = &map.grid;
        let draw = |rng: &mut NumpyRandom, b: crate::map::Aabb, away: Option<Vec2>| -> Vec2 {
            for _ in 0..500 {
                let p = Vec2::new(rng.uniform(b.min.x, b.max.x), rng.uniform(b.min.y, b.max.y));
                let c = grid.cell_of(p);
                if !grid.is_blocked(c)
                    && map.reachable[c]
                    && away.is_none_or(|a| a.distance(p) > 1.0)
                {
                    return p;
                }
            }
            // The map was validated: the box has free, reachable cells.
            let cells: Vec<usize> = grid
                .free_cells_in(b)
                .into_iter()
                .filter(|&c| map.reachable[c])
                .collect();
            grid.center(cells[rng.below(cells.len().max(1) as u64) as usize % cells.len().max(1)])
        };
        let start = draw(&mut rng, map.start, None);
        let goal = draw(&mut rng, map.goal, Some(start));
        let heading = rng.uniform(map.start_heading[0], map.start_heading[1]);
        let keep = [(start, map.robot.radius + 1.0), (goal, 0.6)];
        let dynamic = DynamicObstacles::sample(&map, &mut rng, &keep, map.robot.time_step);
        Self {
            pose: Pose {
                position: start,
                heading: wrap_angle(heading),
            },
            goal,
            dynamic,
            rng,
            velocity: Vec2::ZERO,
            time: 0.0,
            steps: 0,
            distance: 0.0,
            outcome: GoalOutcome::Running,
            collider: None,
            map,
        }
    }

    /// The map.
    pub fn map(&self) -> &GoalMap {
        &self.map
    }

    /// The map, shared.
    pub fn map_arc(&self) -> &Arc<GoalMap> {
        &self.map
    }

    /// The dynamic obstacles.
    pub fn dynamic(&self) -> &DynamicObstacles {
        &self.dynamic
    }

    /// Where the dynamic obstacles will be over the next `steps` time steps (`out[k][i]`:
    /// disc `i` after `k + 1` steps) if the robot kept its current velocity: the world's
    /// own motion models stepped forward on copies (bounces off walls and polygons, ORCA
    /// agents steering around each other and the robot, new waypoints drawn from a copy of
    /// the episode's generator). Exact for obstacles that ignore the robot; what a
    /// privileged teacher may know and no sensor shows. The world itself is untouched.
    pub fn predict_dynamic(&self, steps: usize) -> Vec<Vec<Vec2>> {
        let dt = self.map.robot.time_step;
        let mut dynamic = self.dynamic.clone();
        let mut rng = self.rng.clone();
        let mut robot = self.pose.position;
        (0..steps)
            .map(|_| {
                dynamic.step(&self.map, dt, (robot, self.velocity), &mut rng);
                robot = robot + self.velocity * dt;
                dynamic.discs().iter().map(|d| d.position).collect()
            })
            .collect()
    }

    /// Distance to the goal, metres.
    pub fn goal_distance(&self) -> f64 {
        self.pose.position.distance(self.goal)
    }

    /// Goal direction minus heading, radians.
    pub fn heading_error(&self) -> f64 {
        let d = self.goal - self.pose.position;
        wrap_angle(d.y.atan2(d.x) - self.pose.heading)
    }

    /// Distance along a ray to the first wall, polygon or dynamic disc (unclipped).
    pub fn cast(&self, origin: Vec2, dir: Vec2) -> f64 {
        let m = &self.map;
        let mut best = ray_box_inside(origin, dir, m.bounds.min, m.bounds.max);
        for p in &m.polygons {
            if let Some(t) = ray_polygon(origin, dir, p) {
                best = best.min(t);
            }
        }
        for d in self.dynamic.discs() {
            if let Some(t) = ray_circle(origin, dir, d.position, d.radius) {
                best = best.min(t);
            }
        }
        best
    }

    /// The observation through `layout`. Rays start at the robot's rim, so a reading is
    /// the free distance in front of the robot's body; a sweeping sensor reads the
    /// nearest of its rays.
    pub fn observe(&self, layout: &SensorLayout) -> Observation {
        let goal_distance = self.goal_distance();
        let heading_error = self.heading_error();
        let r = self.map.robot.radius;
        let offsets = layout.sweep_offsets();
        let readings = layout
            .angles
            .iter()
            .map(|&a| {
                offsets
                    .iter()
                    .map(|&o| {
                        let th = self.pose.heading + a + o;
                        let dir = Vec2::new(th.cos(), th.sin());
                        let hit = self.cast(self.pose.position + dir * r, dir);
                        layout.reading(
                            hit,
                            (goal_distance - r).max(0.0),
                            wrap_angle(heading_error - a - o),
                        )
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        Observation {
            goal_distance,
            heading_error,
            readings,
        }
    }

    fn collider(&self, from: Vec2, to: Vec2) -> Option<Collider> {
        let m = &self.map;
        let r = m.robot.radius;
        let b = m.bounds;
        if to.x - r < b.min.x || to.y - r < b.min.y || to.x + r > b.max.x || to.y + r > b.max.y {
            return Some(Collider::Wall);
        }
        if let Some(i) = m
            .polygons
            .iter()
            .position(|p| segment_polygon_dist(from, to, p) < r)
        {
            return Some(Collider::Obstacle(i));
        }
        self.dynamic
            .discs()
            .iter()
            .position(|d| d.position.distance(to) < r + d.radius)
            .map(Collider::Dynamic)
    }

    /// One step with `cmd` (clamped to the robot's limits). After a terminal outcome the
    /// world no longer changes.
    pub fn step(&mut self, cmd: Command) -> StepInfo {
        let robot = self.map.robot;
        let command = robot.limits().clamp(cmd);
        if self.outcome.is_terminal() {
            return StepInfo {
                command,
                outcome: self.outcome,
                travelled: 0.0,
            };
        }
        let dt = robot.time_step;
        let from = self.pose.position;
        let next = integrate(self.pose, command, dt);
        self.velocity = (next.position - from) * (1.0 / dt);
        let map = Arc::clone(&self.map);
        self.dynamic
            .step(&map, dt, (from, self.velocity), &mut self.rng);
        self.pose = next;
        let travelled = command.v.abs() * dt;
        self.distance += travelled;
        self.time += dt;
        self.steps += 1;
        let spec = &map.goal_spec;
        let heading_ok = match spec.heading {
            Some(h) => {
                wrap_angle(self.pose.heading - h).abs() <= spec.heading_tolerance.unwrap_or(0.3)
            }
            None => true,
        };
        self.collider = self.collider(from, next.position);
        self.outcome = if self.collider.is_some() {
            GoalOutcome::Collision
        } else if heading_ok
            && point_to_segment_dist(from, next.position, self.goal) <= spec.tolerance
        {
            GoalOutcome::Reached
        } else if self.time >= robot.time_limit - 1e-9 {
            GoalOutcome::Timeout
        } else {
            GoalOutcome::Running
        };
        StepInfo {
            command,
            outcome: self.outcome,
            travelled,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::GoalOutcome;

    /// Every outcome's name parses back and is its serde name; others list the allowed.
    #[test]
    fn goal_outcome_names_round_trip_and_match_serde() {
        for o in GoalOutcome::ALL {
            assert_eq!(o.name().parse::<GoalOutcome>().unwrap(), o);
            assert_eq!(
                serde_json::to_string(&o).unwrap(),
                format!("\"{}\"", o.name())
            );
        }
        let e = "won".parse::<GoalOutcome>().unwrap_err();
        assert_eq!(e.allowed, ["running", "reached", "collision", "timeout"]);
    }

    /// Features decode back to the observation they encode (to f64 rounding), and
    /// vectors that encode nothing are refused.
    #[test]
    fn features_decode_to_their_observation() {
        use super::Observation;
        let obs = Observation {
            goal_distance: 7.25,
            heading_error: -2.5,
            readings: vec![0.4, 3.0, 1.75],
        };
        let f: Vec<f64> = obs.features(14.0, 3.0).iter().map(|&v| v as f64).collect();
        let back = Observation::from_features(&f, 3.0).unwrap();
        assert!((back.goal_distance - 7.25).abs() < 1e-5, "{back:?}");
        assert!((back.heading_error + 2.5).abs() < 1e-6, "{back:?}");
        for (a, b) in back.readings.iter().zip(&obs.readings) {
            assert!((a - b).abs() < 1e-6, "{back:?}");
        }
        assert!(Observation::from_features(&f[..9], 3.0).is_none());
        let mut bad = f.clone();
        bad[1] = 1.0;
        assert!(Observation::from_features(&bad, 3.0).is_none());
        bad[1] = f64::NAN;
        assert!(Observation::from_features(&bad, 3.0).is_none());
    }
}
