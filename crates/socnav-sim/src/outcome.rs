//! What a step ends in: CrowdNav's `info` objects as one enum.

use serde::{Deserialize, Serialize};

/// What the robot collided with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "with", content = "index", rename_all = "snake_case")]
pub enum Collider {
    /// Human number `index`.
    Human(usize),
    /// Static obstacle number `index`.
    Obstacle(usize),
}

/// The result of one step, in CrowdNav's check order: timeout, collision, goal, danger, nothing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Outcome {
    /// The robot's end-of-step position is within its radius of the goal (terminal).
    ReachGoal,
    /// The robot's swept disc touched a human or an obstacle during the step (terminal).
    Collision {
        /// What was hit first (humans are checked before obstacles, in index order).
        collider: Collider,
    },
    /// The time limit was reached (terminal; checked before everything else).
    Timeout,
    /// The closest gap to a human fell below the discomfort distance (not terminal).
    Danger {
        /// The closest gap, metres (0 <= d_min < discomfort_dist).
        d_min: f64,
    },
    /// Nothing notable (not terminal).
    Nothing,
}

impl Outcome {
    /// True when the episode ends with this outcome.
    pub fn is_terminal(&self) -> bool {
        matches!(
            self,
            Outcome::ReachGoal | Outcome::Collision { .. } | Outcome::Timeout
        )
    }

    /// Short lower-case name (`reach_goal`, `collision`, `timeout`, `danger`, `nothing`).
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::ReachGoal => "reach_goal",
            Outcome::Collision { .. } => "collision",
            Outcome::Timeout => "timeout",
            Outcome::Danger { .. } => "danger",
            Outcome::Nothing => "nothing",
        }
    }
}
