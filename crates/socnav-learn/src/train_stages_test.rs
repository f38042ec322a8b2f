//! The end of a training run: the model files, the final test on the `test` cases, and
//! the evaluation every validation and test runs through (`socnav_eval::evaluate`).

use crate::checkpoint::{self};
use crate::network::ValueNetwork;
use crate::predictor_run::PredictorRun;
use crate::reward_source::RewardSource;
use crate::train_error::TrainError;
use crate::train_events::{RowStage, TrainRow};
use crate::train_run::TrainRun;
use crate::train_stages::Session;
use crate::value_policy::ValuePolicy;
use socnav_eval::{EvalFiles, Evaluation, Metrics, Policies, Suite, evaluate};
use socnav_records::names::run;
use socnav_sim::Phase;
use std::sync::Arc;

impl TrainRun {
    /// The end of training: the model files, and a note of any skipped training cases.
    pub(crate) fn finish_stage(&self, s: &mut Session<'_>) -> Result<(), TrainError> {
        self.save_models(&s.learner.net, s.predictor.as_ref())?;
        let skipped = s.env.skipped_train_cases();
        if skipped > 0 {
            s.log(&format!(
                "skipped {skipped} training case(s) whose scene could not be sampled \
                 (env.skip_infeasible_train_cases)"
            ))?;
        }
        Ok(())
    }

    /// The final test on `test_episodes` test cases: `test/metrics.json`,
    /// `test/episodes.csv`, a log line and the `test` row. `None` when the schedule has none.
    pub(crate) fn test_stage(&self, s: &mut Session<'_>) -> Result<Option<Metrics>, TrainError> {
        let cfg = &self.config;
        if cfg.test_episodes == 0 {
            return Ok(None);
        }
        let evaluation =
            self.evaluate(&s.learner.net, &s.reward, Phase::Test, cfg.test_episodes)?;
        evaluation
            .write_files(&self.dir.join(run::TEST_DIR), EvalFiles::SUMMARY)
            .map_err(|e| TrainError::Io {
                what: format!("writing {}", e.path.display()),
                source: e.source,
            })?;
        let m = evaluation.metrics;
        s.log(&format!(
            "test ({} cases): success {:.3}, collision {:.3}, nav time {:.2}, reward {:.4}",
            cfg.test_episodes, m.success_rate, m.collision_rate, m.nav_time, m.discounted_reward
        ))?;
        let wall_seconds = s.wall();
        s.row(TrainRow {
            stage: RowStage::Test,
            episode: s.progress.episode,
            metrics: Some(m.clone()),
            wall_seconds,
            ..Default::default()
        })?;
        Ok(Some(m))
    }

    /// Runs the policy of `net` (greedy) on `episodes` cases of `phase`.
    pub(crate) fn evaluate(
        &self,
        net: &ValueNetwork,
        reward: &Arc<dyn RewardSource>,
        phase: Phase,
        episodes: usize,
    ) -> Result<Evaluation, TrainError> {
        let policy = ValuePolicy::new(
            Arc::new(net.clone()),
            reward.clone(),
            self.config.gamma,
            self.env.robot.kinematics,
            self.env.robot.max_rotation,
        );
        let suite = Suite {
            config: self.env.clone(),
            phase,
            episodes,
        };
        // socnav-eval's one pipeline, on the training's thread count (results do not
        // depend on it).
        let policies = Policies::cloned(policy, self.config.gamma);
        Ok(evaluate(
            &suite,
            &policies,
            Some(self.config.batch_parts.max(1)),
            &|_| {},
        )?)
    }

    /// Writes `reward_model.safetensors` (predictor runs) and then `model.safetensors`,
    /// which records the reward model's fingerprint and what else of the training using it
    /// needs: the two files in a run directory always belong together, and a kill between
    /// the writes leaves a pair that evaluation refuses rather than one it misreads.
    pub(crate) fn save_models(
        &self,
        net: &ValueNetwork,
        predictor: Option<&PredictorRun>,
    ) -> Result<(), TrainError> {
        let mut reward_model = None;
        if let Some(p) = predictor {
            let p = p.predictor.read().unwrap_or_else(|e| e.into_inner());
            p.save_model(&self.dir.join(run::REWARD_MODEL))?;
            reward_model = Some(p.fingerprint());
        }
        let trained = checkpoint::TrainedWith {
            kinematics: self.env.robot.kinematics,
            gamma: self.config.gamma,
            reward: self.config.reward.training_reward(),
            reward_model,
        };
        checkpoint::save_model(&self.dir.join(run::MODEL), net, &trained)?;
        Ok(())
    }
}
