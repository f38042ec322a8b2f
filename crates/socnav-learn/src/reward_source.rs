//! Where the training reward comes from. CrowdNav trains on its scalar reward; the
//! multi-objective framework trains the same learners on other scalarisations of the
//! reward vector, so the learners read rewards only through [`RewardSource`] — in the
//! memory targets and in the one-step look-ahead alike.

use socnav_sim::Transition;

/// A scalar reward for a transition.
pub trait RewardSource: Send + Sync + std::fmt::Debug {
    /// Name for logs and configs.
    fn name(&self) -> String;
    /// The reward of one (applied or looked-ahead) step.
    fn reward(&self, t: &Transition) -> f64;
}

/// CrowdNav's scalar reward (success 1, collision -0.25, danger penalty).
#[derive(Clone, Copy, Debug, Default)]
pub struct CrowdNavReward;

impl RewardSource for CrowdNavReward {
    fn name(&self) -> String {
        "crowdnav".into()
    }
    fn reward(&self, t: &Transition) -> f64 {
        t.reward
    }
}

pub use socnav_mo::WeightedSum;

impl RewardSource for WeightedSum {
    fn name(&self) -> String {
        socnav_mo::Preference::name(self)
    }
    fn reward(&self, t: &Transition) -> f64 {
        self.scalar(&t.reward_vector)
    }
}
