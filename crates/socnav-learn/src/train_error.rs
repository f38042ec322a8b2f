//! [`TrainError`], the one error of a training run (configuration, scenes, evaluation,
//! checkpoints, resumes, divergence, I/O), and the small helpers that build it. Its own
//! module so that the run's parts (records, guard, predictor, stages) depend on it rather
//! than on the trainer.

use crate::checkpoint_error::CheckpointError;
use crate::train_config_error::TrainConfigError;
use socnav_eval::SuiteError;
use socnav_nn::TensorFileError;
use socnav_sim::{ConfigError, ScenarioError};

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
    /// A new run's directory holds files (another run's, or anything else).
    #[error(
        "{dir} exists and is not empty: resume the run in it (--resume, resume=True) or \
         start over (--force, force=True)"
    )]
    NotEmpty {
        /// The run directory.
        dir: String,
    },
    /// A resume was asked for in a directory without a checkpoint.
    #[error(
        "{dir} has no checkpoint.safetensors to resume from (a run record whose checkpoint is \
         lost resumes with --from-model)"
    )]
    NoCheckpoint {
        /// The run directory.
        dir: String,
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

/// Maps an I/O error to a [`TrainError`] that says what was being done.
pub(crate) fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> TrainError {
    let what = what.into();
    move |source| TrainError::Io { what, source }
}

/// Stops a run whose loss went non-finite (NaN or infinite) before anything of it is saved.
pub(crate) fn finite_loss(loss: f32, stage: &'static str, at: usize) -> Result<(), TrainError> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_finite_loss_passes_and_nan_or_infinity_is_a_diverged_error_naming_the_step() {
        assert!(finite_loss(0.5, "RL episode", 3).is_ok());
        for bad in [f32::NAN, f32::INFINITY] {
            let e = finite_loss(bad, "RL episode", 3).unwrap_err().to_string();
            assert!(e.contains("the loss at RL episode 3"), "{e}");
        }
    }
}
