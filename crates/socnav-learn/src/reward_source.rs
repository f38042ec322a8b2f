//! Where the training reward comes from. CrowdNav trains on its scalar reward; the
//! multi-objective framework trains the same learners on other scalarisations of the
//! reward vector or on a learned reward predictor, so the learners read rewards only
//! through [`RewardSource`] — in the memory targets and in the one-step look-ahead alike.
//!
//! Rewards are asked for in batches, with the state after each transition, because a
//! learned predictor scores that next state with a network: the look-ahead scores its 81
//! candidates in one forward pass and a rollout scores its whole episode in one.

use crate::state::StateBatch;
use socnav_sim::Transition;

/// A scalar reward for transitions.
pub trait RewardSource: Send + Sync + std::fmt::Debug {
    /// Name for logs and configs.
    fn name(&self) -> String;
    /// Whether [`RewardSource::rewards`] reads the next states (callers skip building them
    /// otherwise).
    fn needs_next_states(&self) -> bool {
        false
    }
    /// Appends one reward per transition to `out`. When [`RewardSource::needs_next_states`],
    /// `next` holds the state after each transition (one sample per transition, in the
    /// learner's row encoding); otherwise it may be `None`.
    fn rewards(&self, transitions: &[Transition], next: Option<&StateBatch>, out: &mut Vec<f64>);
}

/// CrowdNav's scalar reward (success 1, collision -0.25, danger penalty).
#[derive(Clone, Copy, Debug, Default)]
pub struct CrowdNavReward;

impl RewardSource for CrowdNavReward {
    fn name(&self) -> String {
        "crowdnav".into()
    }
    fn rewards(&self, transitions: &[Transition], _: Option<&StateBatch>, out: &mut Vec<f64>) {
        out.extend(transitions.iter().map(|t| t.reward));
    }
}

pub use socnav_mo::WeightedSum;

impl RewardSource for WeightedSum {
    fn name(&self) -> String {
        socnav_mo::Preference::name(self)
    }
    fn rewards(&self, transitions: &[Transition], _: Option<&StateBatch>, out: &mut Vec<f64>) {
        out.extend(transitions.iter().map(|t| self.scalar(&t.reward_vector)));
    }
}
