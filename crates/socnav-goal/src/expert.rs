//! The scripted expert that produces demonstrations without a person: a shortest path over
//! the static map (8-connected Dijkstra on an occupancy grid inflated by the robot radius
//! plus a safety margin) followed by a dynamic-window search over (v, omega) that rolls
//! each candidate forward for [`ExpertParams::horizon`] seconds against the dynamic
//! obstacles (assumed to keep their velocity) and picks the one that gets closest along
//! the path while keeping clear.

use crate::diff_drive::{Command, integrate};
use crate::grid::OccupancyGrid;
use crate::map::{GRID_CELL, GoalMap};
use crate::world::GoalWorld;
use socnav_sim::Vec2;
use socnav_sim::geometry::segment_polygon_dist;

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
}

impl Default for ExpertParams {
    fn default() -> Self {
        Self { margin: 0.15, horizon: 1.6, v_samples: 6, omega_samples: 11 }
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
        let inflated = OccupancyGrid::build(map.bounds, &map.polygons, map.robot.radius + params.margin, GRID_CELL);
        Self { params, inflated, field: Vec::new(), goal: Vec2::ZERO }
    }

    /// Plans the cost-to-go field towards the world's goal (falls back to the uninflated
    /// grid when the margin walls the goal or the start in).
    pub fn reset(&mut self, world: &GoalWorld) {
        self.goal = world.goal;
        let field = self.inflated.distance_field(world.goal);
        let start_ok = !self.inflated.path_from(world.pose.position, &field).is_empty();
        self.field = if start_ok && !self.inflated.is_blocked(self.inflated.cell_of(world.goal)) {
            field
        } else {
            self.inflated = world.map().grid.clone();
            self.inflated.distance_field(world.goal)
        };
    }

    fn cost_to_go(&self, p: Vec2) -> f64 {
        let d = p.distance(self.goal);
        if d < 1.0 {
            return d;
        }
        let f = self.field[self.inflated.cell_of(p)];
        if f.is_finite() { f.max(d) } else { d + 20.0 }
    }

    /// The expert's command for the current state of `world`.
    pub fn act(&self, world: &GoalWorld) -> Command {
        let map = world.map();
        let robot = map.robot;
        let limits = robot.limits();
        let dt = robot.time_step;
        let steps = ((self.params.horizon / dt).ceil() as usize).max(1);
        let discs = world.dynamic().discs();
        let r = robot.radius;
        let goal_d = world.goal_distance();
        let mut best = (f64::INFINITY, Command { v: 0.0, omega: 0.0 });
        let nv = self.params.v_samples.max(2);
        let nw = self.params.omega_samples.max(3);
        for iv in 0..nv {
            // Slow down near the goal so the tolerance is not overshot.
            let v_cap = limits.v_max.min(0.3 + goal_d);
            let v = limits.v_min.max(0.0) + (v_cap - limits.v_min.max(0.0)) * iv as f64 / (nv - 1) as f64;
            for iw in 0..nw {
                let omega = -limits.omega_max + 2.0 * limits.omega_max * iw as f64 / (nw - 1) as f64;
                let cmd = Command { v, omega };
                let mut pose = world.pose;
                let mut best_here = f64::INFINITY;
                let mut clearance = f64::INFINITY;
                let mut crashed = false;
                for k in 1..=steps {
                    let next = integrate(pose, cmd, dt);
                    let t = k as f64 * dt;
                    let b = map.bounds;
                    let p = next.position;
                    let wall = (p.x - b.min.x).min(p.y - b.min.y).min(b.max.x - p.x).min(b.max.y - p.y) - r;
                    let stat = map.polygons.iter().map(|poly| segment_polygon_dist(pose.position, p, poly) - r).fold(wall, f64::min);
                    let dynamic = discs
                        .iter()
                        .map(|d| (d.position + d.velocity * t).distance(p) - r - d.radius)
                        .fold(f64::INFINITY, f64::min);
                    // Collisions late in the horizon are less certain: dynamic ones count
                    // only within the first second.
                    if stat < 0.02 || (dynamic < 0.05 && t <= 1.0) {
                        crashed = true;
                        break;
                    }
                    clearance = clearance.min(stat).min(dynamic + 0.1);
                    let c = self.cost_to_go(p) + 0.15 * t;
                    if c < best_here {
                        best_here = c;
                    }
                    if p.distance(self.goal) <= map.goal_spec.tolerance * 0.5 {
                        break;
                    }
                    pose = next;
                }
                if crashed {
                    continue;
                }
                let score = best_here - 0.3 * clearance.min(0.4);
                if score < best.0 {
                    best = (score, cmd);
                }
            }
        }
        if best.0.is_infinite() {
            // Every move collides soon: turn on the spot, away from the nearest disc.
            let omega = if world.heading_error() >= 0.0 { limits.omega_max } else { -limits.omega_max };
            return Command { v: limits.v_min.max(0.0), omega };
        }
        best.1
    }
}
