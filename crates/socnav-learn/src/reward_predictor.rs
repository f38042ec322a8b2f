//! The learned reward predictor f of the priority-based framework (`spec/sarl-f.md`
//! sections 3-5): a SARL-shaped network (embedding, attention and prediction modules) that
//! maps the state after a step to one scalar, fitted so that its differences rank steps and
//! trajectory segments as an objective order does, then used as the training reward of any
//! value learner through [`RewardSource`](crate::reward_source::RewardSource).
//!
//! Losses (slides 11-12): for a state pair, `P = sigmoid(f(s_i) - f(s_j))`; for a segment
//! pair, `P = sigmoid(sum f(s_i) - sum f(s_j))`; binary cross-entropy against the
//! lexicographic label; total = state loss + lambda * segment loss.
//!
//! Ties **\[choice\]**: the slides fit on untied pairs only, which leaves f free among steps
//! the order cannot tell apart (two uneventful steps), and any spread of f there is a
//! per-step reward the learner can collect for as long as it lingers (at gamma 0.974 per
//! step, +0.1 per step is worth more than +0.6 once). Measured on the quick schedule at 5
//! humans: 0 % validation success after imitation (81 % timeouts) without ties, 9 % with
//! them (SARL on CrowdNav's reward: 90 %; the rest of the gap is the order itself, which
//! ranks any discomfort below missing the goal). So each SGD step also fits `tie_pairs`
//! tied pairs with the Bradley-Terry label 1/2, which pulls f flat where the order is
//! indifferent (configurable; 0 restores the slides' loss).
//!
//! Normalisation **\[choice\]**: after every fit the raw f is recalibrated into the training
//! reward, by default through anchors at configured levels per class of step
//! (`reward_calibration` explains both maps and what the affine one did to SARL_f).
//!
//! Its parts are files of one concept each, re-exported here: `reward_predictor_model`
//! (the network with its settings, [`RewardPredictor`], [`FitConfig`], and inference),
//! `reward_predictor_fit` (the SGD steps on preference pairs, the recalibration and the
//! held-out [`RankingAccuracy`]), `reward_predictor_file` (the `reward_model.safetensors`
//! format) and `reward_predictor_source` (the predictor as a training reward,
//! [`PredictorReward`]).

pub use crate::reward_predictor_model::{FitConfig, RankingAccuracy, RewardPredictor};
pub use crate::reward_predictor_source::PredictorReward;
