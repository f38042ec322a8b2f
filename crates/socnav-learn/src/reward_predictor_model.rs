//! The reward predictor f itself: its fitting settings ([`FitConfig`], every default with
//! its reason), the network with its objective order, calibration and optimiser
//! ([`RewardPredictor`]), and inference (raw f, the calibrated reward, the bounded step
//! reward). Public through `crate::reward_predictor`.

use crate::network::{SarlSizes, ValueNetwork};
use crate::reward_calibration::{AnchorLevels, Calibration, Normalisation};
use crate::state::{JOINT_DIM, StateBatch};
use socnav_mo::ObjectiveOrder;
use socnav_nn::{Matrix, Sgd, SplitMix64, TapePool};
use socnav_sim::{Kinematics, Outcome};

/// How the predictor is fitted (every field documented with its default and why).
#[derive(Clone, Debug, PartialEq)]
pub struct FitConfig {
    /// Segment length L of trajectory pairs (spec default 8 steps).
    pub segment_len: usize,
    /// Share of segment sides that are whole episodes instead (spec: "also whole
    /// episodes"). Default 0: at 0.25 the warm-up fit's held-out state accuracy fell from
    /// 0.991 to 0.757 and the collision probe rose to the level of uneventful steps
    /// (quick schedule, 5 humans) — sums over 40-97 steps swamp the per-state signal.
    pub whole_episodes: f64,
    /// Weight lambda of the segment loss (spec default 1).
    pub lambda: f64,
    /// State pairs per SGD step.
    pub state_pairs: usize,
    /// Tied state pairs (label 0.5) per SGD step.
    pub tie_pairs: usize,
    /// Segment pairs per SGD step.
    pub segment_pairs: usize,
    /// SGD learning rate.
    pub learning_rate: f64,
    /// SGD momentum (PyTorch's rule).
    pub momentum: f64,
    /// Share of episodes held out for the ranking accuracy.
    pub held_out: f64,
    /// How raw f becomes the training reward.
    pub normalisation: Normalisation,
    /// Reward levels of the class anchors (anchored normalisation).
    pub levels: AnchorLevels,
    /// Bound on the reward of a step that reaches neither the goal nor a collision
    /// ([`RewardPredictor::step_reward`]); `None`: no bound.
    pub nonterminal_max: Option<f64>,
}

impl Default for FitConfig {
    fn default() -> Self {
        Self {
            segment_len: 8,
            whole_episodes: 0.0,
            lambda: 1.0,
            state_pairs: 64,
            tie_pairs: 32,
            segment_pairs: 16,
            learning_rate: 0.003,
            momentum: 0.9,
            held_out: 0.2,
            normalisation: Normalisation::default(),
            levels: AnchorLevels::default(),
            nonterminal_max: None,
        }
    }
}

/// Held-out pairwise ranking accuracy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RankingAccuracy {
    /// Share of held-out state pairs (drawn uniformly among untied pairs, the spec's
    /// definition) that f orders as the objective order does.
    pub state: f64,
    /// The same on class-balanced pairs ([`Sampling::Stratified`](crate::preference_data::Sampling::Stratified)): harder, because rare
    /// close calls (collision vs discomfort, two discomforts) weigh as much as easy pairs.
    pub state_balanced: f64,
    /// Share of held-out segment pairs f orders as the objective order does.
    pub segment: f64,
    /// State pairs evaluated.
    pub state_pairs: usize,
    /// Segment pairs evaluated.
    pub segment_pairs: usize,
}

/// The predictor: network, objective order, normalisation and its optimiser.
#[derive(Clone, Debug)]
pub struct RewardPredictor {
    /// The network f (PyTorch-style names, SARL's modules).
    pub net: ValueNetwork,
    /// The order the preferences come from.
    pub order: ObjectiveOrder,
    /// Fitting settings.
    pub fit: FitConfig,
    /// How raw f maps to the training reward (refitted after every fit).
    pub calibration: Calibration,
    pub(crate) net_sizes: SarlSizes,
    pub(crate) sgd: Sgd,
    pub(crate) rng: SplitMix64,
    pub(crate) pool: TapePool,
}

impl RewardPredictor {
    /// A fresh predictor with layer `sizes` (SARL's by default).
    pub fn new(
        order: ObjectiveOrder,
        fit: FitConfig,
        sizes: &SarlSizes,
        kinematics: Kinematics,
        seed: u64,
    ) -> Self {
        let net = ValueNetwork::sarl_sized(kinematics, sizes, seed);
        let sgd = Sgd::new(&net.params, fit.learning_rate as f32, fit.momentum as f32);
        Self {
            net,
            order,
            fit,
            calibration: Calibration::default(),
            net_sizes: sizes.clone(),
            sgd,
            rng: SplitMix64::new(seed ^ 0x5EED_F00D),
            pool: TapePool::default(),
        }
    }

    /// The layer sizes of the network.
    pub fn sizes(&self) -> &SarlSizes {
        &self.net_sizes
    }

    /// A 64-bit FNV-1a hash (16 hex digits) of what the reward depends on: the weights,
    /// the normalisation, the order and the bound. A value network's model file records
    /// the fingerprint of the predictor it was trained with, so evaluation can refuse a
    /// reward model from another run (or another checkpoint of the same run).
    pub fn fingerprint(&self) -> String {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |bytes: &[u8]| {
            for b in bytes {
                h ^= u64::from(*b);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        for id in self.net.params.ids() {
            for v in &self.net.params.get(id).data {
                eat(&v.to_le_bytes());
            }
        }
        let c = &self.calibration;
        eat(&c.shift.to_le_bytes());
        eat(&c.scale.to_le_bytes());
        for (a, b) in &c.anchors {
            eat(&a.to_le_bytes());
            eat(&b.to_le_bytes());
        }
        eat(self.order.names().as_bytes());
        for t in self.order.tolerances() {
            eat(&t.to_le_bytes());
        }
        if let Some(m) = self.fit.nonterminal_max {
            eat(&m.to_le_bytes());
        }
        format!("{h:016x}")
    }

    /// The optimiser's momentum buffers and whether it has stepped (checkpoints).
    pub fn sgd_state(&self) -> (&[Matrix], bool) {
        self.sgd.state()
    }

    /// Restores the optimiser saved by [`RewardPredictor::sgd_state`].
    pub fn restore_sgd(&mut self, velocity: Vec<Matrix>, started: bool) -> Result<(), String> {
        self.sgd.restore(velocity, started)
    }

    /// The pair-sampling generator's state (checkpoints).
    pub fn rng_state(&self) -> u64 {
        self.rng.state()
    }

    /// Restores the pair-sampling generator.
    pub fn set_rng_state(&mut self, state: u64) {
        self.rng = SplitMix64::new(state);
    }

    /// Raw f of every sample of `batch` (only its first 13 columns are read, so the rows of
    /// any value network's encoding work).
    pub fn raw(&self, batch: &StateBatch) -> Vec<f32> {
        self.raw_pooled(batch, &mut TapePool::default())
    }

    /// As [`RewardPredictor::raw`], with the forward pass's buffers from (and back to)
    /// `pool`: the look-ahead calls it every step on 81 states, whose megabyte-sized
    /// buffers would otherwise be returned to the OS and faulted in again each time.
    pub fn raw_pooled(&self, batch: &StateBatch, pool: &mut TapePool) -> Vec<f32> {
        let joint;
        let batch = if batch.rows.cols == JOINT_DIM {
            batch
        } else {
            joint = joint_only(batch);
            &joint
        };
        self.net.values_pooled(batch, pool).0
    }

    /// The calibrated reward of every sample of `batch`, clipped to
    /// [-[`REWARD_CLIP`](crate::reward_calibration::REWARD_CLIP), +REWARD_CLIP].
    pub fn predict(&self, batch: &StateBatch) -> Vec<f64> {
        self.predict_pooled(batch, &mut TapePool::default())
    }

    /// As [`RewardPredictor::predict`], allocating from `pool`.
    pub fn predict_pooled(&self, batch: &StateBatch, pool: &mut TapePool) -> Vec<f64> {
        self.raw_pooled(batch, pool)
            .into_iter()
            .map(|f| self.calibration.apply(f))
            .collect()
    }

    /// The training reward of a step whose next state f scored `reward` (calibrated):
    /// bounded by [`FitConfig::nonterminal_max`] unless the step reached the goal or
    /// collided (those are the steps an episode ends on by an event).
    pub fn step_reward(&self, reward: f64, outcome: &Outcome) -> f64 {
        match self.fit.nonterminal_max {
            Some(max) if !matches!(outcome, Outcome::ReachGoal | Outcome::Collision { .. }) => {
                reward.min(max)
            }
            _ => reward,
        }
    }
}

pub(crate) fn joint_only(batch: &StateBatch) -> StateBatch {
    let cols = batch.rows.cols;
    let mut data = Vec::with_capacity(batch.rows.rows * JOINT_DIM);
    for r in 0..batch.rows.rows {
        data.extend_from_slice(&batch.rows.data[r * cols..r * cols + JOINT_DIM]);
    }
    StateBatch {
        rows: Matrix::from_vec(batch.rows.rows, JOINT_DIM, data),
        groups: batch.groups.clone(),
    }
}

pub(crate) fn joint_only_owned(batch: StateBatch) -> StateBatch {
    if batch.rows.cols == JOINT_DIM {
        batch
    } else {
        joint_only(&batch)
    }
}
