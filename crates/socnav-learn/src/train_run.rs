//! The training run's definition and its pure parts: [`TrainRun`] (directory, schedule,
//! environment), the reward it trains on, the demonstrator and the exploring policy, the
//! TD discount, the identity its checkpoints record, and how episodes go into the replay
//! memory. No file is touched here; the stages that run and record live in
//! [`crate::train_stages`], the orchestration in [`crate::trainer`], and the checkpoint
//! rebuild in [`crate::checkpoint_rebuild`] reuses these pieces.

use crate::learner::Learner;
use crate::network::ValueNetwork;
use crate::predictor_run::PredictorRun;
use crate::reward_config::RewardKind;
use crate::reward_source::RewardSource;
use crate::run_guard::RunIdentity;
use crate::train_config::TrainConfig;
use crate::train_error::TrainError;
use crate::train_events::{RowStage, TrainRow};
use crate::value_policy::{Mode, ValuePolicy};
use socnav_policy::OrcaRobot;
use socnav_sim::{EnvConfig, Outcome, Phase, ResetOptions};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The reset of every training episode: the next training case, against the crowd (a
/// policy that is not multi-agent gets CrowdNav's single human instead, see [`rollout`]).
pub(crate) const TRAINING_CASE: ResetOptions = ResetOptions {
    phase: Phase::Train,
    case: None,
    multiagent: true,
};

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
    /// The run in `dir` as its own `config.toml` and `env.toml` describe it (what a resume
    /// trains on: flags cannot change a run), with `rl.episodes` raised to `extend_to` if
    /// given (which must be above it). The trainer saves the extended `config.toml` only
    /// once the checkpoint has loaded.
    pub fn existing(dir: &Path, extend_to: Option<usize>) -> Result<TrainRun, TrainError> {
        use socnav_records::names::run;
        let config_path = dir.join(run::CONFIG_TOML);
        let mut config = TrainConfig::load(&config_path)?;
        if let Some(n) = extend_to {
            if n <= config.rl.episodes {
                return Err(TrainError::Resume(format!(
                    "extending to {n} RL episodes: must be above the run's rl.episodes ({}) in {}",
                    config.rl.episodes,
                    config_path.display()
                )));
            }
            config.rl.episodes = n;
            config.validate()?;
        }
        let env = EnvConfig::load(&dir.join(run::ENV_TOML))?;
        Ok(TrainRun {
            dir: dir.to_path_buf(),
            config,
            env,
        })
    }

    /// A new run of `config` on `env` in `dir`: a directory with files in it is refused
    /// ([`TrainError::NotEmpty`]) unless `force`, which empties it first (never while
    /// another process writes into it). What every front end calls to start a run.
    pub fn start(
        dir: &Path,
        config: TrainConfig,
        env: EnvConfig,
        force: bool,
    ) -> Result<TrainRun, TrainError> {
        let non_empty =
            dir.is_dir() && std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_some());
        if non_empty {
            if !force {
                return Err(TrainError::NotEmpty {
                    dir: dir.display().to_string(),
                });
            }
            Self::clear_dir(dir)?;
        }
        Ok(TrainRun {
            dir: dir.to_path_buf(),
            config,
            env,
        })
    }

    /// The run in `dir` to resume from its checkpoint ([`TrainError::NoCheckpoint`]
    /// without one), extended to `extend_to` RL episodes if given (see
    /// [`TrainRun::existing`]).
    pub fn resumable(dir: &Path, extend_to: Option<usize>) -> Result<TrainRun, TrainError> {
        if !dir.join(socnav_records::names::run::CHECKPOINT).exists() {
            return Err(TrainError::NoCheckpoint {
                dir: dir.display().to_string(),
            });
        }
        Self::existing(dir, extend_to)
    }

    /// Empties the run directory `dir` for a new run, refusing while another process holds
    /// its lock (a directory some run is writing into is never cleared).
    pub fn clear_dir(dir: &Path) -> Result<(), TrainError> {
        let lock = crate::run_guard::RunLock::acquire(dir)?;
        std::fs::remove_dir_all(dir).map_err(|source| TrainError::Io {
            what: format!("clearing {}", dir.display()),
            source,
        })?;
        drop(lock);
        Ok(())
    }

    /// The name recorded in checkpoints for the configured reward.
    pub fn reward_name(&self) -> Result<String, TrainError> {
        let r = &self.config.reward;
        Ok(match r.source {
            RewardKind::Predictor => format!("predictor({})", r.objective_order()?.names()),
            _ => r.fixed_source()?.map(|s| s.name()).unwrap_or_default(),
        })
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
pub(crate) fn store_demo(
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
        stage: RowStage::Il,
        episode,
        outcome: Some(r.outcome.name()),
        time: Some(r.time),
        discounted_return: Some(r.discounted_return),
        wall_seconds,
        steps_per_second: Some(steps_per_second),
        ..Default::default()
    }
}
