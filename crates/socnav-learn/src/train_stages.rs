//! The stages of a training run, each a method over one open [`Session`]: the ORCA
//! demonstrations (with the reward predictor's warm-up for SARL_f), the imitation epochs,
//! the RL episodes with their validations, the final save and the test; and the
//! checkpoint that any of them writes. [`crate::trainer`] opens the session and calls the
//! stages in order; the session carries the observer, so every row and log line reaches it
//! and its answer (stop or go on) is honoured at the next checkpointable point.
//!
//! The stages are files of one concept each, all `impl TrainRun` blocks over this
//! module's [`Session`]: `train_stages_imitation`, `train_stages_rl`,
//! `train_stages_test` (finish, test and the shared evaluation) and
//! `train_stages_checkpoint`.

use crate::checkpoint::Progress;
use crate::learner::Learner;
use crate::predictor_run::PredictorRun;
use crate::reward_source::RewardSource;
use crate::run_guard::RunLock;
use crate::train_error::TrainError;
use crate::train_events::{TrainEvent, TrainObserver, TrainRow, TrainStage};
use crate::train_log::Files;
use socnav_sim::CrowdEnv;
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
