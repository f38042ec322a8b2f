//! The `[reward]` section of a train config: which reward the learner trains on —
//! CrowdNav's scalar (the default, the SARL baseline), a fixed weighted sum of the reward
//! vector, or the learned predictor of the priority-based framework (SARL_f when the
//! policy is SARL) — with the objective order and the predictor's fitting schedule.

use crate::network::SarlSizes;
use crate::reward_calibration::{AnchorLevels, Normalisation, REWARD_CLIP};
use crate::reward_predictor::FitConfig;
use crate::reward_source::{CrowdNavReward, RewardSource, WeightedSum};
use crate::train_config_error::TrainConfigError;
use serde::{Deserialize, Serialize};
use socnav_mo::ObjectiveOrder;
use std::sync::Arc;

/// The reward source kinds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardKind {
    /// CrowdNav's hand-crafted scalar reward.
    #[default]
    Crowdnav,
    /// `weights` applied to the reward vector.
    Weighted,
    /// The learned reward predictor fitted to `order`.
    Predictor,
}

impl RewardKind {
    /// Every reward source.
    pub const ALL: [RewardKind; 3] = [
        RewardKind::Crowdnav,
        RewardKind::Weighted,
        RewardKind::Predictor,
    ];

    /// The config / serde name (`crowdnav`, `weighted`, `predictor`).
    pub fn name(self) -> &'static str {
        match self {
            RewardKind::Crowdnav => "crowdnav",
            RewardKind::Weighted => "weighted",
            RewardKind::Predictor => "predictor",
        }
    }
}
socnav_sim::impl_from_name!(RewardKind, "reward source");

/// `[reward]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardConfig {
    /// Which reward trains the value network. Default: crowdnav.
    pub source: RewardKind,
    /// Weighted sum for `source = "weighted"`, e.g. `"collision=1,discomfort=1,goal=1"`.
    pub weights: String,
    /// Objective order, highest priority first (`spec/sarl-f.md` 2). Default:
    /// collision, discomfort, goal.
    pub order: Vec<String>,
    /// Per-objective tolerances (grid cells; empty = exact). Same length as `order`.
    pub tolerances: Vec<f64>,
    /// The predictor's schedule and sizes.
    pub predictor: PredictorConfig,
}

/// `[reward.predictor]`: how the predictor is fitted during training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PredictorConfig {
    /// SGD steps of the warm-up fit on the demonstrations, before imitation learning
    /// (default 3000: held-out ranking accuracy has flattened by then at 5 humans).
    pub warmup_steps: usize,
    /// Refit every this many RL episodes on the stored steps (default 100).
    pub refit_interval: usize,
    /// SGD steps per refit (default 100).
    pub refit_steps: usize,
    /// Steps kept for fitting; the oldest episodes are dropped first (default 200,000).
    pub max_steps: usize,
    /// Held-out pairs per accuracy report (default 1000).
    pub accuracy_pairs: usize,
    /// Segment length L of trajectory pairs (default 8, spec).
    pub segment_len: usize,
    /// Share of segment-pair sides that are whole episodes (the spec's "also whole
    /// episodes"; default 0, see `FitConfig::whole_episodes` for the measurement).
    pub whole_episodes: f64,
    /// Weight of the segment loss (default 1, spec).
    pub lambda: f64,
    /// State pairs per SGD step (default 64).
    pub state_pairs: usize,
    /// Tied state pairs (Bradley-Terry label 1/2) per SGD step (default 32; 0: the slides'
    /// untied-only loss). See `reward_predictor`'s docs for why.
    pub tie_pairs: usize,
    /// Segment pairs per SGD step (default 16).
    pub segment_pairs: usize,
    /// SGD learning rate (default 0.003: 0.01 oscillated between 0.87 and 0.97 held-out
    /// accuracy in the fitting test).
    pub learning_rate: f64,
    /// SGD momentum (default 0.9).
    pub momentum: f64,
    /// Share of episodes held out for accuracy (default 0.2).
    pub held_out: f64,
    /// How raw f becomes the training reward: "anchored" (default) or "affine"; see
    /// `reward_calibration` for both and the measurement behind the default.
    pub normalisation: Normalisation,
    /// `[reward.predictor.levels]`: reward at the median step of each class, by deciding
    /// objective (anchored normalisation; defaults collision 1, discomfort 0.05, goal 1,
    /// progress 0.1, time 0.01, and `other` 0.02 for uneventful steps' median; signs from
    /// the class).
    pub levels: AnchorLevels,
    /// Upper bound on the reward of a step that ends no episode by an event (neither
    /// reaching the goal nor colliding; a timeout's last step counts as such). Unset by
    /// default: the calibrated f as it is. `0` makes sure no uneventful step pays, whatever
    /// f says of it; see `reward_calibration` ("Uneventful steps next to the goal") for the
    /// measurement that motivates it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nonterminal_max: Option<f64>,
    /// Layer sizes (SARL's by default).
    pub sizes: SarlSizes,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            source: RewardKind::Crowdnav,
            weights: String::new(),
            order: ObjectiveOrder::sarl_f_default()
                .objectives()
                .iter()
                .map(|o| o.name().to_string())
                .collect(),
            tolerances: Vec::new(),
            predictor: PredictorConfig::default(),
        }
    }
}

impl Default for PredictorConfig {
    fn default() -> Self {
        let fit = FitConfig::default();
        Self {
            warmup_steps: 3000,
            refit_interval: 100,
            refit_steps: 100,
            max_steps: 200_000,
            accuracy_pairs: 1000,
            segment_len: fit.segment_len,
            whole_episodes: fit.whole_episodes,
            lambda: fit.lambda,
            state_pairs: fit.state_pairs,
            tie_pairs: fit.tie_pairs,
            segment_pairs: fit.segment_pairs,
            learning_rate: fit.learning_rate,
            momentum: fit.momentum,
            held_out: fit.held_out,
            normalisation: fit.normalisation,
            levels: fit.levels,
            nonterminal_max: fit.nonterminal_max,
            sizes: SarlSizes::default(),
        }
    }
}

fn bad(field: &str, value: impl std::fmt::Display, allowed: &str) -> TrainConfigError {
    TrainConfigError::OutOfRange {
        field: field.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

impl PredictorConfig {
    /// The fitting settings.
    pub fn fit(&self) -> FitConfig {
        FitConfig {
            segment_len: self.segment_len,
            whole_episodes: self.whole_episodes,
            lambda: self.lambda,
            state_pairs: self.state_pairs,
            tie_pairs: self.tie_pairs,
            segment_pairs: self.segment_pairs,
            learning_rate: self.learning_rate,
            momentum: self.momentum,
            held_out: self.held_out,
            normalisation: self.normalisation,
            levels: self.levels.clone(),
            nonterminal_max: self.nonterminal_max,
        }
    }
}

impl RewardConfig {
    /// The objective order with its tolerances.
    pub fn objective_order(&self) -> Result<ObjectiveOrder, TrainConfigError> {
        let order = ObjectiveOrder::from_names(&self.order)
            .map_err(|e| bad("reward.order", format!("{:?}", self.order), &e.to_string()))?;
        if self.tolerances.is_empty() {
            return Ok(order);
        }
        order.with_tolerances(self.tolerances.clone()).map_err(|e| {
            bad(
                "reward.tolerances",
                format!("{:?}", self.tolerances),
                &e.to_string(),
            )
        })
    }

    /// The weighted sum of `source = "weighted"`.
    pub fn weighted_sum(&self) -> Result<WeightedSum, TrainConfigError> {
        WeightedSum::parse(&self.weights).map_err(|e| {
            bad(
                "reward.weights",
                format!("{:?}", self.weights),
                &format!("objective=weight terms separated by commas ({e})"),
            )
        })
    }

    /// What a model file records of this reward ([`crate::checkpoint::TrainingReward`]).
    pub fn training_reward(&self) -> crate::model_file::TrainingReward {
        use crate::model_file::TrainingReward;
        match self.source {
            RewardKind::Crowdnav => TrainingReward::Crowdnav,
            RewardKind::Weighted => TrainingReward::Weighted {
                weights: self.weights.clone(),
            },
            RewardKind::Predictor => TrainingReward::Predictor,
        }
    }

    /// A fixed reward source (`None` for the predictor, which the trainer builds and fits).
    pub fn fixed_source(&self) -> Result<Option<Arc<dyn RewardSource>>, TrainConfigError> {
        Ok(match self.source {
            RewardKind::Crowdnav => Some(Arc::new(CrowdNavReward)),
            RewardKind::Weighted => Some(Arc::new(self.weighted_sum()?)),
            RewardKind::Predictor => None,
        })
    }

    /// Checks every value; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), TrainConfigError> {
        self.objective_order()?;
        if self.source == RewardKind::Weighted {
            self.weighted_sum()?;
        }
        let p = &self.predictor;
        let positive = |v: usize, f: &str| {
            if v >= 1 {
                Ok(())
            } else {
                Err(bad(f, v, ">= 1"))
            }
        };
        positive(p.refit_interval, "reward.predictor.refit_interval")?;
        positive(p.max_steps, "reward.predictor.max_steps")?;
        positive(p.segment_len, "reward.predictor.segment_len")?;
        positive(
            p.state_pairs + p.segment_pairs,
            "reward.predictor.state_pairs",
        )?;
        if !(0.0..=1.0).contains(&p.whole_episodes) {
            return Err(bad(
                "reward.predictor.whole_episodes",
                p.whole_episodes,
                "[0, 1]",
            ));
        }
        if !(p.lambda.is_finite() && p.lambda >= 0.0) {
            return Err(bad(
                "reward.predictor.lambda",
                p.lambda,
                "a finite number >= 0",
            ));
        }
        if !(p.learning_rate.is_finite() && p.learning_rate > 0.0 && p.learning_rate <= 1.0) {
            return Err(bad(
                "reward.predictor.learning_rate",
                p.learning_rate,
                "a number in (0, 1]",
            ));
        }
        if !(0.0..1.0).contains(&p.momentum) {
            return Err(bad("reward.predictor.momentum", p.momentum, "[0, 1)"));
        }
        if !(p.held_out > 0.0 && p.held_out < 1.0) {
            return Err(bad("reward.predictor.held_out", p.held_out, "(0, 1)"));
        }
        p.levels
            .validate()
            .map_err(|(field, v)| bad(&field, v, "a finite number > 0"))?;
        if let Some(m) = p.nonterminal_max
            && !(-REWARD_CLIP..=REWARD_CLIP).contains(&m)
        {
            return Err(bad(
                "reward.predictor.nonterminal_max",
                m,
                &format!("[-{REWARD_CLIP}, {REWARD_CLIP}] (unset: no bound)"),
            ));
        }
        p.sizes
            .validate()
            .map_err(|e| bad("reward.predictor.sizes", "", &e))?;
        Ok(())
    }
}
