//! RVO2's incremental linear programs over ORCA half-planes (`linearProgram1/2/3`).
//!
//! - [`linear_program1`] optimises on one line, bounded by the speed disc and the lines
//!   before it;
//! - [`linear_program2`] is the randomised-incremental 2-D LP in *fixed* line order: the
//!   point closest to the preferred velocity (or, in direction mode, the extreme point in a
//!   direction) inside the disc and all half-planes; it returns the index of the first line
//!   it could not satisfy (`lines.len()` on success);
//! - [`linear_program3`] is the 3-D fallback: obstacle lines stay hard, and the largest
//!   violation of the agent lines (from the failing one on) is minimised.
//!
//! Every comparison, tolerance (`RVO_EPSILON` = 1e-5) and expression order follows RVO2.
//! `linear_program3` keeps its projected-line buffer in a caller-owned `Vec` instead of
//! allocating one per violated line.

use crate::lines::Line;
use crate::vector::{RVO_EPSILON, Vector2, det, sqr, std_max, std_min};

/// Solves the 1-D problem on line `line_no`; writes `result` and returns `true` when
/// feasible, returns `false` (leaving `result` untouched) otherwise.
pub(crate) fn linear_program1(
    lines: &[Line],
    line_no: usize,
    radius: f32,
    opt_velocity: Vector2,
    direction_opt: bool,
    result: &mut Vector2,
) -> bool {
    let line = lines[line_no];
    let dot_product = line.point * line.direction;
    let discriminant = sqr(dot_product) + sqr(radius) - line.point.abs_sq();
    if discriminant < 0.0 {
        // The speed disc fully invalidates this line.
        return false;
    }
    let sqrt_discriminant = discriminant.sqrt();
    let mut t_left = -dot_product - sqrt_discriminant;
    let mut t_right = -dot_product + sqrt_discriminant;

    for other in &lines[..line_no] {
        let denominator = det(line.direction, other.direction);
        let numerator = det(other.direction, line.point - other.point);
        if denominator.abs() <= RVO_EPSILON {
            // (Almost) parallel lines.
            if numerator < 0.0 {
                return false;
            }
            continue;
        }
        let t = numerator / denominator;
        if denominator >= 0.0 {
            // The other line bounds this one on the right.
            t_right = std_min(t_right, t);
        } else {
            // The other line bounds this one on the left.
            t_left = std_max(t_left, t);
        }
        if t_left > t_right {
            return false;
        }
    }

    if direction_opt {
        // Optimise a direction: take the extreme point.
        if opt_velocity * line.direction > 0.0 {
            *result = line.point + t_right * line.direction;
        } else {
            *result = line.point + t_left * line.direction;
        }
    } else {
        // Optimise the closest point.
        let t = line.direction * (opt_velocity - line.point);
        if t < t_left {
            *result = line.point + t_left * line.direction;
        } else if t > t_right {
            *result = line.point + t_right * line.direction;
        } else {
            *result = line.point + t * line.direction;
        }
    }
    true
}

/// Solves the 2-D problem; returns the index of the first infeasible line, or
/// `lines.len()` when every line is satisfied. On failure `result` holds the optimum of
/// the lines before the failing one.
pub(crate) fn linear_program2(
    lines: &[Line],
    radius: f32,
    opt_velocity: Vector2,
    direction_opt: bool,
    result: &mut Vector2,
) -> usize {
    if direction_opt {
        // `opt_velocity` is a unit direction here.
        *result = opt_velocity * radius;
    } else if opt_velocity.abs_sq() > sqr(radius) {
        // Closest point, preferred velocity outside the disc.
        *result = opt_velocity.normalize() * radius;
    } else {
        // Closest point, preferred velocity inside the disc.
        *result = opt_velocity;
    }

    for (i, line) in lines.iter().enumerate() {
        if det(line.direction, line.point - *result) > 0.0 {
            // The result violates line i: re-optimise on it.
            let temp_result = *result;
            if !linear_program1(lines, i, radius, opt_velocity, direction_opt, result) {
                *result = temp_result;
                return i;
            }
        }
    }
    lines.len()
}

/// The 3-D fallback from line `begin_line` on, keeping the first `num_obst_lines` lines
/// hard. `proj_lines` is scratch space (cleared and refilled as needed).
pub(crate) fn linear_program3(
    lines: &[Line],
    num_obst_lines: usize,
    begin_line: usize,
    radius: f32,
    result: &mut Vector2,
    proj_lines: &mut Vec<Line>,
) {
    let mut distance = 0.0f32;
    for i in begin_line..lines.len() {
        let line_i = lines[i];
        if det(line_i.direction, line_i.point - *result) > distance {
            // The result violates line i by more than the current minimum violation.
            proj_lines.clear();
            proj_lines.extend_from_slice(&lines[..num_obst_lines]);
            // When the failing line is an obstacle line (i < num_obst_lines), RVO2's loop
            // `for j in num_obst_lines..i` is empty; the slice must be empty too.
            for line_j in &lines[num_obst_lines.min(i)..i] {
                let determinant = det(line_i.direction, line_j.direction);
                let point = if determinant.abs() <= RVO_EPSILON {
                    // Parallel lines.
                    if line_i.direction * line_j.direction > 0.0 {
                        // Same direction: no new constraint.
                        continue;
                    }
                    // Opposite directions.
                    0.5 * (line_i.point + line_j.point)
                } else {
                    line_i.point
                        + (det(line_j.direction, line_i.point - line_j.point) / determinant)
                            * line_i.direction
                };
                proj_lines.push(Line {
                    point,
                    direction: (line_j.direction - line_i.direction).normalize(),
                });
            }

            let temp_result = *result;
            let opt = Vector2::new(-line_i.direction.y, line_i.direction.x);
            if linear_program2(proj_lines, radius, opt, true, result) < proj_lines.len() {
                // In principle impossible (the result is feasible by construction); a
                // floating-point failure keeps the current result, as RVO2 does.
                *result = temp_result;
            }
            distance = det(line_i.direction, line_i.point - *result);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fallback_from_an_infeasible_obstacle_line_does_not_panic() {
        // Two contradictory *obstacle* lines: LP2 fails on line 1 < num_obst_lines = 2.
        let lines = [line(0.0, 0.5, 1.0, 0.0), line(0.0, 0.2, -1.0, 0.0)];
        let mut r = Vector2::ZERO;
        let fail = linear_program2(&lines, 2.0, Vector2::ZERO, false, &mut r);
        assert_eq!(fail, 1);
        let mut scratch = Vec::new();
        linear_program3(&lines, 2, fail, 2.0, &mut r, &mut scratch);
        assert!(r.is_finite());
    }

    fn line(px: f32, py: f32, dx: f32, dy: f32) -> Line {
        Line {
            point: Vector2::new(px, py),
            direction: Vector2::new(dx, dy),
        }
    }

    #[test]
    fn no_lines_projects_pref_velocity_onto_the_disc() {
        let mut r = Vector2::ZERO;
        assert_eq!(
            linear_program2(&[], 1.0, Vector2::new(3.0, 4.0), false, &mut r),
            0
        );
        assert_eq!(r, Vector2::new(3.0, 4.0) / 5.0);
        assert_eq!(
            linear_program2(&[], 1.0, Vector2::new(0.3, 0.4), false, &mut r),
            0
        );
        assert_eq!(r, Vector2::new(0.3, 0.4));
    }

    #[test]
    fn single_half_plane_clips_to_its_line() {
        // Permitted: y >= 0.5 (line pointing -x has its left side at +y... check):
        // direction (1, 0): left side is +y; point (0, 0.5).
        let lines = [line(0.0, 0.5, 1.0, 0.0)];
        let mut r = Vector2::ZERO;
        assert_eq!(
            linear_program2(&lines, 2.0, Vector2::new(0.3, 0.0), false, &mut r),
            1
        );
        assert_eq!(r, Vector2::new(0.3, 0.5));
        // Pref already inside: unchanged.
        assert_eq!(
            linear_program2(&lines, 2.0, Vector2::new(0.3, 1.0), false, &mut r),
            1
        );
        assert_eq!(r, Vector2::new(0.3, 1.0));
    }

    #[test]
    fn line_outside_the_speed_disc_is_infeasible() {
        let lines = [line(0.0, 2.0, 1.0, 0.0)];
        let mut r = Vector2::ZERO;
        let mut out = Vector2::new(9.0, 9.0);
        assert!(!linear_program1(&lines, 0, 1.0, r, false, &mut out));
        assert_eq!(out, Vector2::new(9.0, 9.0));
        assert_eq!(
            linear_program2(&lines, 1.0, Vector2::ZERO, false, &mut r),
            0
        );
        assert_eq!(r, Vector2::ZERO);
    }

    #[test]
    fn two_half_planes_meet_at_their_corner() {
        // y >= 0.5 and x >= 0.25 (direction (0,-1) has +x on its left).
        let lines = [line(0.0, 0.5, 1.0, 0.0), line(0.25, 0.0, 0.0, -1.0)];
        let mut r = Vector2::ZERO;
        assert_eq!(
            linear_program2(&lines, 2.0, Vector2::ZERO, false, &mut r),
            2
        );
        assert_eq!(r, Vector2::new(0.25, 0.5));
    }

    #[test]
    fn opposite_parallel_lines_with_empty_gap_fail() {
        // y >= 0.5 and y <= 0.2: infeasible.
        let lines = [line(0.0, 0.5, 1.0, 0.0), line(0.0, 0.2, -1.0, 0.0)];
        let mut r = Vector2::ZERO;
        assert_eq!(
            linear_program2(&lines, 2.0, Vector2::ZERO, false, &mut r),
            1
        );
    }

    #[test]
    fn fallback_minimises_the_largest_violation() {
        // y >= 0.5 and y <= 0.2 as agent lines (no obstacle lines): the least-bad point
        // violates both by 0.15, i.e. y = 0.35.
        let lines = [line(0.0, 0.5, 1.0, 0.0), line(0.0, 0.2, -1.0, 0.0)];
        let mut r = Vector2::ZERO;
        let fail = linear_program2(&lines, 2.0, Vector2::ZERO, false, &mut r);
        let mut scratch = Vec::new();
        linear_program3(&lines, 0, fail, 2.0, &mut r, &mut scratch);
        assert!((r.y - 0.35).abs() < 1e-6, "{r:?}");
        assert!(r.abs() <= 2.0 + 1e-5);
    }

    #[test]
    fn fallback_keeps_obstacle_lines_hard() {
        // Obstacle line: y >= 0.5 (hard). Agent line: y <= 0.2. Result must keep y >= 0.5.
        let lines = [line(0.0, 0.5, 1.0, 0.0), line(0.0, 0.2, -1.0, 0.0)];
        let mut r = Vector2::ZERO;
        let fail = linear_program2(&lines, 2.0, Vector2::ZERO, false, &mut r);
        let mut scratch = Vec::new();
        linear_program3(&lines, 1, fail, 2.0, &mut r, &mut scratch);
        assert!(r.y >= 0.5 - 1e-6, "{r:?}");
    }
}
