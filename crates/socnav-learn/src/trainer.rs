//! The training run, top to bottom as CrowdNav's `train.py`: imitation learning from the
//! ORCA demonstrator, then RL episodes (explore, store, optimise, update target, validate,
//! checkpoint), then the final test. Everything a run writes lands in its directory:
//! `config.toml`, `env.toml`, `train.csv` (one row per episode, plus validation rows),
//! `train.log`, `checkpoint.safetensors`, `model.safetensors` and `test/` metrics.
//!
//! With `[reward] source = "predictor"` (SARL_f for SARL), the run also fits the reward
//! predictor: demonstrations are collected first, the predictor is warmed up on them, their
//! rewards are recomputed with it, then imitation and RL proceed on the predicted reward
//! with refits every `refit_interval` episodes (see [`crate::predictor_run`]).

use crate::checkpoint::{self, CheckpointError, Progress, Stage};
use crate::learner::Learner;
use crate::memory::ReplayMemory;
use crate::network::ValueNetwork;
use crate::predictor_run::PredictorRun;
use crate::reward_config::RewardKind;
use crate::reward_source::RewardSource;
use crate::rollout::rollout;
use crate::run_guard::{Fnv64, RunIdentity, RunLock, check_configs, check_len, prefix_hash};
use crate::train_config::{TrainConfig, TrainConfigError};
use crate::train_log::{CSV_HEADER, Files, io, open_truncated};
use crate::value_policy::{Mode, ValuePolicy};
use socnav_records::names::run;

pub use crate::train_log::TrainRow;
use socnav_eval::report::{write_episodes_csv, write_json};
use socnav_eval::{EpisodeStats, Metrics, Suite, SuiteError, aggregate, run_suite};
use socnav_nn::TensorFileError;
use socnav_policy::{OrcaRobot, RobotPolicy};
use socnav_sim::{ConfigError, CrowdEnv, EnvConfig, Outcome, Phase, ResetOptions, ScenarioError};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// A training run that cannot go on.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// Invalid environment configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A scene could not be sampled.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// Validation or test failed.
    #[error(transparent)]
    Suite(#[from] SuiteError),
    /// A checkpoint or model file problem.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// Invalid train configuration.
    #[error(transparent)]
    TrainConfig(#[from] TrainConfigError),
    /// Writing a tensor file failed.
    #[error(transparent)]
    Tensor(#[from] TensorFileError),
    /// A run's saved state cannot be resumed (mismatched or corrupt).
    #[error("cannot resume: {0}")]
    Resume(String),
    /// Another process is writing into the run directory.
    #[error(
        "{dir} is in use by {holder} (its train.lock is held): wait for that run to end, or \
         train into another --output"
    )]
    Locked {
        /// The run directory.
        dir: String,
        /// Who holds the lock (the process id it recorded).
        holder: String,
    },
    /// A loss or a weight became NaN or infinite: the run stops, its last checkpoint and
    /// model files (written before) are kept.
    #[error(
        "training diverged: {what} at {stage} {at} is {value}; the run stopped without saving \
         it (an earlier checkpoint and model.safetensors, if any, are kept). Lower the \
         learning rate (imitation.learning_rate / rl.learning_rate) or the reward scale"
    )]
    Diverged {
        /// What became non-finite (`the loss`, `a weight`, `the reward predictor's loss`).
        what: &'static str,
        /// The stage (`imitation epoch`, `RL episode`, `predictor fit after RL episode`).
        stage: &'static str,
        /// The epoch or episode.
        at: usize,
        /// The value.
        value: f64,
    },
    /// The configuration cannot train this policy.
    #[error("cannot train {policy}: {reason}")]
    Unsupported {
        /// The policy.
        policy: &'static str,
        /// Why.
        reason: String,
    },
    /// Other I/O.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The error.
        source: std::io::Error,
    },
}

/// The reset of every training episode: the next training case, against the crowd (a
/// policy that is not multi-agent gets CrowdNav's single human instead, see [`rollout`]).
pub(crate) const TRAINING_CASE: ResetOptions = ResetOptions {
    phase: Phase::Train,
    case: None,
    multiagent: true,
};

/// Receives progress (the CLI draws bars from it).
pub trait TrainObserver {
    /// A stage starts with `total` units (episodes or epochs).
    fn stage(&mut self, _name: &str, _total: usize, _done: usize) {}
    /// A row was written.
    fn row(&mut self, _row: &TrainRow) {}
    /// A line for the log.
    fn log(&mut self, _line: &str) {}
}

/// An observer that ignores everything.
pub struct Silent;
impl TrainObserver for Silent {}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct TrainSummary {
    /// The trained network.
    pub net: ValueNetwork,
    /// Final test metrics (if `test_episodes > 0`).
    pub test: Option<Metrics>,
    /// Wall time of this invocation, seconds.
    pub wall_seconds: f64,
    /// Environment steps simulated in this invocation.
    pub env_steps: u64,
}

/// A training run in a directory.
pub struct TrainRun {
    /// Output directory.
    pub dir: PathBuf,
    /// Training configuration.
    pub config: TrainConfig,
    /// Environment configuration.
    pub env: EnvConfig,
}

impl TrainRun {
    /// The name recorded in checkpoints for the configured reward.
    pub fn reward_name(&self) -> Result<String, TrainError> {
        let r = &self.config.reward;
        Ok(match r.source {
            RewardKind::Predictor => format!("predictor({})", r.objective_order()?.names()),
            _ => r.fixed_source()?.map(|s| s.name()).unwrap_or_default(),
        })
    }

    fn evaluate(
        &self,
        net: &ValueNetwork,
        reward: &Arc<dyn RewardSource>,
        phase: Phase,
        episodes: usize,
    ) -> Result<(Metrics, Vec<socnav_sim::EpisodeLog>), TrainError> {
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
        let logs = run_suite(
            &suite,
            &|| Box::new(policy.clone()) as Box<dyn RobotPolicy>,
            self.config.batch_parts.max(1),
            &|_| {},
        )?;
        let stats: Vec<EpisodeStats> = logs
            .iter()
            .map(|l| EpisodeStats::of(l, self.config.gamma))
            .collect();
        Ok((
            aggregate(&stats, self.env.env.time_limit, self.env.env.time_step),
            logs,
        ))
    }

    /// Trains from scratch (`resume = false`; the directory is created) or continues from
    /// `checkpoint.safetensors` (`resume = true`).
    pub fn run(
        &self,
        resume: bool,
        observer: &mut dyn TrainObserver,
    ) -> Result<TrainSummary, TrainError> {
        let start = Instant::now();
        let cfg = &self.config;
        // Fail now, not after hours of training.
        if cfg.test_episodes > self.env.env.test_size as usize {
            return Err(TrainError::Suite(SuiteError::TooManyEpisodes {
                episodes: cfg.test_episodes,
                phase: "test",
                available: self.env.env.test_size as u64,
            }));
        }
        if self.env.sim.human_num == 0 {
            return Err(TrainError::Unsupported {
                policy: cfg.policy.name(),
                reason: "the environment has no humans (sim.human_num = 0), and a value \
                         network's input is one row per human: set sim.human_num >= 1"
                    .into(),
            });
        }
        std::fs::create_dir_all(&self.dir)
            .map_err(io(format!("creating {}", self.dir.display())))?;
        let _lock = RunLock::acquire(&self.dir)?;
        let ckpt_path = self.dir.join(run::CHECKPOINT);
        let kin = self.env.robot.kinematics;
        let net = ValueNetwork::new(cfg.policy, kin, cfg.seed);
        let memory = ReplayMemory::new(cfg.capacity, net.encoding().row_width());
        let mut learner = Learner::new(
            net,
            memory,
            cfg.imitation.learning_rate,
            cfg.momentum,
            cfg.batch_parts,
            cfg.seed ^ 0x5eed_ba7c,
        );
        let mut env = CrowdEnv::new(self.env.clone())?;
        let mut progress = Progress {
            version: 1,
            policy: cfg.policy,
            kinematics: kin,
            reward: self.reward_name()?,
            stage: Stage::Imitation,
            episode: 0,
            rng_state: String::new(),
            env_counters: [0; 3],
            memory_position: 0,
            optim_started: false,
            learning_rate: cfg.imitation.learning_rate as f32,
            csv_bytes: 0,
            log_bytes: 0,
            predictor_file: None,
            predictor_csv_bytes: 0,
            identity: None,
            imitation_epoch: None,
        };
        let mut keep = None;
        // The FNV-1a of what train.csv and train.log keep: verified on resume, the header
        // of a new run.
        let mut hashes = (Fnv64::of(CSV_HEADER.as_bytes()), Fnv64::default());
        if resume {
            progress = checkpoint::load(&ckpt_path, &mut learner, &self.reward_name()?)?;
            // Nothing in the directory changes before its records are known to be this
            // checkpoint's own.
            hashes = self.check_resumable(&progress)?;
            // A finished run whose schedule was extended goes on with its RL episodes.
            if progress.stage == Stage::Done && progress.episode < cfg.rl.episodes {
                progress.stage = Stage::Rl;
            }
            env.set_counters(progress.env_counters);
            keep = Some((progress.csv_bytes, progress.log_bytes));
        } else {
            let write = |name: &str, text: String| {
                std::fs::write(self.dir.join(name), text).map_err(io(format!("writing {name}")))
            };
            write(run::CONFIG_TOML, cfg.to_toml_string())?;
            write(run::ENV_TOML, self.env.to_toml_string())?;
        }
        let (csv, csv_bytes) = open_truncated(
            &self.dir.join(run::TRAIN_CSV),
            keep.map(|k| k.0),
            CSV_HEADER,
        )?;
        let (log, log_bytes) =
            open_truncated(&self.dir.join(run::TRAIN_LOG), keep.map(|k| k.1), "")?;
        let mut files = Files {
            csv,
            log,
            csv_bytes,
            log_bytes,
            csv_fnv: hashes.0,
            log_fnv: hashes.1,
        };
        let gamma_bar = self.gamma_bar();
        let mut env_steps = 0u64;
        // Wall time counts on across resumes (the kept rows' last time plus this process's).
        let wall_offset = if resume {
            crate::train_log::last_wall_seconds(&self.dir.join(run::TRAIN_CSV)).unwrap_or(0.0)
        } else {
            0.0
        };
        let wall = |s: &Instant| wall_offset + s.elapsed().as_secs_f64();

        // The training reward: fixed, or the predictor this run fits.
        let mut predictor = match cfg.reward.source {
            RewardKind::Predictor => {
                let mut p = PredictorRun::new(
                    &self.dir,
                    &cfg.reward.predictor,
                    cfg.reward.objective_order()?,
                    kin,
                    learner.net.encoding().row_width(),
                    cfg.seed ^ 0x00f0_f0f0,
                    keep.map(|_| progress.predictor_csv_bytes),
                )?;
                if let Some(file) = progress.predictor_file.as_ref().filter(|_| resume) {
                    p.load(&self.dir.join(file))?;
                }
                Some(p)
            }
            _ => None,
        };
        if resume {
            // Only now that the checkpoint (and predictor) loaded is the run's config.toml
            // rewritten, so a resume that fails leaves the run exactly as it was (an
            // `--extend-to` is not half applied).
            let text = cfg.to_toml_string();
            socnav_eval::report::write_atomic(&self.dir.join(run::CONFIG_TOML), |w| {
                w.write_all(text.as_bytes())
            })
            .map_err(io("updating config.toml".to_string()))?;
        }
        let reward = self.reward_source(predictor.as_ref())?;

        if progress.stage == Stage::Imitation {
            if progress.imitation_epoch.is_none() {
                env_steps += self.demonstrations(
                    &mut learner,
                    &mut env,
                    predictor.as_mut(),
                    &reward,
                    &mut files,
                    observer,
                    &|| wall(&start),
                )?;
                learner.reset_optimizer(cfg.imitation.learning_rate);
                // The demonstrations are stored: a kill from here on keeps them.
                progress.imitation_epoch = Some(0);
                self.checkpoint(&learner, &mut progress, &env, &files, predictor.as_ref())?;
            }
            let first = progress.imitation_epoch.unwrap_or(0);
            observer.stage("imitation epochs", cfg.imitation.epochs, first);
            for epoch in first..cfg.imitation.epochs {
                let loss = learner.optimize_epoch(cfg.batch_size);
                finite_loss(loss, "imitation epoch", epoch)?;
                let row = TrainRow {
                    stage: "il_epoch",
                    episode: epoch,
                    loss: Some(loss),
                    wall_seconds: wall(&start),
                    ..Default::default()
                };
                files.write_row(&row)?;
                observer.row(&row);
                progress.imitation_epoch = Some(epoch + 1);
                if epoch + 1 < cfg.imitation.epochs
                    && (epoch + 1).is_multiple_of(cfg.imitation.checkpoint_interval)
                {
                    self.checkpoint(&learner, &mut progress, &env, &files, predictor.as_ref())?;
                }
            }
            files.log(
                &format!(
                    "imitation done: {} samples in memory, {:.1} s",
                    learner.memory.len(),
                    wall(&start)
                ),
                observer,
            )?;
            learner.reset_optimizer(cfg.rl.learning_rate);
            learner.update_target();
            progress.stage = Stage::Rl;
            progress.episode = 0;
            progress.imitation_epoch = None;
            self.checkpoint(&learner, &mut progress, &env, &files, predictor.as_ref())?;
        }

        if progress.stage == Stage::Rl {
            let mut policy = self.explorer(&learner.net, &reward);
            observer.stage("rl episodes", cfg.rl.episodes, progress.episode);
            while progress.episode < cfg.rl.episodes {
                let episode = progress.episode;
                let epsilon = cfg.epsilon(episode);
                if episode.is_multiple_of(cfg.rl.evaluation_interval) {
                    let (m, _) = self.evaluate(
                        &learner.net,
                        &reward,
                        Phase::Val,
                        self.env.env.val_size as usize,
                    )?;
                    files.log(
                        &format!("episode {episode}: validation success {:.3}, collision {:.3}, nav time {:.2}, reward {:.4}", m.success_rate, m.collision_rate, m.nav_time, m.discounted_reward),
                        observer,
                    )?;
                    let row = TrainRow {
                        stage: "val",
                        episode,
                        metrics: Some(m),
                        wall_seconds: wall(&start),
                        ..Default::default()
                    };
                    files.write_row(&row)?;
                    observer.row(&row);
                }
                policy.set_network(Arc::new(learner.net.clone()));
                policy.epsilon = epsilon;
                let t0 = Instant::now();
                let mut last = None;
                let mut steps = 0;
                for _ in 0..cfg.rl.sample_episodes {
                    let r = rollout(
                        &mut env,
                        &mut policy,
                        &learner.net,
                        &*reward,
                        cfg.gamma,
                        TRAINING_CASE,
                    )?;
                    steps += r.steps.len();
                    if let Some(p) = predictor.as_mut() {
                        p.data.push_rollout(&r);
                    }
                    store_rl_episode(&mut learner, &r, cfg.rl.store_timeouts, gamma_bar);
                    last = Some(r);
                }
                let sps = steps as f64 / t0.elapsed().as_secs_f64().max(1e-9);
                env_steps += steps as u64;
                let loss = learner.optimize_batches(cfg.rl.batches_per_episode, cfg.batch_size);
                finite_loss(loss, "RL episode", episode)?;
                progress.episode += 1;
                if progress
                    .episode
                    .is_multiple_of(cfg.rl.target_update_interval)
                {
                    learner.update_target();
                }
                if let Some(p) = predictor.as_mut()
                    && let Some(row) = p.maybe_refit(progress.episode)?
                {
                    if !row.loss.is_finite() {
                        return Err(TrainError::Diverged {
                            what: "the reward predictor's loss",
                            stage: "the refit after RL episode",
                            at: progress.episode,
                            value: f64::from(row.loss),
                        });
                    }
                    files.log(
                        &format!(
                            "episode {}: reward predictor refit, loss {:.4}, held-out accuracy state {:.3}, segment {:.3}",
                            progress.episode, row.loss, row.accuracy.state, row.accuracy.segment
                        ),
                        observer,
                    )?;
                }
                let r = last.expect("at least one sample episode");
                let row = TrainRow {
                    stage: "rl",
                    episode,
                    outcome: Some(r.outcome.name()),
                    time: Some(r.time),
                    discounted_return: Some(r.discounted_return),
                    epsilon: Some(epsilon),
                    loss: Some(loss),
                    wall_seconds: wall(&start),
                    steps_per_second: Some(sps),
                    ..Default::default()
                };
                files.write_row(&row)?;
                observer.row(&row);
                if progress.episode.is_multiple_of(cfg.rl.checkpoint_interval)
                    || progress.episode == cfg.rl.episodes
                {
                    if progress.episode == cfg.rl.episodes {
                        progress.stage = Stage::Done;
                    }
                    self.checkpoint(&learner, &mut progress, &env, &files, predictor.as_ref())?;
                }
            }
            progress.stage = Stage::Done;
        }

        self.save_models(&learner.net, predictor.as_ref())?;
        if env.skipped_train_cases() > 0 {
            files.log(
                &format!(
                    "skipped {} training case(s) whose scene could not be sampled \
                     (env.skip_infeasible_train_cases)",
                    env.skipped_train_cases()
                ),
                observer,
            )?;
        }
        let mut test = None;
        if cfg.test_episodes > 0 {
            let (m, logs) = self.evaluate(&learner.net, &reward, Phase::Test, cfg.test_episodes)?;
            let dir = self.dir.join(run::TEST_DIR);
            std::fs::create_dir_all(&dir).map_err(io("creating test/"))?;
            write_json(&dir.join(socnav_records::names::eval::METRICS_JSON), &m)
                .map_err(io("writing test/metrics.json"))?;
            let stats: Vec<EpisodeStats> = logs
                .iter()
                .map(|l| EpisodeStats::of(l, cfg.gamma))
                .collect();
            write_episodes_csv(&dir.join(socnav_records::names::eval::EPISODES_CSV), &stats)
                .map_err(io("writing test/episodes.csv"))?;
            files.log(
                &format!(
                    "test ({} cases): success {:.3}, collision {:.3}, nav time {:.2}, reward {:.4}",
                    cfg.test_episodes,
                    m.success_rate,
                    m.collision_rate,
                    m.nav_time,
                    m.discounted_reward
                ),
                observer,
            )?;
            let row = TrainRow {
                stage: "test",
                episode: progress.episode,
                metrics: Some(m.clone()),
                wall_seconds: wall(&start),
                ..Default::default()
            };
            files.write_row(&row)?;
            observer.row(&row);
            test = Some(m);
        }
        Ok(TrainSummary {
            net: learner.net,
            test,
            wall_seconds: wall(&start),
            env_steps,
        })
    }

    /// Imitation learning's first half: the ORCA demonstrations, played and stored in the
    /// replay memory with their `il` rows (with a predictor: collected, the predictor warmed
    /// up on them, their rewards recomputed, then stored). Returns the env steps played.
    #[allow(clippy::too_many_arguments)]
    fn demonstrations(
        &self,
        learner: &mut Learner,
        env: &mut CrowdEnv,
        mut predictor: Option<&mut PredictorRun>,
        reward: &Arc<dyn RewardSource>,
        files: &mut Files,
        observer: &mut dyn TrainObserver,
        wall: &dyn Fn() -> f64,
    ) -> Result<u64, TrainError> {
        let cfg = &self.config;
        let gamma_bar = self.gamma_bar();
        let per_step = self.env.env.time_step * self.env.robot.v_pref;
        let mut env_steps = 0u64;
        files.log(
            &format!(
                "imitation learning: {} ORCA demonstrations, {} epochs",
                cfg.imitation.episodes, cfg.imitation.epochs
            ),
            observer,
        )?;
        let mut demo = self.demonstrator();
        observer.stage("imitation episodes", cfg.imitation.episodes, 0);
        // With a predictor the demonstrations wait for its warm-up fit (their rewards are
        // recomputed with it); otherwise each is stored at once.
        let mut demos = Vec::new();
        for i in 0..cfg.imitation.episodes {
            let t0 = Instant::now();
            let r = rollout(
                env,
                &mut demo,
                &learner.net,
                &**reward,
                cfg.gamma,
                TRAINING_CASE,
            )?;
            env_steps += r.steps.len() as u64;
            let sps = r.steps.len() as f64 / t0.elapsed().as_secs_f64().max(1e-9);
            if let Some(p) = predictor.as_mut() {
                p.data.push_rollout(&r);
                demos.push((r, sps));
            } else {
                let row = store_demo(learner, &r, sps, i, gamma_bar, wall());
                files.write_row(&row)?;
                observer.row(&row);
            }
        }
        if let Some(p) = predictor {
            let row = p.warm_up(cfg.seed)?;
            if !row.loss.is_finite() {
                return Err(TrainError::Diverged {
                    what: "the reward predictor's loss",
                    stage: "its warm-up on imitation episode",
                    at: cfg.imitation.episodes,
                    value: f64::from(row.loss),
                });
            }
            files.log(
                &format!(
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
                ),
                observer,
            )?;
            for (i, (mut r, sps)) in demos.drain(..).enumerate() {
                p.rescore(&mut r, cfg.gamma, per_step);
                let row = store_demo(learner, &r, sps, i, gamma_bar, wall());
                files.write_row(&row)?;
                observer.row(&row);
            }
        }
        Ok(env_steps)
    }

    /// The identity this run's checkpoints record (the record hashes filled in by
    /// [`TrainRun::checkpoint`]).
    pub(crate) fn identity(&self, csv_fnv: String, log_fnv: String) -> RunIdentity {
        RunIdentity {
            config: self.config.to_toml_string(),
            env: self.env.to_toml_string(),
            csv_fnv,
            log_fnv,
        }
    }

    /// Refuses to resume from `progress` into this run unless the checkpoint is this run's
    /// own: within its schedule, written with its configuration, and its records (train.csv,
    /// train.log, predictor.csv) still hold at least what it recorded, byte for byte.
    /// Changes nothing on disk. Returns the FNV-1a of the kept train.csv and train.log.
    fn check_resumable(&self, progress: &Progress) -> Result<(Fnv64, Fnv64), TrainError> {
        if progress.episode > self.config.rl.episodes {
            return Err(TrainError::Resume(format!(
                "the checkpoint is at RL episode {}, beyond this run's rl.episodes {}: it \
                 belongs to another run (or config.toml was edited)",
                progress.episode, self.config.rl.episodes
            )));
        }
        if let Some(id) = &progress.identity {
            check_configs(
                id,
                &self.config.to_toml_string(),
                &self.env.to_toml_string(),
            )?;
        }
        let mut hashes = [Fnv64::default(); 2];
        for (hash_out, (name, bytes, recorded)) in hashes.iter_mut().zip([
            (
                run::TRAIN_CSV,
                progress.csv_bytes,
                progress.identity.as_ref().map(|i| &i.csv_fnv),
            ),
            (
                run::TRAIN_LOG,
                progress.log_bytes,
                progress.identity.as_ref().map(|i| &i.log_fnv),
            ),
        ]) {
            let hash = prefix_hash(&self.dir.join(name), bytes)?;
            *hash_out = hash;
            if let Some(r) = recorded.filter(|r| **r != hash.hex()) {
                return Err(TrainError::Resume(format!(
                    "the first {bytes} bytes of {} are not the ones the checkpoint recorded \
                     (FNV-1a {} now, {r} recorded): the checkpoint belongs to another run, or \
                     the file was edited; restore it, or start a new run in another --output",
                    self.dir.join(name).display(),
                    hash.hex()
                )));
            }
        }
        if progress.predictor_file.is_some() {
            check_len(
                &self.dir.join(run::PREDICTOR_CSV),
                progress.predictor_csv_bytes,
            )?;
        }
        Ok((hashes[0], hashes[1]))
    }

    /// The discount between two stored states, `gamma^(dt * v_pref)`: CrowdNav's TD target.
    pub(crate) fn gamma_bar(&self) -> f64 {
        self.config
            .gamma
            .powf(self.env.env.time_step * self.env.robot.v_pref)
    }

    /// The training reward: the predictor this run fits, or its fixed source.
    pub(crate) fn reward_source(
        &self,
        predictor: Option<&PredictorRun>,
    ) -> Result<Arc<dyn RewardSource>, TrainError> {
        Ok(match predictor {
            Some(p) => p.source(),
            None => self
                .config
                .reward
                .fixed_source()?
                .expect("fixed reward kinds have a source"),
        })
    }

    /// The exploring policy of the RL episodes on `net` (epsilon set per episode).
    pub(crate) fn explorer(
        &self,
        net: &ValueNetwork,
        reward: &Arc<dyn RewardSource>,
    ) -> ValuePolicy {
        let mut policy = ValuePolicy::new(
            Arc::new(net.clone()),
            reward.clone(),
            self.config.gamma,
            self.env.robot.kinematics,
            self.env.robot.max_rotation,
        );
        policy.mode = Mode::Explore;
        policy
    }

    /// The ORCA demonstrator of imitation learning (with CrowdNav's safety space for an
    /// invisible robot).
    pub(crate) fn demonstrator(&self) -> OrcaRobot {
        let safety = if self.env.robot.visible {
            0.0
        } else {
            self.config.imitation.safety_space
        };
        OrcaRobot::new(safety, self.env.orca.clone(), self.env.env.time_step)
            .with_multiagent(self.config.policy.multiagent())
    }

    /// Writes `reward_model.safetensors` (predictor runs) and then `model.safetensors`,
    /// which records the reward model's fingerprint and what else of the training using it
    /// needs: the two files in a run directory always belong together, and a kill between
    /// the writes leaves a pair that evaluation refuses rather than one it misreads.
    fn save_models(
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

    fn checkpoint(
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

/// Stops a run whose loss went non-finite (NaN or infinite) before anything of it is saved.
fn finite_loss(loss: f32, stage: &'static str, at: usize) -> Result<(), TrainError> {
    if loss.is_finite() {
        Ok(())
    } else {
        Err(TrainError::Diverged {
            what: "the loss",
            stage,
            at,
            value: f64::from(loss),
        })
    }
}

/// Stores an RL episode as CrowdNav does: successes and collisions as TD targets, and
/// timeouts too (bootstrapped from their last state) when `store_timeouts` is set.
pub(crate) fn store_rl_episode(
    learner: &mut Learner,
    r: &crate::rollout::Rollout,
    store_timeouts: bool,
    gamma_bar: f64,
) {
    if matches!(r.outcome, Outcome::ReachGoal | Outcome::Collision { .. }) {
        learner.store_td(&r.steps, gamma_bar);
    } else if store_timeouts && r.outcome == Outcome::Timeout {
        learner.store_truncated(&r.steps, &r.final_rows, gamma_bar);
    }
}

/// Stores a demonstration (successes and collisions only, as CrowdNav) and returns its row.
fn store_demo(
    learner: &mut Learner,
    r: &crate::rollout::Rollout,
    steps_per_second: f64,
    episode: usize,
    gamma_bar: f64,
    wall_seconds: f64,
) -> TrainRow {
    if matches!(r.outcome, Outcome::ReachGoal | Outcome::Collision { .. }) {
        learner.store_imitation(&r.steps, gamma_bar);
    }
    TrainRow {
        stage: "il",
        episode,
        outcome: Some(r.outcome.name()),
        time: Some(r.time),
        discounted_return: Some(r.discounted_return),
        wall_seconds,
        steps_per_second: Some(steps_per_second),
        ..Default::default()
    }
}
