//! Agent states and robot actions, in CrowdNav's vocabulary.
//!
//! [`FullState`] is what an agent knows about itself (position, velocity, radius, goal,
//! preferred speed, heading); [`ObservableState`] is what others can see of it. [`Action`]
//! is a robot command for either kinematics; the world resolves it to a velocity.

use crate::geometry::Vec2;
use serde::{Deserialize, Serialize};

/// Everything about one agent (CrowdNav's `FullState`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FullState {
    /// Position x, metres.
    pub px: f64,
    /// Position y, metres.
    pub py: f64,
    /// Velocity x, m/s.
    pub vx: f64,
    /// Velocity y, m/s.
    pub vy: f64,
    /// Body radius, metres.
    pub radius: f64,
    /// Goal x, metres.
    pub gx: f64,
    /// Goal y, metres.
    pub gy: f64,
    /// Preferred speed, m/s.
    pub v_pref: f64,
    /// Heading, radians.
    pub theta: f64,
}

impl FullState {
    /// Position vector.
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.px, self.py)
    }
    /// Velocity vector.
    pub fn velocity(&self) -> Vec2 {
        Vec2::new(self.vx, self.vy)
    }
    /// Goal vector.
    pub fn goal(&self) -> Vec2 {
        Vec2::new(self.gx, self.gy)
    }
    /// Distance from position to goal.
    pub fn goal_distance(&self) -> f64 {
        Vec2::new(self.px - self.gx, self.py - self.gy).norm()
    }
    /// True when the centre is within one radius of the goal (CrowdNav's `reached_destination`).
    pub fn reached_goal(&self) -> bool {
        self.goal_distance() < self.radius
    }
    /// What other agents can observe.
    pub fn observable(&self) -> ObservableState {
        ObservableState {
            px: self.px,
            py: self.py,
            vx: self.vx,
            vy: self.vy,
            radius: self.radius,
        }
    }
    /// The preferred velocity CrowdNav's ORCA and socnav's go-to-goal use: towards the goal,
    /// unit length if the goal is more than 1 m away, else the full offset (agents slow
    /// down within 1 m). Computed in f64 with true divisions, as NumPy does.
    pub fn orca_pref_velocity(&self) -> Vec2 {
        let d = Vec2::new(self.gx - self.px, self.gy - self.py);
        let speed = d.norm();
        if speed > 1.0 {
            Vec2::new(d.x / speed, d.y / speed)
        } else {
            d
        }
    }
}

/// What an observer sees of an agent (CrowdNav's `ObservableState`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObservableState {
    /// Position x, metres.
    pub px: f64,
    /// Position y, metres.
    pub py: f64,
    /// Velocity x, m/s.
    pub vx: f64,
    /// Velocity y, m/s.
    pub vy: f64,
    /// Body radius, metres.
    pub radius: f64,
}

impl ObservableState {
    /// Position vector.
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.px, self.py)
    }
    /// Velocity vector.
    pub fn velocity(&self) -> Vec2 {
        Vec2::new(self.vx, self.vy)
    }
}

/// A robot command.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Action {
    /// Holonomic: move with this velocity for one step (CrowdNav's `ActionXY`).
    Holonomic {
        /// Velocity x, m/s.
        vx: f64,
        /// Velocity y, m/s.
        vy: f64,
    },
    /// Unicycle: turn by `r` radians, then drive at speed `v` along the new heading
    /// (CrowdNav's `ActionRot`).
    Unicycle {
        /// Speed, m/s.
        v: f64,
        /// Heading change, radians.
        r: f64,
    },
}

impl Action {
    /// Standing still.
    pub const STOP: Action = Action::Holonomic { vx: 0.0, vy: 0.0 };

    /// The command's two numbers as front ends pass them: holonomic `(vx, vy)`, unicycle
    /// `(v, r)`.
    pub fn components(self) -> [f64; 2] {
        match self {
            Action::Holonomic { vx, vy } => [vx, vy],
            Action::Unicycle { v, r } => [v, r],
        }
    }

    /// The command of a robot of `kinematics` from its two numbers (the inverse of
    /// [`Action::components`]; the values are taken as they are, unclamped).
    pub fn from_components(kinematics: crate::Kinematics, [a, b]: [f64; 2]) -> Action {
        match kinematics {
            crate::Kinematics::Holonomic => Action::Holonomic { vx: a, vy: b },
            crate::Kinematics::Unicycle => Action::Unicycle { v: a, r: b },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Kinematics;

    #[test]
    fn action_components_round_trip_for_both_kinematics() {
        for (kinematics, action) in [
            (
                Kinematics::Holonomic,
                Action::Holonomic { vx: 0.3, vy: -0.4 },
            ),
            (Kinematics::Unicycle, Action::Unicycle { v: 0.5, r: 0.2 }),
        ] {
            assert_eq!(
                Action::from_components(kinematics, action.components()),
                action
            );
        }
        assert_eq!(Action::Unicycle { v: 0.5, r: 0.2 }.components(), [0.5, 0.2]);
    }
}
