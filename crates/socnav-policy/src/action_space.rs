//! CrowdNav's discrete robot action spaces, shared by the value-network policies.
//!
//! Holonomic: stop, then 16 headings k·pi/8 times 5 exponentially spaced speeds
//! (e^((i+1)/5) - 1) / (e - 1) · v_pref — 81 actions, rotation-major, speed-minor.
//! Unicycle: the same 5 speeds times 16 rotations linspace(-pi/4, pi/4, 16), plus stop.

use socnav_sim::Action;
use std::f64::consts::PI;

/// Number of speeds CrowdNav samples.
pub const SPEED_SAMPLES: usize = 5;
/// Number of headings / rotations CrowdNav samples.
pub const ROTATION_SAMPLES: usize = 16;

/// The speeds `(e^((i+1)/5) - 1) / (e - 1) * v_pref`, i = 0..5.
pub fn speeds(v_pref: f64) -> [f64; SPEED_SAMPLES] {
    std::array::from_fn(|i| {
        (((i + 1) as f64 / SPEED_SAMPLES as f64).exp() - 1.0) / (1f64.exp() - 1.0) * v_pref
    })
}

/// The 81 holonomic actions; index 0 is stop.
pub fn holonomic(v_pref: f64) -> Vec<Action> {
    let mut actions = Vec::with_capacity(1 + SPEED_SAMPLES * ROTATION_SAMPLES);
    actions.push(Action::Holonomic { vx: 0.0, vy: 0.0 });
    let speeds = speeds(v_pref);
    for k in 0..ROTATION_SAMPLES {
        let rotation = k as f64 * 2.0 * PI / ROTATION_SAMPLES as f64;
        for &speed in &speeds {
            actions.push(Action::Holonomic {
                vx: speed * rotation.cos(),
                vy: speed * rotation.sin(),
            });
        }
    }
    actions
}

/// The 81 unicycle actions; index 0 is stop; rotations span [-max_rotation, max_rotation].
pub fn unicycle(v_pref: f64, max_rotation: f64) -> Vec<Action> {
    let mut actions = Vec::with_capacity(1 + SPEED_SAMPLES * ROTATION_SAMPLES);
    actions.push(Action::Unicycle { v: 0.0, r: 0.0 });
    let speeds = speeds(v_pref);
    let n = ROTATION_SAMPLES - 1;
    for k in 0..ROTATION_SAMPLES {
        let r = -max_rotation + 2.0 * max_rotation * k as f64 / n as f64;
        for &speed in &speeds {
            actions.push(Action::Unicycle { v: speed, r });
        }
    }
    actions
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds_match_crowdnav_values() {
        let expected = [0.128851, 0.286231, 0.478454, 0.713236, 1.0];
        for (s, e) in speeds(1.0).iter().zip(expected) {
            assert!((s - e).abs() < 1e-6, "{s} vs {e}");
        }
    }

    #[test]
    fn holonomic_space_has_81_actions_stop_first_rotation_major() {
        let a = holonomic(1.0);
        assert_eq!(a.len(), 81);
        assert_eq!(a[0], Action::Holonomic { vx: 0.0, vy: 0.0 });
        // index 1..=5: heading 0, increasing speed; index 6: heading pi/8, slowest speed
        match (a[5], a[6]) {
            (Action::Holonomic { vx, vy }, Action::Holonomic { vx: x6, vy: y6 }) => {
                assert!((vx - 1.0).abs() < 1e-12 && vy.abs() < 1e-12);
                assert!((y6.atan2(x6) - PI / 8.0).abs() < 1e-12);
            }
            _ => unreachable!(),
        }
    }

    #[test]
    fn unicycle_space_spans_rotation_limits() {
        let a = unicycle(1.0, PI / 4.0);
        assert_eq!(a.len(), 81);
        assert_eq!(
            a[1],
            Action::Unicycle {
                v: speeds(1.0)[0],
                r: -PI / 4.0
            }
        );
        match a[80] {
            Action::Unicycle { v, r } => {
                assert!((v - 1.0).abs() < 1e-12 && (r - PI / 4.0).abs() < 1e-12)
            }
            _ => unreachable!(),
        }
    }
}
