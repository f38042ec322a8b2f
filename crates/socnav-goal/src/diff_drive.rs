//! Differential-drive kinematics: a disc robot commanded by linear velocity `v` (m/s,
//! along its heading) and angular velocity `omega` (rad/s, counter-clockwise), both
//! clamped to limits, integrated exactly along the arc it drives during one step.

use serde::{Deserialize, Serialize};
use socnav_sim::Vec2;

/// Position and heading of the robot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Centre of the robot's disc, metres.
    pub position: Vec2,
    /// Heading, radians, in (-pi, pi].
    pub heading: f64,
}

/// A velocity command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Command {
    /// Linear velocity, m/s.
    pub v: f64,
    /// Angular velocity, rad/s (positive turns left).
    pub omega: f64,
}

/// Velocity limits of the drive.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveLimits {
    /// Smallest linear velocity (0: the robot never reverses), m/s.
    pub v_min: f64,
    /// Largest linear velocity, m/s.
    pub v_max: f64,
    /// Largest |omega|, rad/s.
    pub omega_max: f64,
}

impl Default for DriveLimits {
    /// 0..1 m/s (a small indoor base such as the paper's AmigoBot drives well below 1 m/s;
    /// 1 m/s keeps episodes short) and 2 rad/s.
    fn default() -> Self {
        Self {
            v_min: 0.0,
            v_max: 1.0,
            omega_max: 2.0,
        }
    }
}

impl DriveLimits {
    /// The command clamped to the limits (NaN components become 0).
    pub fn clamp(&self, cmd: Command) -> Command {
        let fix = |x: f64| if x.is_nan() { 0.0 } else { x };
        Command {
            v: fix(cmd.v).clamp(self.v_min, self.v_max),
            omega: fix(cmd.omega).clamp(-self.omega_max, self.omega_max),
        }
    }
}

/// Wraps an angle into (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

/// The pose after driving `cmd` (already clamped) for `dt` seconds: an exact circular arc,
/// or a straight line when `omega` is (nearly) zero.
pub fn integrate(pose: Pose, cmd: Command, dt: f64) -> Pose {
    let th = pose.heading;
    let dth = cmd.omega * dt;
    let delta = if cmd.omega.abs() < 1e-9 {
        Vec2::new(th.cos(), th.sin()) * (cmd.v * dt)
    } else {
        let r = cmd.v / cmd.omega;
        Vec2::new(
            r * ((th + dth).sin() - th.sin()),
            -r * ((th + dth).cos() - th.cos()),
        )
    };
    Pose {
        position: pose.position + delta,
        heading: wrap_angle(th + dth),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn straight_drive_moves_v_dt_along_heading() {
        let p = integrate(
            Pose {
                position: Vec2::ZERO,
                heading: PI / 2.0,
            },
            Command { v: 1.0, omega: 0.0 },
            0.5,
        );
        assert!((p.position.x).abs() < 1e-12 && (p.position.y - 0.5).abs() < 1e-12);
    }

    #[test]
    fn half_circle_arc_ends_at_diameter() {
        // v = 1, omega = 1 -> radius 1; after pi seconds the robot is 2 m to its left.
        let p = integrate(Pose::default(), Command { v: 1.0, omega: 1.0 }, PI);
        assert!(p.position.x.abs() < 1e-9 && (p.position.y - 2.0).abs() < 1e-9);
        assert!((p.heading.abs() - PI).abs() < 1e-9);
    }

    #[test]
    fn clamp_respects_limits_and_removes_nan() {
        let l = DriveLimits::default();
        let c = l.clamp(Command {
            v: 5.0,
            omega: f64::NAN,
        });
        assert_eq!(c, Command { v: 1.0, omega: 0.0 });
        assert_eq!(
            l.clamp(Command {
                v: -1.0,
                omega: -9.0
            })
            .omega,
            -2.0
        );
    }

    #[test]
    fn wrap_angle_maps_into_half_open_interval() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI / 2.0 - 2.0 * PI) + PI / 2.0).abs() < 1e-12);
    }
}
