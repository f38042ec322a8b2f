//! ORCA half-plane construction (the first two thirds of RVO2's `computeNewVelocity`).
//!
//! A [`Line`] is a directed line in velocity space; the permitted half-plane lies on its
//! left. Obstacle lines are built first (full responsibility, `time_horizon_obst`), in
//! obstacle-neighbour order, then agent lines (responsibility 0.5, `time_horizon`, or the
//! time step when the agents already overlap), in agent-neighbour order. The operation
//! order of every expression follows RVO2 so that the float32 results agree bit for bit:
//! for instance `radius * inv_time_horizon_obst * unit_w` multiplies the two scalars first,
//! and every `vector / scalar` goes through a rounded reciprocal.

use crate::neighbors::NeighborList;
use crate::obstacle_vertex::ObstacleVertex;
use crate::params::AgentState;
use crate::vector::{RVO_EPSILON, Vector2, det, sqr};

/// A directed line `point + t * direction`; the half-plane on its left is permitted.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Line {
    /// A point on the line.
    pub point: Vector2,
    /// The line's unit direction.
    pub direction: Vector2,
}

/// RVO2's leg directions from an agent to a vertex at `rel` with squared distance
/// `dist_sq` and tangent length `leg`: `(left, right)`.
#[inline]
fn legs(rel: Vector2, leg: f32, radius: f32, dist_sq: f32) -> (Vector2, Vector2) {
    let left = Vector2::new(rel.x * leg - rel.y * radius, rel.x * radius + rel.y * leg) / dist_sq;
    let right = Vector2::new(rel.x * leg + rel.y * radius, -rel.x * radius + rel.y * leg) / dist_sq;
    (left, right)
}

/// Appends the ORCA lines of every obstacle neighbour of `agent` to `lines`.
// The comparisons stay in RVO2's literal form: `!(0.0..=1.0).contains(&t)` would turn a
// NaN `t` into `true` where `t < 0.0 || t > 1.0` gives `false`.
#[allow(clippy::manual_range_contains)]
pub(crate) fn add_obstacle_lines(
    agent: &AgentState,
    vertices: &[ObstacleVertex],
    neighbors: &NeighborList,
    lines: &mut Vec<Line>,
) {
    let position = agent.position;
    let velocity = agent.velocity;
    let radius = agent.params.radius;
    let inv_time_horizon_obst = 1.0 / agent.params.time_horizon_obst;

    for &(_, first) in neighbors {
        let mut obstacle1 = first;
        let mut obstacle2 = vertices[first].next;
        let relative_position1 = vertices[obstacle1].point - position;
        let relative_position2 = vertices[obstacle2].point - position;

        // Skip the obstacle if its velocity obstacle is already covered by earlier lines.
        let already_covered = lines.iter().any(|l| {
            det(
                inv_time_horizon_obst * relative_position1 - l.point,
                l.direction,
            ) - inv_time_horizon_obst * radius
                >= -RVO_EPSILON
                && det(
                    inv_time_horizon_obst * relative_position2 - l.point,
                    l.direction,
                ) - inv_time_horizon_obst * radius
                    >= -RVO_EPSILON
        });
        if already_covered {
            continue;
        }

        let dist_sq1 = relative_position1.abs_sq();
        let dist_sq2 = relative_position2.abs_sq();
        let radius_sq = sqr(radius);
        let obstacle_vector = vertices[obstacle2].point - vertices[obstacle1].point;
        let s = (-relative_position1 * obstacle_vector) / obstacle_vector.abs_sq();
        let dist_sq_line = (-relative_position1 - s * obstacle_vector).abs_sq();

        if s < 0.0 && dist_sq1 <= radius_sq {
            // Collision with the left vertex; ignored if non-convex.
            if vertices[obstacle1].is_convex {
                lines.push(Line {
                    point: Vector2::ZERO,
                    direction: Vector2::new(-relative_position1.y, relative_position1.x)
                        .normalize(),
                });
            }
            continue;
        } else if s > 1.0 && dist_sq2 <= radius_sq {
            // Collision with the right vertex; ignored if non-convex or if the next edge
            // takes care of it.
            if vertices[obstacle2].is_convex
                && det(relative_position2, vertices[obstacle2].unit_dir) >= 0.0
            {
                lines.push(Line {
                    point: Vector2::ZERO,
                    direction: Vector2::new(-relative_position2.y, relative_position2.x)
                        .normalize(),
                });
            }
            continue;
        } else if s >= 0.0 && s < 1.0 && dist_sq_line <= radius_sq {
            // Collision with the edge itself.
            lines.push(Line {
                point: Vector2::ZERO,
                direction: -vertices[obstacle1].unit_dir,
            });
            continue;
        }

        // No collision: compute the legs. Viewed obliquely, both legs can come from one
        // vertex; at a non-convex vertex the leg extends the cut-off line.
        let mut left_leg_direction;
        let mut right_leg_direction;
        if s < 0.0 && dist_sq_line <= radius_sq {
            // The left vertex defines the velocity obstacle.
            if !vertices[obstacle1].is_convex {
                continue;
            }
            obstacle2 = obstacle1;
            let leg1 = (dist_sq1 - radius_sq).sqrt();
            (left_leg_direction, right_leg_direction) =
                legs(relative_position1, leg1, radius, dist_sq1);
        } else if s > 1.0 && dist_sq_line <= radius_sq {
            // The right vertex defines the velocity obstacle.
            if !vertices[obstacle2].is_convex {
                continue;
            }
            obstacle1 = obstacle2;
            let leg2 = (dist_sq2 - radius_sq).sqrt();
            (left_leg_direction, right_leg_direction) =
                legs(relative_position2, leg2, radius, dist_sq2);
        } else {
            // The usual situation.
            if vertices[obstacle1].is_convex {
                let leg1 = (dist_sq1 - radius_sq).sqrt();
                left_leg_direction = legs(relative_position1, leg1, radius, dist_sq1).0;
            } else {
                left_leg_direction = -vertices[obstacle1].unit_dir;
            }
            if vertices[obstacle2].is_convex {
                let leg2 = (dist_sq2 - radius_sq).sqrt();
                right_leg_direction = legs(relative_position2, leg2, radius, dist_sq2).1;
            } else {
                right_leg_direction = vertices[obstacle1].unit_dir;
            }
        }

        // A leg never points into the neighbouring edge at a convex vertex: take that
        // edge's cut-off line instead, and add no constraint if the velocity projects on
        // such a "foreign" leg.
        let v1 = vertices[obstacle1];
        let v2 = vertices[obstacle2];
        let left_neighbor = vertices[v1.prev];
        let mut is_left_leg_foreign = false;
        let mut is_right_leg_foreign = false;
        if v1.is_convex && det(left_leg_direction, -left_neighbor.unit_dir) >= 0.0 {
            left_leg_direction = -left_neighbor.unit_dir;
            is_left_leg_foreign = true;
        }
        if v2.is_convex && det(right_leg_direction, v2.unit_dir) <= 0.0 {
            right_leg_direction = v2.unit_dir;
            is_right_leg_foreign = true;
        }

        // Cut-off centres.
        let left_cutoff = inv_time_horizon_obst * (v1.point - position);
        let right_cutoff = inv_time_horizon_obst * (v2.point - position);
        let cutoff_vec = right_cutoff - left_cutoff;
        let same_vertex = obstacle1 == obstacle2;

        // Project the current velocity on the velocity obstacle.
        let t = if same_vertex {
            0.5
        } else {
            ((velocity - left_cutoff) * cutoff_vec) / cutoff_vec.abs_sq()
        };
        let t_left = (velocity - left_cutoff) * left_leg_direction;
        let t_right = (velocity - right_cutoff) * right_leg_direction;

        if (t < 0.0 && t_left < 0.0) || (same_vertex && t_left < 0.0 && t_right < 0.0) {
            // Project on the left cut-off circle.
            let unit_w = (velocity - left_cutoff).normalize();
            lines.push(Line {
                direction: Vector2::new(unit_w.y, -unit_w.x),
                point: left_cutoff + radius * inv_time_horizon_obst * unit_w,
            });
            continue;
        } else if t > 1.0 && t_right < 0.0 {
            // Project on the right cut-off circle.
            let unit_w = (velocity - right_cutoff).normalize();
            lines.push(Line {
                direction: Vector2::new(unit_w.y, -unit_w.x),
                point: right_cutoff + radius * inv_time_horizon_obst * unit_w,
            });
            continue;
        }

        // Project on the left leg, the right leg or the cut-off line, whichever is closest.
        let dist_sq_cutoff = if t < 0.0 || t > 1.0 || same_vertex {
            f32::INFINITY
        } else {
            (velocity - (left_cutoff + t * cutoff_vec)).abs_sq()
        };
        let dist_sq_left = if t_left < 0.0 {
            f32::INFINITY
        } else {
            (velocity - (left_cutoff + t_left * left_leg_direction)).abs_sq()
        };
        let dist_sq_right = if t_right < 0.0 {
            f32::INFINITY
        } else {
            (velocity - (right_cutoff + t_right * right_leg_direction)).abs_sq()
        };

        let offset = |direction: Vector2| {
            radius * inv_time_horizon_obst * Vector2::new(-direction.y, direction.x)
        };
        if dist_sq_cutoff <= dist_sq_left && dist_sq_cutoff <= dist_sq_right {
            // Project on the cut-off line.
            let direction = -v1.unit_dir;
            lines.push(Line {
                direction,
                point: left_cutoff + offset(direction),
            });
        } else if dist_sq_left <= dist_sq_right {
            // Project on the left leg.
            if is_left_leg_foreign {
                continue;
            }
            let direction = left_leg_direction;
            lines.push(Line {
                direction,
                point: left_cutoff + offset(direction),
            });
        } else {
            // Project on the right leg.
            if is_right_leg_foreign {
                continue;
            }
            let direction = -right_leg_direction;
            lines.push(Line {
                direction,
                point: right_cutoff + offset(direction),
            });
        }
    }
}

/// Appends the ORCA lines of every agent neighbour of `agent` (reciprocal, 0.5 each).
pub(crate) fn add_agent_lines(
    agent: &AgentState,
    agents: &[AgentState],
    neighbors: &NeighborList,
    time_step: f32,
    lines: &mut Vec<Line>,
) {
    let position = agent.position;
    let velocity = agent.velocity;
    let radius = agent.params.radius;
    let inv_time_horizon = 1.0 / agent.params.time_horizon;

    for &(_, other_index) in neighbors {
        let other = &agents[other_index];
        let relative_position = other.position - position;
        let relative_velocity = velocity - other.velocity;
        let dist_sq = relative_position.abs_sq();
        let combined_radius = radius + other.params.radius;
        let combined_radius_sq = sqr(combined_radius);

        let direction;
        let u;
        if dist_sq > combined_radius_sq {
            // No collision. `w` runs from the cut-off centre to the relative velocity.
            let w = relative_velocity - inv_time_horizon * relative_position;
            let w_length_sq = w.abs_sq();
            let dot_product1 = w * relative_position;
            if dot_product1 < 0.0 && sqr(dot_product1) > combined_radius_sq * w_length_sq {
                // Project on the cut-off circle.
                let w_length = w_length_sq.sqrt();
                let unit_w = w / w_length;
                direction = Vector2::new(unit_w.y, -unit_w.x);
                u = (combined_radius * inv_time_horizon - w_length) * unit_w;
            } else {
                // Project on the legs.
                let leg = (dist_sq - combined_radius_sq).sqrt();
                let rp = relative_position;
                if det(relative_position, w) > 0.0 {
                    // Left leg.
                    direction = Vector2::new(
                        rp.x * leg - rp.y * combined_radius,
                        rp.x * combined_radius + rp.y * leg,
                    ) / dist_sq;
                } else {
                    // Right leg.
                    direction = -Vector2::new(
                        rp.x * leg + rp.y * combined_radius,
                        -rp.x * combined_radius + rp.y * leg,
                    ) / dist_sq;
                }
                let dot_product2 = relative_velocity * direction;
                u = dot_product2 * direction - relative_velocity;
            }
        } else {
            // Collision: project on the cut-off circle of time `time_step`.
            let inv_time_step = 1.0 / time_step;
            let w = relative_velocity - inv_time_step * relative_position;
            let w_length = w.abs();
            let unit_w = w / w_length;
            direction = Vector2::new(unit_w.y, -unit_w.x);
            u = (combined_radius * inv_time_step - w_length) * unit_w;
        }
        lines.push(Line {
            point: velocity + 0.5 * u,
            direction,
        });
    }
}
