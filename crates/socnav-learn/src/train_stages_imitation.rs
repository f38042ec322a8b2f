//! The imitation stage of a training run: the ORCA demonstrations (with the reward
//! predictor's warm-up for SARL_f) stored as `il` rows, the imitation epochs from the
//! checkpointed one, and the switch to RL.

use crate::checkpoint::Stage;
use crate::rollout::rollout;
use crate::train_error::{TrainError, finite_loss};
use crate::train_events::{RowStage, TrainRow, TrainStage};
use crate::train_run::{TRAINING_CASE, TrainRun, store_demo};
use crate::train_stages::{Session, StageEnd};
use std::time::Instant;

impl TrainRun {
    /// Imitation learning: the demonstrations (unless a checkpoint says they are stored),
    /// then the epochs from the checkpointed one, then the switch to RL.
    pub(crate) fn imitation_stage(&self, s: &mut Session<'_>) -> Result<StageEnd, TrainError> {
        let cfg = &self.config;
        if s.progress.imitation_epoch.is_none() {
            self.demonstrations(s)?;
            s.learner.reset_optimizer(cfg.imitation.learning_rate);
            // The demonstrations are stored: a kill from here on keeps them.
            s.progress.imitation_epoch = Some(0);
            self.checkpoint(s)?;
            if s.stop_requested() {
                return Ok(StageEnd::Stopped);
            }
        }
        let first = s.progress.imitation_epoch.unwrap_or(0);
        s.stage(TrainStage::ImitationEpochs, cfg.imitation.epochs, first);
        for epoch in first..cfg.imitation.epochs {
            let loss = s.learner.optimize_epoch(cfg.batch_size);
            finite_loss(loss, "imitation epoch", epoch)?;
            let wall_seconds = s.wall();
            s.row(TrainRow {
                stage: RowStage::IlEpoch,
                episode: epoch,
                loss: Some(loss),
                wall_seconds,
                ..Default::default()
            })?;
            s.progress.imitation_epoch = Some(epoch + 1);
            if epoch + 1 < cfg.imitation.epochs
                && ((epoch + 1).is_multiple_of(cfg.imitation.checkpoint_interval)
                    || s.stop_requested())
            {
                self.checkpoint(s)?;
                if s.stop_requested() {
                    return Ok(StageEnd::Stopped);
                }
            }
        }
        let line = format!(
            "imitation done: {} samples in memory, {:.1} s",
            s.learner.memory.len(),
            s.wall()
        );
        s.log(&line)?;
        s.learner.reset_optimizer(cfg.rl.learning_rate);
        s.learner.update_target();
        s.progress.stage = Stage::Rl;
        s.progress.episode = 0;
        s.progress.imitation_epoch = None;
        self.checkpoint(s)?;
        Ok(if s.stop_requested() {
            StageEnd::Stopped
        } else {
            StageEnd::Finished
        })
    }

    /// Imitation learning's first half: the ORCA demonstrations, played and stored in the
    /// replay memory with their `il` rows (with a predictor: collected, the predictor warmed
    /// up on them, their rewards recomputed, then stored). Returns the env steps played.
    fn demonstrations(&self, s: &mut Session<'_>) -> Result<(), TrainError> {
        let cfg = &self.config;
        let gamma_bar = self.gamma_bar();
        let per_step = self.env.env.time_step * self.env.robot.v_pref;
        s.log(&format!(
            "imitation learning: {} ORCA demonstrations, {} epochs",
            cfg.imitation.episodes, cfg.imitation.epochs
        ))?;
        let mut demo = self.demonstrator();
        s.stage(TrainStage::Demonstrations, cfg.imitation.episodes, 0);
        // With a predictor the demonstrations wait for its warm-up fit (their rewards are
        // recomputed with it); otherwise each is stored at once.
        let mut demos = Vec::new();
        for i in 0..cfg.imitation.episodes {
            let t0 = Instant::now();
            let r = rollout(
                &mut s.env,
                &mut demo,
                &s.learner.net,
                &*s.reward,
                cfg.gamma,
                TRAINING_CASE,
            )?;
            s.env_steps += r.steps.len() as u64;
            let sps = r.steps.len() as f64 / t0.elapsed().as_secs_f64().max(1e-9);
            if let Some(p) = s.predictor.as_mut() {
                p.data.push_rollout(&r);
                demos.push((r, sps));
            } else {
                let wall = s.wall();
                let row = store_demo(&mut s.learner, &r, sps, i, gamma_bar, wall);
                s.row(row)?;
            }
        }
        if let Some(p) = s.predictor.as_mut() {
            let row = p.warm_up(cfg.seed)?;
            if !row.loss.is_finite() {
                return Err(TrainError::Diverged {
                    what: "the reward predictor's loss",
                    stage: "its warm-up on imitation episode",
                    at: cfg.imitation.episodes,
                    value: f64::from(row.loss),
                });
            }
            let line = format!(
                "reward predictor warm-up: {} steps of {} demonstration steps, loss {:.4}, held-out ranking accuracy state {:.3} (balanced {:.3}), segment {:.3}; probes success {:.3} other {:.3} discomfort {:.3} collision {:.3}",
                cfg.reward.predictor.warmup_steps,
                p.data.steps(),
                row.loss,
                row.accuracy.state,
                row.accuracy.state_balanced,
                row.accuracy.segment,
                row.probes[0],
                row.probes[1],
                row.probes[2],
                row.probes[3]
            );
            for (r, _) in demos.iter_mut() {
                p.rescore(r, cfg.gamma, per_step);
            }
            s.log(&line)?;
            for (i, (r, sps)) in demos.iter().enumerate() {
                let wall = s.wall();
                let row = store_demo(&mut s.learner, r, *sps, i, gamma_bar, wall);
                s.row(row)?;
            }
        }
        Ok(())
    }
}
