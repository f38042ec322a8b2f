//! The stages of a training run, each a method over one open [`Session`]: the ORCA
//! demonstrations (with the reward predictor's warm-up for SARL_f), the imitation epochs,
//! the RL episodes with their validations, the final save and the test; and the
//! checkpoint that any of them writes. [`crate::trainer`] opens the session and calls the
//! stages in order; the session carries the observer, so every row and log line reaches it
//! and its answer (stop or go on) is honoured at the next checkpointable point.

use crate::checkpoint::{self, Progress, Stage};
use crate::learner::Learner;
use crate::network::ValueNetwork;
use crate::predictor_run::PredictorRun;
use crate::reward_source::RewardSource;
use crate::rollout::rollout;
use crate::run_guard::RunLock;
use crate::train_error::{TrainError, finite_loss, io};
use crate::train_events::{RowStage, TrainEvent, TrainObserver, TrainRow, TrainStage};
use crate::train_log::Files;
use crate::train_run::{TRAINING_CASE, TrainRun, store_demo, store_rl_episode};
use crate::value_policy::ValuePolicy;
use socnav_eval::{EvalFiles, Evaluation, Metrics, Policies, Suite, evaluate};
use socnav_records::names::run;
use socnav_sim::{CrowdEnv, Phase};
use std::sync::Arc;
use std::time::Instant;

/// How a stage ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum StageEnd {
    /// The stage's work is done.
    Finished,
    /// The observer asked to stop; the run is checkpointed where it stopped.
    Stopped,
}

/// An open run: its learner, environment, progress, record files, predictor and reward,
/// the clock, the directory's lock, and the observer.
pub(crate) struct Session<'o> {
    /// Network, replay memory, optimiser and batch sampler.
    pub learner: Learner,
    /// The training environment (its case counters are checkpointed).
    pub env: CrowdEnv,
    /// Where the run is (what the checkpoint records).
    pub progress: Progress,
    /// `train.csv` and `train.log`.
    pub files: Files,
    /// The reward predictor this run fits (SARL_f), if any.
    pub predictor: Option<PredictorRun>,
    /// The training reward.
    pub reward: Arc<dyn RewardSource>,
    /// Environment steps simulated in this invocation.
    pub env_steps: u64,
    /// When this invocation started.
    pub start: Instant,
    /// Wall time of the kept records (a resumed run counts on from it), seconds.
    pub wall_offset: f64,
    /// The run directory's writer's lock, held while the session lives.
    _lock: RunLock,
    observer: &'o mut dyn TrainObserver,
    stop_requested: bool,
}

impl<'o> Session<'o> {
    /// A session over these parts (nothing written yet).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        learner: Learner,
        env: CrowdEnv,
        progress: Progress,
        files: Files,
        predictor: Option<PredictorRun>,
        reward: Arc<dyn RewardSource>,
        wall_offset: f64,
        lock: RunLock,
        observer: &'o mut dyn TrainObserver,
    ) -> Self {
        Self {
            learner,
            env,
            progress,
            files,
            predictor,
            reward,
            env_steps: 0,
            start: Instant::now(),
            wall_offset,
            _lock: lock,
            observer,
            stop_requested: false,
        }
    }

    /// The run's wall time so far, seconds (counted on across resumes).
    pub fn wall(&self) -> f64 {
        self.wall_offset + self.start.elapsed().as_secs_f64()
    }

    /// Whether the observer has asked the run to stop.
    pub fn stop_requested(&self) -> bool {
        self.stop_requested
    }

    /// Sends an event to the observer, remembering a request to stop.
    pub fn notify(&mut self, event: TrainEvent<'_>) {
        if self.observer.on_event(event).is_break() {
            self.stop_requested = true;
        }
    }

    /// A stage starts.
    pub fn stage(&mut self, stage: TrainStage, total: usize, done: usize) {
        self.notify(TrainEvent::StageStarted { stage, total, done });
    }

    /// Writes a `train.csv` row and shows it to the observer.
    pub fn row(&mut self, row: TrainRow) -> Result<(), TrainError> {
        self.files.write_row(&row)?;
        self.notify(TrainEvent::Row(&row));
        Ok(())
    }

    /// Writes a `train.log` line and shows it to the observer.
    pub fn log(&mut self, line: &str) -> Result<(), TrainError> {
        self.files.log(line)?;
        self.notify(TrainEvent::Log(line));
        Ok(())
    }
}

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

    /// Saves the run's state (`checkpoint.safetensors`, the predictor's, the models) and
    /// tells the observer.
    pub(crate) fn checkpoint(&self, s: &mut Session<'_>) -> Result<(), TrainError> {
        self.save_checkpoint(
            &s.learner,
            &mut s.progress,
            &s.env,
            &s.files,
            s.predictor.as_ref(),
        )?;
        let (rl_episode, imitation_epoch) = (s.progress.episode, s.progress.imitation_epoch);
        s.notify(TrainEvent::Checkpointed {
            rl_episode,
            imitation_epoch,
        });
        Ok(())
    }

    fn save_checkpoint(
        &self,
        learner: &Learner,
        progress: &mut Progress,
        env: &CrowdEnv,
        files: &Files,
        predictor: Option<&PredictorRun>,
    ) -> Result<(), TrainError> {
        progress.rng_state = learner.rng.state().to_string();
        progress.env_counters = env.counters();
        progress.memory_position = learner.memory.position();
        progress.optim_started = learner.sgd.state().1;
        progress.learning_rate = learner.sgd.lr;
        progress.csv_bytes = files.csv_bytes;
        progress.log_bytes = files.log_bytes;
        progress.identity = Some(self.identity(files.csv_fnv.hex(), files.log_fnv.hex()));
        // A network that has gone non-finite is never saved over the last good one.
        if let Some(value) = learner
            .net
            .params
            .ids()
            .flat_map(|id| learner.net.params.get(id).data.iter())
            .find(|w| !w.is_finite())
        {
            let (stage, at) = match progress.stage {
                Stage::Imitation => ("imitation epoch", progress.imitation_epoch.unwrap_or(0)),
                _ => ("RL episode", progress.episode),
            };
            return Err(TrainError::Diverged {
                what: "a weight",
                stage,
                at,
                value: f64::from(*value),
            });
        }
        files.csv.sync_data().map_err(io("syncing train.csv"))?;
        files.log.sync_data().map_err(io("syncing train.log"))?;
        // The predictor's state goes to a file named after the episode, which the main
        // checkpoint then names: a kill between the two writes leaves the previous pair.
        if let Some(p) = predictor {
            let name = format!("predictor-{}.safetensors", progress.episode);
            p.save(&self.dir.join(&name))?;
            progress.predictor_file = Some(name);
            progress.predictor_csv_bytes = p.csv_bytes;
        }
        checkpoint::save(&self.dir.join(run::CHECKPOINT), learner, progress)?;
        if let Some(current) = &progress.predictor_file
            && let Ok(entries) = std::fs::read_dir(&self.dir)
        {
            for e in entries.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if name.starts_with("predictor-")
                    && name.ends_with(".safetensors")
                    && &name != current
                {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
        self.save_models(&learner.net, predictor)
    }
}
