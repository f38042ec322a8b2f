//! SARL_f's learned scalar reward for one step, outside training: a trained reward model
//! (`reward_model.safetensors`) scores the state a step led to, calibrated and bounded
//! exactly as the trainer's [`PredictorReward`](crate::reward_predictor::PredictorReward)
//! does. For front ends that hand the learned reward to another learner (Python's
//! `socnav/CrowdNav-v0` with `reward_model=...`, a Ray trial).

use crate::reward_predictor::RewardPredictor;
use crate::state::StateBatch;
use socnav_mo::ObjectiveOrder;
use socnav_sim::{FullState, ObservableState, Outcome};
use std::path::Path;

/// Why a reward model cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum LearnedRewardError {
    /// The file is not a reward model.
    #[error("reward_model: {0}")]
    Load(#[from] crate::RewardModelError),
    /// The model was fitted to another objective order than the one asked for.
    #[error(
        "objective_order: {path} was fitted to the order {trained}, not {asked}: give its own \
         order (or none)"
    )]
    Order {
        /// The file.
        path: String,
        /// The model's order.
        trained: String,
        /// The order asked for.
        asked: String,
    },
}

/// A trained reward model scoring single steps.
#[derive(Clone, Debug)]
pub struct LearnedReward {
    predictor: RewardPredictor,
}

impl LearnedReward {
    /// Loads `path`; `order`, if given, must be the order the model was fitted to.
    pub fn load(path: &Path, order: Option<&ObjectiveOrder>) -> Result<Self, LearnedRewardError> {
        let predictor = RewardPredictor::load_model(path)?;
        if let Some(asked) = order
            && asked != &predictor.order
        {
            return Err(LearnedRewardError::Order {
                path: path.display().to_string(),
                trained: predictor.order.names(),
                asked: asked.names(),
            });
        }
        Ok(Self { predictor })
    }

    /// The objective order the model was fitted to.
    pub fn order(&self) -> &ObjectiveOrder {
        &self.predictor.order
    }

    /// The model's fingerprint (what a SARL_f value network records).
    pub fn fingerprint(&self) -> String {
        self.predictor.fingerprint()
    }

    /// The reward of a step that ended in `outcome` and led to `robot` among `humans`
    /// (at least one human: the model's input is one row per human).
    pub fn step_reward(
        &self,
        robot: &FullState,
        humans: &[ObservableState],
        outcome: &Outcome,
    ) -> f64 {
        let enc = self.predictor.net.encoding();
        let mut rows = Vec::with_capacity(humans.len() * enc.row_width());
        let maps = enc.local_map.map(|m| {
            let mut maps = Vec::new();
            crate::state::local_maps(humans, &m, &mut maps);
            maps
        });
        enc.push_rows(robot, humans, maps.as_deref(), &mut rows);
        let batch = StateBatch::new(rows, enc.row_width(), &[humans.len()]);
        let r = self.predictor.predict(&batch)[0];
        self.predictor.step_reward(r, outcome)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SarlSizes;
    use crate::reward_predictor::{FitConfig, PredictorReward};
    use crate::reward_source::RewardSource;
    use socnav_sim::{CrowdEnv, EnvConfig, Kinematics, Phase, ResetOptions};

    #[test]
    fn a_step_scores_as_the_trainers_predictor_reward_and_a_wrong_order_is_refused() {
        let dir =
            std::env::temp_dir().join(format!("socnav-learned-reward-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let order = ObjectiveOrder::parse("collision,discomfort,goal").unwrap();
        let p = RewardPredictor::new(
            order.clone(),
            FitConfig::default(),
            &SarlSizes::default(),
            Kinematics::Holonomic,
            3,
        );
        let path = dir.join("reward_model.safetensors");
        p.save_model(&path).unwrap();
        let learned = LearnedReward::load(&path, Some(&order)).unwrap();
        assert_eq!(learned.fingerprint(), p.fingerprint());
        let other = ObjectiveOrder::parse("goal,collision").unwrap();
        let e = LearnedReward::load(&path, Some(&other))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("objective_order:"), "{e}");

        let mut env = CrowdEnv::new(EnvConfig::default()).unwrap();
        env.reset(ResetOptions {
            phase: Phase::Test,
            case: Some(0),
            multiagent: true,
        })
        .unwrap();
        let world = env.world_mut();
        let plan = world.plan();
        let a = socnav_sim::Action::Holonomic { vx: 0.0, vy: 1.0 };
        let t = world.lookahead(a);
        let robot = t.robot_state(world.robot());
        let enc = p.net.encoding();
        let mut rows = Vec::new();
        enc.push_rows(&robot, &plan.next_states, None, &mut rows);
        let batch = StateBatch::new(rows, enc.row_width(), &[plan.next_states.len()]);
        let mut expected = Vec::new();
        PredictorReward::fixed(p).rewards(std::slice::from_ref(&t), Some(&batch), &mut expected);
        let got = learned.step_reward(&robot, &plan.next_states, &t.outcome);
        assert_eq!(got, expected[0]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
