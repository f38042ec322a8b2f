//! The environment contract every socnav env implements, [`Env`]: declared spaces, a
//! seeded reset and a step that write into caller-provided `f32` buffers, with owned
//! convenience variants. [`VecEnv`](crate::VecEnv) drives any `Env`; a binding
//! (PyO3 Gymnasium, a Ray trial, a ROS node) needs nothing else.
//!
//! Gymnasium's contract is kept: `terminated` (the task ended: goal, collision) and
//! `truncated` (time ran out) are separate, the scalar reward is what `check_env` wants,
//! and the named reward components are there for MO-Gymnasium.

use crate::action::EnvAction;
use crate::error::EnvError;
use crate::space::Space;
use socnav_sim::{Objective, RewardVector};
use std::fmt::Debug;

/// What one step produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResult<I, V> {
    /// The scalar reward (CrowdNav's for [`CrowdNavEnv`](crate::CrowdNavEnv)).
    pub reward: f64,
    /// The named reward components (MO-Gymnasium's vector reward), see
    /// [`RewardComponents`].
    pub reward_vector: V,
    /// The task ended (goal reached, collision): do not bootstrap.
    pub terminated: bool,
    /// The episode was cut (time limit): bootstrap from the final observation.
    pub truncated: bool,
    /// Per-step diagnostics.
    pub info: I,
}

impl<I, V> StepResult<I, V> {
    /// True when the episode is over either way.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// A reward vector with named components, written as `f64` values in name order.
pub trait RewardComponents {
    /// The component names, in vector order (MO-Gymnasium's `reward_space` dimension is
    /// their number).
    fn names() -> &'static [&'static str];
    /// Writes the components into `out` (`names().len()` values).
    fn write(&self, out: &mut [f64]);
}

/// The names of [`Objective::ALL`], in order.
pub const OBJECTIVE_NAMES: [&str; 5] = ["collision", "discomfort", "goal", "progress", "time"];

impl RewardComponents for RewardVector {
    fn names() -> &'static [&'static str] {
        &OBJECTIVE_NAMES
    }
    fn write(&self, out: &mut [f64]) {
        for (o, objective) in out.iter_mut().zip(Objective::ALL) {
            *o = self.get(objective);
        }
    }
}

/// No reward components (a single-objective env).
impl RewardComponents for () {
    fn names() -> &'static [&'static str] {
        &[]
    }
    fn write(&self, _out: &mut [f64]) {}
}

/// A Gymnasium-shaped environment over one world.
pub trait Env: Clone + Send {
    /// What a reset reports (the scene drawn).
    type ResetInfo: Clone + Debug + Send;
    /// What a step reports besides reward and flags.
    type Info: Clone + Debug + Send;
    /// The named reward components.
    type RewardVector: RewardComponents + Copy + Debug + Default + Send;

    /// The observation space; every observation has its [`Space::flat_len`] values.
    fn observation_space(&self) -> &Space;

    /// The action space.
    fn action_space(&self) -> &Space;

    /// Checks that `action` belongs to the action space.
    fn check_action(&self, action: EnvAction) -> Result<(), EnvError>;

    /// Starts an episode and writes its first observation into `obs`. `seed = Some(s)`
    /// picks the episode from `s` and makes the following unseeded resets continue from
    /// it; `None` continues (each env documents its mapping). Deterministic: the same
    /// sequence of seeds gives the same episodes.
    fn reset_seeded_into(
        &mut self,
        seed: Option<u64>,
        obs: &mut [f32],
    ) -> Result<Self::ResetInfo, EnvError>;

    /// Applies `action` for one step and writes the next observation into `obs`. Fails
    /// only at the boundary (bad action or buffer, episode already over); the simulation
    /// itself is infallible.
    fn step_into(
        &mut self,
        action: EnvAction,
        obs: &mut [f32],
    ) -> Result<StepResult<Self::Info, Self::RewardVector>, EnvError>;

    /// Values per observation.
    fn obs_len(&self) -> usize {
        self.observation_space().flat_len()
    }

    /// [`Env::reset_seeded_into`] into a new buffer.
    fn reset_seeded(&mut self, seed: Option<u64>) -> Result<(Vec<f32>, Self::ResetInfo), EnvError> {
        let mut obs = vec![0.0; self.obs_len()];
        let info = self.reset_seeded_into(seed, &mut obs)?;
        Ok((obs, info))
    }

    /// [`Env::step_into`] into a new buffer.
    #[allow(clippy::type_complexity)]
    fn step(
        &mut self,
        action: EnvAction,
    ) -> Result<(Vec<f32>, StepResult<Self::Info, Self::RewardVector>), EnvError> {
        let mut obs = vec![0.0; self.obs_len()];
        let step = self.step_into(action, &mut obs)?;
        Ok((obs, step))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objective_names_follow_the_simulators_vector_order() {
        let names: Vec<_> = Objective::ALL.iter().map(|o| o.name()).collect();
        assert_eq!(names, OBJECTIVE_NAMES);
        let v = RewardVector {
            collision: -1.0,
            discomfort: -0.1,
            goal: 0.0,
            progress: 0.2,
            time: -0.25,
        };
        let mut out = [0.0; 5];
        v.write(&mut out);
        assert_eq!(out, [-1.0, -0.1, 0.0, 0.2, -0.25]);
    }
}
