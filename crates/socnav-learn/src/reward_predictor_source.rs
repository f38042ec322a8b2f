//! The reward predictor as a training reward ([`PredictorReward`]): `f(s_{t+1})`,
//! calibrated, behind a lock the trainer refits under, as a [`RewardSource`]. Public
//! through `crate::reward_predictor`.

use crate::reward_predictor_model::RewardPredictor;
use crate::reward_source::RewardSource;
use crate::state::StateBatch;
use socnav_nn::TapePool;
use socnav_sim::Transition;
use std::sync::{Arc, Mutex, RwLock};

/// The predictor as a training reward: `f(s_{t+1})`, normalised. Shared behind a lock so
/// the trainer can refit it while policies hold it. It keeps scratch buffers for the
/// look-ahead's forward pass (a clone gets its own); a thread that finds them in use, when
/// one source is shared by several, computes with fresh ones instead of waiting.
#[derive(Debug)]
pub struct PredictorReward {
    predictor: Arc<RwLock<RewardPredictor>>,
    pool: Mutex<TapePool>,
}

impl PredictorReward {
    /// The reward backed by `predictor`.
    pub fn new(predictor: Arc<RwLock<RewardPredictor>>) -> Self {
        Self {
            predictor,
            pool: Mutex::default(),
        }
    }

    /// The reward of a predictor that nothing else updates (e.g. a loaded model).
    pub fn fixed(predictor: RewardPredictor) -> Self {
        Self::new(Arc::new(RwLock::new(predictor)))
    }

    /// The reward of the reward-model file `path` ([`RewardPredictor::load_model`]).
    pub fn load(path: &std::path::Path) -> Result<Self, crate::RewardModelError> {
        RewardPredictor::load_model(path).map(Self::fixed)
    }
}

impl Clone for PredictorReward {
    fn clone(&self) -> Self {
        Self::new(self.predictor.clone())
    }
}

impl RewardSource for PredictorReward {
    fn name(&self) -> String {
        let p = self.predictor.read().unwrap_or_else(|e| e.into_inner());
        format!("predictor({})", p.order.names())
    }
    fn needs_next_states(&self) -> bool {
        true
    }
    fn rewards(&self, transitions: &[Transition], next: Option<&StateBatch>, out: &mut Vec<f64>) {
        let next = next.expect("a predictor reward is always given the next states");
        debug_assert_eq!(next.len(), transitions.len());
        let p = self.predictor.read().unwrap_or_else(|e| e.into_inner());
        // Scratch buffers only: a caller that finds them in use (two threads sharing one
        // source) computes with fresh ones, with the same result.
        let start = out.len();
        match self.pool.try_lock() {
            Ok(mut pool) => out.extend(p.predict_pooled(next, &mut pool)),
            Err(_) => out.extend(p.predict(next)),
        }
        if p.fit.nonterminal_max.is_some() {
            for (r, t) in out[start..].iter_mut().zip(transitions) {
                *r = p.step_reward(*r, &t.outcome);
            }
        }
    }
}
