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
//!
//! The parts: `train_run` defines the run, `train_stages` holds the
//! stages, [`crate::train_events`] what the observer sees and how it stops a run, and
//! [`crate::train_error`] the error. This module opens (or resumes) a run and calls the
//! stages in order.

use crate::checkpoint::{self, Progress, Stage};
use crate::learner::Learner;
use crate::memory::ReplayMemory;
use crate::network::ValueNetwork;
use crate::predictor_run::PredictorRun;
use crate::reward_config::RewardKind;
use crate::run_guard::{Fnv64, RunLock, check_configs, check_len, prefix_hash};
use crate::train_error::io;
use crate::train_log::{CSV_HEADER, Files, open_truncated};
use crate::train_stages::{Session, StageEnd};
use socnav_eval::{Metrics, SuiteError};
use socnav_records::names::run;
use socnav_sim::CrowdEnv;

pub use crate::train_error::TrainError;
pub use crate::train_events::{
    ControlFlow, Silent, TrainEvent, TrainObserver, TrainRow, TrainStage,
};
pub use crate::train_run::TrainRun;

/// What a run reports when it returns.
#[derive(Clone, Debug)]
pub struct TrainSummary {
    /// The trained network (so far, for a stopped run).
    pub net: ValueNetwork,
    /// Final test metrics (if `test_episodes > 0` and the run was not stopped).
    pub test: Option<Metrics>,
    /// Wall time of the run so far, seconds (counted on across resumes).
    pub wall_seconds: f64,
    /// Environment steps simulated in this invocation.
    pub env_steps: u64,
    /// The observer asked the run to stop: it is checkpointed where it stopped and goes on
    /// with `--resume` (`run(true, ..)`).
    pub stopped: bool,
}

impl TrainSummary {
    fn of(s: Session<'_>, test: Option<Metrics>, stopped: bool) -> Self {
        Self {
            wall_seconds: s.wall(),
            env_steps: s.env_steps,
            net: s.learner.net,
            test,
            stopped,
        }
    }
}

impl TrainRun {
    /// Trains from scratch (`resume = false`; the directory is created) or continues from
    /// `checkpoint.safetensors` (`resume = true`): imitation learning, the RL episodes, the
    /// model files, the test. The observer sees every stage, row and log line; if it asks to
    /// stop, the run checkpoints where it is and returns with `stopped` set (resume it
    /// later, bit for bit).
    pub fn run(
        &self,
        resume: bool,
        observer: &mut dyn TrainObserver,
    ) -> Result<TrainSummary, TrainError> {
        let mut s = self.open(resume, observer)?;
        if s.progress.stage == Stage::Imitation
            && self.imitation_stage(&mut s)? == StageEnd::Stopped
        {
            return Ok(TrainSummary::of(s, None, true));
        }
        if s.progress.stage == Stage::Rl && self.rl_stage(&mut s)? == StageEnd::Stopped {
            return Ok(TrainSummary::of(s, None, true));
        }
        self.finish_stage(&mut s)?;
        if s.stop_requested() {
            return Ok(TrainSummary::of(s, None, true));
        }
        let test = self.test_stage(&mut s)?;
        Ok(TrainSummary::of(s, test, false))
    }

    /// Opens the run: checks the schedule against the environment, takes the directory's
    /// lock, then either starts the records (`resume = false`) or loads the checkpoint and
    /// verifies that the records are its own before anything is written (`resume = true`).
    fn open<'o>(
        &self,
        resume: bool,
        observer: &'o mut dyn TrainObserver,
    ) -> Result<Session<'o>, TrainError> {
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
        let lock = RunLock::acquire(&self.dir)?;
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
        let files = Files {
            csv,
            log,
            csv_bytes,
            log_bytes,
            csv_fnv: hashes.0,
            log_fnv: hashes.1,
        };
        // Wall time counts on across resumes (the kept rows' last time plus this process's).
        let wall_offset = if resume {
            crate::train_log::last_wall_seconds(&self.dir.join(run::TRAIN_CSV)).unwrap_or(0.0)
        } else {
            0.0
        };

        // The training reward: fixed, or the predictor this run fits.
        let predictor = match cfg.reward.source {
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
            socnav_eval::write_atomic(&self.dir.join(run::CONFIG_TOML), |w| {
                w.write_all(text.as_bytes())
            })
            .map_err(io("updating config.toml".to_string()))?;
        }
        let reward = self.reward_source(predictor.as_ref())?;
        Ok(Session::new(
            learner,
            env,
            progress,
            files,
            predictor,
            reward,
            wall_offset,
            lock,
            observer,
        ))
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
}
