//! Dynamic obstacles: discs that move on straight lines and bounce off walls and static
//! obstacles, discs looping through waypoints, and ORCA agents (RVO2 semantics, through
//! `socnav-orca`) that walk between random points and avoid each other, the static
//! obstacles and the robot. Every episode re-samples them from the episode's seed.

use crate::aabb::Aabb;
use crate::free_space::clear_of_static;
use crate::map::{DynamicSpec, GoalMap};
use crate::raycast::disc_overlaps_polygon;
use socnav_orca::{AgentParams, AgentState, Simulator, Vector2};
use socnav_sim::{NumpyRandom, Vec2};

/// How one disc moves.
#[derive(Clone, Debug, PartialEq)]
enum Motion {
    Linear,
    Waypoints {
        points: Vec<Vec2>,
        next: usize,
        speed: f64,
    },
    Orca {
        agent: usize,
        region: Aabb,
        goal: Vec2,
        speed: f64,
    },
}

/// One moving disc.
#[derive(Clone, Debug, PartialEq)]
pub struct MovingDisc {
    /// Centre, metres.
    pub position: Vec2,
    /// Velocity, m/s.
    pub velocity: Vec2,
    /// Radius, metres.
    pub radius: f64,
    motion: Motion,
}

/// All dynamic obstacles of an episode.
#[derive(Clone, Debug)]
pub struct DynamicObstacles {
    discs: Vec<MovingDisc>,
    orca: Option<Simulator>,
}

fn uniform_in(rng: &mut NumpyRandom, b: Aabb) -> Vec2 {
    Vec2::new(rng.uniform(b.min.x, b.max.x), rng.uniform(b.min.y, b.max.y))
}

/// A uniform spot of `region` where a disc of `radius` is free ([`free_spot`]), drawn up
/// to 200 times. When none of the draws is free (a box crowded by its own discs, the
/// start/goal keep-clear zones or a narrow free strip), [`roomiest_spot`] picks one
/// instead: a crowded box then gets a disc that may touch another, never one inside a wall.
fn sample_free_spot(
    map: &GoalMap,
    rng: &mut NumpyRandom,
    region: Aabb,
    radius: f64,
    keep_clear: &[(Vec2, f64)],
    discs: &[MovingDisc],
) -> Vec2 {
    let mut p = region.center();
    for _ in 0..200 {
        p = uniform_in(rng, region);
        if free_spot(map, p, radius, keep_clear, discs) {
            return p;
        }
    }
    roomiest_spot(map, region, radius, keep_clear, discs).unwrap_or(p)
}

/// The lattice point of `region` clear of the walls and static obstacles with the most
/// room to the keep-clear zones and the discs placed so far (the largest of the smallest
/// gaps; the first such point on ties), `None` when no point is clear of the static
/// obstacles (a loaded map always has one: [`crate::free_space::region_has_room`]). Deterministic, so it
/// draws nothing from the episode's generator.
fn roomiest_spot(
    map: &GoalMap,
    region: Aabb,
    r: f64,
    keep_clear: &[(Vec2, f64)],
    placed: &[MovingDisc],
) -> Option<Vec2> {
    let gap = |p: Vec2| {
        let zones = keep_clear.iter().map(|(c, d)| p.distance(*c) - r - d);
        let discs = placed.iter().map(|o| p.distance(o.position) - r - o.radius);
        zones.chain(discs).fold(f64::INFINITY, f64::min)
    };
    let mut best: Option<(Vec2, f64)> = None;
    for p in crate::free_space::lattice(region)
        .filter(|p| clear_of_static(map.bounds, &map.polygons, *p, r))
    {
        let g = gap(p);
        if best.is_none_or(|(_, b)| g > b) {
            best = Some((p, g));
        }
    }
    best.map(|(p, _)| p)
}

fn free_spot(
    map: &GoalMap,
    p: Vec2,
    r: f64,
    keep_clear: &[(Vec2, f64)],
    placed: &[MovingDisc],
) -> bool {
    clear_of_static(map.bounds, &map.polygons, p, r)
        && keep_clear.iter().all(|(c, d)| p.distance(*c) > r + d)
        && placed.iter().all(|o| p.distance(o.position) > r + o.radius)
}

impl DynamicObstacles {
    /// Samples the map's dynamic obstacles, keeping each at least `clear` (centre, extra
    /// distance) away from the given points (the robot's start and the goal).
    pub fn sample(
        map: &GoalMap,
        rng: &mut NumpyRandom,
        keep_clear: &[(Vec2, f64)],
        time_step: f64,
    ) -> Self {
        let mut discs: Vec<MovingDisc> = Vec::new();
        let mut orca_agents = Vec::new();
        for spec in &map.dynamic {
            match spec {
                DynamicSpec::Linear {
                    count,
                    radius,
                    speed,
                    min,
                    max,
                } => {
                    let region = Aabb::from_spec(*min, *max);
                    for _ in 0..*count {
                        let p = sample_free_spot(map, rng, region, *radius, keep_clear, &discs);
                        let heading = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
                        let s = rng.uniform(speed[0], speed[1]);
                        discs.push(MovingDisc {
                            position: p,
                            velocity: Vec2::new(heading.cos(), heading.sin()) * s,
                            radius: *radius,
                            motion: Motion::Linear,
                        });
                    }
                }
                DynamicSpec::Waypoints {
                    radius,
                    speed,
                    waypoints,
                } => {
                    let points: Vec<Vec2> =
                        waypoints.iter().map(|w| Vec2::new(w[0], w[1])).collect();
                    let seg = rng.below(points.len() as u64) as usize;
                    let f = rng.uniform(0.0, 1.0);
                    let next = (seg + 1) % points.len();
                    let p = points[seg] + (points[next] - points[seg]) * f;
                    discs.push(MovingDisc {
                        position: p,
                        velocity: Vec2::ZERO,
                        radius: *radius,
                        motion: Motion::Waypoints {
                            points,
                            next,
                            speed: *speed,
                        },
                    });
                }
                DynamicSpec::Orca {
                    count,
                    radius,
                    speed,
                    min,
                    max,
                } => {
                    let region = Aabb::from_spec(*min, *max);
                    for _ in 0..*count {
                        let p = sample_free_spot(map, rng, region, *radius, keep_clear, &discs);
                        let goal = uniform_in(rng, region);
                        orca_agents.push(discs.len());
                        discs.push(MovingDisc {
                            position: p,
                            velocity: Vec2::ZERO,
                            radius: *radius,
                            motion: Motion::Orca {
                                agent: 0,
                                region,
                                goal,
                                speed: *speed,
                            },
                        });
                    }
                }
            }
        }
        let orca = (!orca_agents.is_empty()).then(|| {
            let mut sim = Simulator::new(time_step as f32);
            for poly in &map.polygons {
                let verts: Vec<Vector2> = poly.iter().map(|v| v.to_orca()).collect();
                // Validated maps hold counter-clockwise simple polygons, which RVO2 accepts.
                let _ = sim.add_obstacle(&verts);
            }
            sim.process_obstacles();
            // Agent 0 stands for the robot: placed each step, its own solution unused.
            let robot = AgentParams {
                radius: map.robot.radius as f32,
                max_speed: map.robot.v_max as f32,
                ..orca_params(0.0, 0.0)
            };
            sim.add_agent(AgentState::new(Vector2::new(0.0, 0.0), robot));
            for &k in &orca_agents {
                let d = &mut discs[k];
                if let Motion::Orca { agent, speed, .. } = &mut d.motion {
                    *agent = sim.add_agent(AgentState::new(
                        d.position.to_orca(),
                        orca_params(d.radius, *speed),
                    ));
                }
            }
            sim
        });
        Self { discs, orca }
    }

    /// The discs.
    pub fn discs(&self) -> &[MovingDisc] {
        &self.discs
    }

    /// Advances every disc by `dt`; `robot` (position, velocity) is what ORCA agents see.
    pub fn step(&mut self, map: &GoalMap, dt: f64, robot: (Vec2, Vec2), rng: &mut NumpyRandom) {
        if let Some(sim) = &mut self.orca {
            let r = sim.agent_mut(0);
            r.position = robot.0.to_orca();
            r.velocity = robot.1.to_orca();
            r.pref_velocity = robot.1.to_orca();
            for d in &mut self.discs {
                if let Motion::Orca {
                    agent,
                    region,
                    goal,
                    speed,
                } = &mut d.motion
                {
                    if d.position.distance(*goal) < 0.3 {
                        *goal = uniform_in(rng, *region);
                    }
                    let to = *goal - d.position;
                    let n = to.norm();
                    let pref = if n > 1e-9 {
                        to * (speed.min(n / dt) / n)
                    } else {
                        Vec2::ZERO
                    };
                    sim.agent_mut(*agent).pref_velocity = pref.to_orca();
                }
            }
            sim.compute_new_velocities();
        }
        for d in &mut self.discs {
            match &mut d.motion {
                Motion::Linear => {
                    let b = map.bounds;
                    let next = d.position + d.velocity * dt;
                    if next.x - d.radius < b.min.x || next.x + d.radius > b.max.x {
                        d.velocity.x = -d.velocity.x;
                    }
                    if next.y - d.radius < b.min.y || next.y + d.radius > b.max.y {
                        d.velocity.y = -d.velocity.y;
                    }
                    let next = d.position + d.velocity * dt;
                    if map
                        .polygons
                        .iter()
                        .any(|p| disc_overlaps_polygon(next, d.radius, p))
                    {
                        d.velocity = -d.velocity;
                    }
                    let next = d.position + d.velocity * dt;
                    // Stay put when boxed in (both directions blocked) rather than tunnel.
                    if !map
                        .polygons
                        .iter()
                        .any(|p| disc_overlaps_polygon(next, d.radius, p))
                    {
                        d.position = next;
                    }
                }
                Motion::Waypoints {
                    points,
                    next,
                    speed,
                } => {
                    let mut left = *speed * dt;
                    let start = d.position;
                    while left > 0.0 {
                        let to = points[*next] - d.position;
                        let n = to.norm();
                        if n <= left {
                            d.position = points[*next];
                            left -= n;
                            *next = (*next + 1) % points.len();
                            if n == 0.0 && left > 0.0 && points.iter().all(|p| *p == points[0]) {
                                break;
                            }
                        } else {
                            d.position = d.position + to * (left / n);
                            left = 0.0;
                        }
                    }
                    d.velocity = (d.position - start) * (1.0 / dt);
                }
                Motion::Orca { agent, .. } => {
                    if let Some(sim) = &self.orca {
                        let v = Vec2::from_orca(sim.new_velocity(*agent));
                        d.velocity = v;
                        d.position = d.position + v * dt;
                    }
                }
            }
        }
        if let Some(sim) = &mut self.orca {
            for d in &self.discs {
                if let Motion::Orca { agent, .. } = d.motion {
                    let a = sim.agent_mut(agent);
                    a.position = d.position.to_orca();
                    a.velocity = d.velocity.to_orca();
                }
            }
        }
    }
}

fn orca_params(radius: f64, speed: f64) -> AgentParams {
    AgentParams {
        neighbor_dist: 5.0,
        max_neighbors: 10,
        time_horizon: 3.0,
        time_horizon_obst: 2.0,
        radius: radius as f32,
        max_speed: speed as f32,
    }
}
