//! What a goal-seeking training run is asked to do ([`GoalTrainRequest`]: the supervised
//! regressor's [`SlRecipe`] or the DQN's [`DqnRecipe`], the output directory), what it
//! reports while it runs ([`TrainEvent`]) and what it returns ([`GoalTrainSummary`]).
//! Plain data, filled in by a front end from its inputs (the CLI from its flags) and run
//! by [`train_goal`](crate::train_goal); the settings files are read there.

use crate::dagger::DaggerRound;
use crate::dagger_settings::{DaggerOverrides, DaggerSettings};
use crate::dqn::CurvePoint;
use crate::dqn_config::DqnConfig;
use crate::settings_file::{SettingsError, read_settings};
use crate::sl_config::SlConfig;
use crate::summary::Summary;
use serde::de::DeserializeOwned;
use socnav_goal::ExpertParams;
use std::path::PathBuf;

/// One training run: what to train and where its files go.
#[derive(Clone, Debug, PartialEq)]
pub struct GoalTrainRequest {
    /// The controller and its inputs.
    pub recipe: TrainRecipe,
    /// The run directory (model, metrics, curves, figures); refused when not empty
    /// unless `force`.
    pub output: PathBuf,
    /// Also write the model to this file (e.g. `models/goal-dqn.safetensors`).
    pub save_model: Option<PathBuf>,
    /// Delete the output directory's contents first.
    pub force: bool,
}

/// Which controller a run trains, with its inputs.
#[derive(Clone, Debug, PartialEq)]
pub enum TrainRecipe {
    /// The supervised regressor on demonstrations (optionally with DAgger rounds); boxed,
    /// being four times the DQN's size.
    Sl(Box<SlRecipe>),
    /// The DQN on maps.
    Dqn(DqnRecipe),
}

/// The supervised regressor's inputs: demonstrations, maps, settings files and the
/// values that override them.
#[derive(Clone, Debug, PartialEq)]
pub struct SlRecipe {
    /// Demonstration files (at least one).
    pub demos: Vec<PathBuf>,
    /// The maps of the DAgger rounds (needed with rounds); the first also hosts the run
    /// the regressor drives after training (none without maps).
    pub maps: Vec<PathBuf>,
    /// The `SlConfig` settings: the defaults, a file (TOML or JSON) or a recipe's `[sl]`.
    pub config: SettingsSource<SlConfig>,
    /// Overrides the file's seed.
    pub seed: Option<u64>,
    /// Overrides the file's epochs.
    pub epochs: Option<usize>,
    /// The `DaggerSettings`: the defaults, a file (TOML or JSON, e.g.
    /// `configs/goal/dagger.toml`) or a recipe's `[dagger]`.
    pub dagger_config: SettingsSource<DaggerSettings>,
    /// Overrides of the DAgger settings.
    pub dagger: DaggerOverrides,
    /// The expert that labels the DAgger rounds and the driven run (checked when used).
    pub expert: ExpertParams,
}

/// The DQN's inputs: training maps, the settings file and its overrides.
#[derive(Clone, Debug, PartialEq)]
pub struct DqnRecipe {
    /// Training maps (at least one; episodes cycle through them).
    pub maps: Vec<PathBuf>,
    /// The `DqnConfig` settings: the defaults, a file (TOML or JSON) or a recipe's `[dqn]`.
    pub config: SettingsSource<DqnConfig>,
    /// Overrides the file's seed.
    pub seed: Option<u64>,
    /// Overrides the file's environment steps.
    pub steps: Option<usize>,
}

/// Where a run's settings come from, before the overrides are applied.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum SettingsSource<T> {
    /// The defaults.
    #[default]
    Defaults,
    /// A settings file (TOML, or JSON when the name ends in `.json`; every field
    /// optional), read by [`train_goal`](crate::train_goal).
    File(PathBuf),
    /// Settings already read (a recipe's section, `recipe`); `origin` names them
    /// in errors, e.g. `configs/goal/sl-dagger.toml [sl]`.
    Given {
        /// The settings (boxed: a `DqnConfig` is large).
        settings: Box<T>,
        /// Where they came from.
        origin: String,
    },
}

impl<T> SettingsSource<T> {
    /// A file when `path` is given, the defaults otherwise.
    pub fn file_or_defaults(path: Option<PathBuf>) -> Self {
        path.map_or(Self::Defaults, Self::File)
    }

    /// The settings (read from the file if one is given) and the name their errors give
    /// (none for the defaults).
    pub(crate) fn resolve(&self) -> Result<(T, Option<String>), SettingsError>
    where
        T: DeserializeOwned + Default + Clone,
    {
        match self {
            Self::Defaults => Ok((T::default(), None)),
            Self::File(p) => Ok((read_settings(Some(p))?, Some(p.display().to_string()))),
            Self::Given { settings, origin } => Ok(((**settings).clone(), Some(origin.clone()))),
        }
    }
}

/// What a training run counts while it trains.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrainStage {
    /// Supervised epochs (plain behaviour cloning).
    Epochs,
    /// DAgger rounds.
    DaggerRounds,
    /// DQN environment steps.
    Steps,
}

/// Progress of a training run, in order: one `Started`, then `Epoch`s, `Round`s or
/// `Steps` and `Evaluation`s, then `Trained` before the files are written.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TrainEvent<'a> {
    /// Training starts: `total` units of `stage` to go.
    Started {
        /// What is counted.
        stage: TrainStage,
        /// How many.
        total: u64,
    },
    /// A supervised epoch ended with this training loss.
    Epoch {
        /// The epoch's loss.
        loss: f32,
    },
    /// A DAgger round ended.
    Round(&'a DaggerRound),
    /// DQN: environment steps done so far.
    Steps(usize),
    /// DQN: a greedy evaluation point.
    Evaluation(&'a CurvePoint),
    /// Training is over; the run's files are written next.
    Trained,
}

/// What a finished run reports (its files are in the run directory).
#[derive(Clone, Debug, PartialEq)]
pub enum GoalTrainSummary {
    /// The supervised regressor.
    Sl(SlRunSummary),
    /// The DQN.
    Dqn(DqnRunSummary),
}

impl GoalTrainSummary {
    /// The run as one line (frames and errors, or steps and the last evaluation); none for
    /// a DQN run without an evaluation.
    pub fn line(&self) -> Option<String> {
        match self {
            Self::Sl(s) => Some(format!(
                "supervised regressor: {} train / {} test frames, test RMSE v {:.3} m/s, omega {:.3} rad/s (train {:.3} / {:.3}); {:.1} s",
                s.train_frames,
                s.test_frames,
                s.rmse_v,
                s.rmse_omega,
                s.train_rmse.0,
                s.train_rmse.1,
                s.seconds
            )),
            Self::Dqn(s) => s.final_eval.as_ref().map(|e| {
                format!(
                    "DQN: {} steps, {} episodes in {:.0} s ({:.0} steps/s); last greedy evaluation: success {:.0}%, distance {:.2} m",
                    s.steps,
                    s.episodes,
                    s.seconds,
                    s.steps_per_second(),
                    100.0 * e.success_rate,
                    e.distance_mean
                )
            }),
        }
    }
}

/// The supervised regressor's run: its first member's frames and errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlRunSummary {
    /// Training frames.
    pub train_frames: usize,
    /// Held-out test frames.
    pub test_frames: usize,
    /// Test RMSE of v, m/s.
    pub rmse_v: f64,
    /// Test RMSE of omega, rad/s.
    pub rmse_omega: f64,
    /// Training-set RMSE of v and omega.
    pub train_rmse: (f64, f64),
    /// Members in the model file.
    pub members: usize,
    /// Wall-clock seconds of the whole run.
    pub seconds: f64,
}

/// The DQN's run.
#[derive(Clone, Debug, PartialEq)]
pub struct DqnRunSummary {
    /// Environment steps trained.
    pub steps: usize,
    /// Training episodes.
    pub episodes: usize,
    /// Wall-clock seconds of training.
    pub seconds: f64,
    /// The last greedy evaluation, if any.
    pub final_eval: Option<Summary>,
}

impl DqnRunSummary {
    /// Environment steps per wall-clock second of training.
    pub fn steps_per_second(&self) -> f64 {
        self.steps as f64 / self.seconds.max(1e-9)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_summary_is_one_line_and_a_dqn_run_without_evaluation_none() {
        let sl = GoalTrainSummary::Sl(SlRunSummary {
            train_frames: 90,
            test_frames: 10,
            rmse_v: 0.1,
            rmse_omega: 0.2,
            train_rmse: (0.05, 0.15),
            members: 1,
            seconds: 1.5,
        });
        assert_eq!(
            sl.line().unwrap(),
            "supervised regressor: 90 train / 10 test frames, test RMSE v 0.100 m/s, omega \
             0.200 rad/s (train 0.050 / 0.150); 1.5 s"
        );
        let dqn = DqnRunSummary {
            steps: 100,
            episodes: 3,
            seconds: 2.0,
            final_eval: None,
        };
        assert_eq!(GoalTrainSummary::Dqn(dqn).line(), None);
    }
}
