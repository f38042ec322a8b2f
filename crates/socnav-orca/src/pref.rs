//! The CrowdNav / golden-data preferred-velocity rule, in float32.
//!
//! CrowdNav's ORCA agents head for their goal at unit speed and slow down within 1 m of
//! it. The golden rollouts compute this in float32 with *true* divisions (not RVO2's
//! reciprocal form), so this helper does the same; it lives in the ORCA crate so every
//! user of the solver gets exactly the values the reference used.

use crate::vector::Vector2;

/// `d = goal - position`; `d / |d|` (two true float32 divisions) if `|d| > 1`, else `d`.
///
/// A pref velocity of `(0, 0)` arises only when the agent is exactly on its goal.
#[inline]
pub fn preferred_velocity(position: Vector2, goal: Vector2) -> Vector2 {
    let d = goal - position;
    let len = (d.x * d.x + d.y * d.y).sqrt();
    if len > 1.0 {
        Vector2::new(d.x / len, d.y / len)
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_speed_far_away_and_slowing_down_near_the_goal() {
        let p = preferred_velocity(Vector2::new(0.0, 0.0), Vector2::new(3.0, 4.0));
        assert_eq!(p, Vector2::new(0.6, 0.8));
        let q = preferred_velocity(Vector2::new(1.0, 1.0), Vector2::new(1.5, 1.0));
        assert_eq!(q, Vector2::new(0.5, 0.0));
        let z = preferred_velocity(Vector2::new(1.0, 1.0), Vector2::new(1.0, 1.0));
        assert_eq!(z, Vector2::ZERO);
    }
}
