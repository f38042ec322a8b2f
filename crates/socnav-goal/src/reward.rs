//! The per-frame reward of the paper (eq. 1), `-alpha + D_obs/beta + psi*D_goal - A_diff`,
//! with configurable weights, a potential-based progress term and terminal rewards.
//!
//! Units: `D_obs` is the smallest sensor reading divided by the range (0 touching, 1 free),
//! `D_goal` metres, `A_diff` the absolute heading error divided by pi (0..1), weighted by
//! `angle_weight` (the paper's weight is 1 in its own units). `progress` (our addition,
//! 0 turns it off) rewards each metre of goal distance gained; it is potential-based, so
//! it does not change which policy is optimal, and it makes short DQN trainings converge.

use crate::world::{GoalOutcome, Observation};
use serde::{Deserialize, Serialize};

/// Reward weights.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardParams {
    /// Cost per frame (alpha). Default 0.05.
    pub alpha: f64,
    /// Divisor of the obstacle term (beta). Default 20 (a free view is worth 0.05 a frame).
    pub beta: f64,
    /// Weight of the goal distance (psi < 0 penalises being far). Default -0.02 per metre.
    pub psi: f64,
    /// Weight of the heading error (in units of pi). Default 0.05.
    pub angle_weight: f64,
    /// Reward per metre of goal distance gained. Default 1.
    pub progress: f64,
    /// Terminal reward for reaching the goal. Default 10.
    pub goal: f64,
    /// Terminal reward for a collision. Default -10.
    pub collision: f64,
    /// Terminal reward for a timeout. Default -2.
    pub timeout: f64,
}

impl Default for RewardParams {
    fn default() -> Self {
        Self {
            alpha: 0.05,
            beta: 20.0,
            psi: -0.02,
            angle_weight: 0.05,
            progress: 1.0,
            goal: 10.0,
            collision: -10.0,
            timeout: -2.0,
        }
    }
}

impl RewardParams {
    /// Checks that every weight is finite and `beta > 0`.
    pub fn validate(&self) -> Result<(), String> {
        let all = [
            self.alpha,
            self.beta,
            self.psi,
            self.angle_weight,
            self.progress,
            self.goal,
            self.collision,
            self.timeout,
        ];
        if all.iter().any(|v| !v.is_finite()) {
            return Err("reward weights must be finite".into());
        }
        if self.beta <= 0.0 {
            return Err(format!("reward beta = {}: allowed > 0", self.beta));
        }
        Ok(())
    }

    /// The reward of the frame that led from `before` to `after` with `outcome`; `range`
    /// is the sensors' range.
    pub fn frame(
        &self,
        before: &Observation,
        after: &Observation,
        outcome: GoalOutcome,
        range: f64,
    ) -> f64 {
        let d_obs = (after.min_reading() / range).clamp(0.0, 1.0);
        let a_diff = after.heading_error.abs() / std::f64::consts::PI;
        let shaped = -self.alpha + d_obs / self.beta + self.psi * after.goal_distance
            - self.angle_weight * a_diff
            + self.progress * (before.goal_distance - after.goal_distance);
        shaped
            + match outcome {
                GoalOutcome::Running => 0.0,
                GoalOutcome::Reached => self.goal,
                GoalOutcome::Collision => self.collision,
                GoalOutcome::Timeout => self.timeout,
            }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(d: f64, a: f64, r: f64) -> Observation {
        Observation {
            goal_distance: d,
            heading_error: a,
            readings: vec![r, r, r],
        }
    }

    #[test]
    fn paper_terms_without_progress_match_equation_one() {
        let p = RewardParams {
            progress: 0.0,
            ..RewardParams::default()
        };
        let r = p.frame(
            &obs(5.0, 0.0, 3.0),
            &obs(4.0, std::f64::consts::PI / 2.0, 1.5),
            GoalOutcome::Running,
            3.0,
        );
        let want = -0.05 + 0.5 / 20.0 - 0.02 * 4.0 - 0.05 * 0.5;
        assert!((r - want).abs() < 1e-12);
    }

    #[test]
    fn reaching_goal_pays_terminal_reward_and_collision_costs() {
        let p = RewardParams::default();
        let a = obs(1.0, 0.0, 3.0);
        assert!(p.frame(&a, &a, GoalOutcome::Reached, 3.0) > 9.0);
        assert!(p.frame(&a, &a, GoalOutcome::Collision, 3.0) < -9.0);
    }
}
