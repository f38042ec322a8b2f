//! The RL stage of a training run: the episodes from the checkpointed one, with their
//! validations, target updates, predictor refits and checkpoints.

use crate::checkpoint::Stage;
use crate::rollout::rollout;
use crate::train_error::{TrainError, finite_loss};
use crate::train_events::{RowStage, TrainRow, TrainStage};
use crate::train_run::{TRAINING_CASE, TrainRun, store_rl_episode};
use crate::train_stages::{Session, StageEnd};
use socnav_sim::Phase;
use std::sync::Arc;
use std::time::Instant;

impl TrainRun {
    /// The RL episodes from the checkpointed one: validate every `evaluation_interval`,
    /// explore, store, optimise, update the target, refit the predictor, checkpoint.
    pub(crate) fn rl_stage(&self, s: &mut Session<'_>) -> Result<StageEnd, TrainError> {
        let cfg = &self.config;
        let gamma_bar = self.gamma_bar();
        let mut policy = self.explorer(&s.learner.net, &s.reward);
        s.stage(TrainStage::RlEpisodes, cfg.rl.episodes, s.progress.episode);
        while s.progress.episode < cfg.rl.episodes {
            let episode = s.progress.episode;
            let epsilon = cfg.epsilon(episode);
            if episode.is_multiple_of(cfg.rl.evaluation_interval) {
                self.validate(s, episode)?;
            }
            policy.set_network(Arc::new(s.learner.net.clone()));
            policy.epsilon = epsilon;
            let t0 = Instant::now();
            let mut last = None;
            let mut steps = 0;
            for _ in 0..cfg.rl.sample_episodes {
                let r = rollout(
                    &mut s.env,
                    &mut policy,
                    &s.learner.net,
                    &*s.reward,
                    cfg.gamma,
                    TRAINING_CASE,
                )?;
                steps += r.steps.len();
                if let Some(p) = s.predictor.as_mut() {
                    p.data.push_rollout(&r);
                }
                store_rl_episode(&mut s.learner, &r, cfg.rl.store_timeouts, gamma_bar);
                last = Some(r);
            }
            let sps = steps as f64 / t0.elapsed().as_secs_f64().max(1e-9);
            s.env_steps += steps as u64;
            let loss = s
                .learner
                .optimize_batches(cfg.rl.batches_per_episode, cfg.batch_size);
            finite_loss(loss, "RL episode", episode)?;
            s.progress.episode += 1;
            let done = s.progress.episode;
            if done.is_multiple_of(cfg.rl.target_update_interval) {
                s.learner.update_target();
            }
            if let Some(p) = s.predictor.as_mut()
                && let Some(row) = p.maybe_refit(done)?
            {
                if !row.loss.is_finite() {
                    return Err(TrainError::Diverged {
                        what: "the reward predictor's loss",
                        stage: "the refit after RL episode",
                        at: done,
                        value: f64::from(row.loss),
                    });
                }
                s.log(&format!(
                    "episode {done}: reward predictor refit, loss {:.4}, held-out accuracy state {:.3}, segment {:.3}",
                    row.loss, row.accuracy.state, row.accuracy.segment
                ))?;
            }
            let r = last.expect("at least one sample episode");
            let wall_seconds = s.wall();
            s.row(TrainRow {
                stage: RowStage::Rl,
                episode,
                outcome: Some(r.outcome.name()),
                time: Some(r.time),
                discounted_return: Some(r.discounted_return),
                epsilon: Some(epsilon),
                loss: Some(loss),
                wall_seconds,
                steps_per_second: Some(sps),
                ..Default::default()
            })?;
            let at_end = done == cfg.rl.episodes;
            if done.is_multiple_of(cfg.rl.checkpoint_interval) || at_end || s.stop_requested() {
                if at_end {
                    s.progress.stage = Stage::Done;
                }
                self.checkpoint(s)?;
                if s.stop_requested() && !at_end {
                    return Ok(StageEnd::Stopped);
                }
            }
        }
        s.progress.stage = Stage::Done;
        Ok(StageEnd::Finished)
    }

    /// A validation on the `val` cases, logged and written as a `val` row.
    fn validate(&self, s: &mut Session<'_>, episode: usize) -> Result<(), TrainError> {
        let m = self
            .evaluate(
                &s.learner.net,
                &s.reward,
                Phase::Val,
                self.env.env.val_size as usize,
            )?
            .metrics;
        s.log(&format!(
            "episode {episode}: validation success {:.3}, collision {:.3}, nav time {:.2}, reward {:.4}",
            m.success_rate, m.collision_rate, m.nav_time, m.discounted_reward
        ))?;
        let wall_seconds = s.wall();
        s.row(TrainRow {
            stage: RowStage::Val,
            episode,
            metrics: Some(m),
            wall_seconds,
            ..Default::default()
        })
    }
}
