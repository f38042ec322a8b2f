//! [`ExperimentError`]: everything an experiment can fail with, each variant naming the
//! input (as its command-line flag, since that is how users set it) or the file at fault.
//! The messages are the ones `socnav experiment` has always printed. A variant that wraps
//! a cause says what was being done and keeps the cause as its
//! [`source`](std::error::Error::source) (print the chain, e.g. anyhow's `{:#}`, to see
//! both); the others carry the whole message.

use socnav_learn::LoadPolicyError;
use socnav_learn::TrainConfigError;
use socnav_learn::TrainError;
use std::path::PathBuf;

/// An experiment that cannot run, or a stage of one that failed.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// `humans` is empty.
    #[error("--humans needs at least one human count, e.g. 5,10,15,20")]
    NoHumans,
    /// A human count the environment refuses.
    #[error("--humans {humans}: environment for the experiment")]
    Humans {
        /// The count.
        humans: u32,
        /// Why the environment refuses it.
        source: socnav_sim::ConfigError,
    },
    /// `test_episodes` is 0 or more than CrowdNav's test cases.
    #[error(
        "--test-episodes must be in 1..={cases} (the CrowdNav test cases), got {test_episodes}"
    )]
    TestEpisodes {
        /// Asked for.
        test_episodes: usize,
        /// CrowdNav's test cases.
        cases: usize,
    },
    /// An unknown method name.
    #[error("--methods {name}: allowed sarl, sarl_f")]
    UnknownMethod {
        /// The name given.
        name: String,
    },
    /// Too few or too many objectives to permute.
    #[error("--objectives needs 1 to 4 objectives (4 gives 24 trainings), got {count}")]
    ObjectiveCount {
        /// How many were given.
        count: usize,
    },
    /// An objective order that does not parse.
    #[error(transparent)]
    Order(#[from] socnav_mo::OrderError),
    /// The schedule has no RL episode.
    #[error(
        "--episodes 0: the experiment compares what RL training makes of each method, so it \
         needs at least 1 RL episode (rl.episodes of {schedule})"
    )]
    NoRlEpisodes {
        /// Where the schedule came from.
        schedule: String,
    },
    /// The base config file (`--config`) does not load.
    #[error("loading the experiment's base config (--config)")]
    BaseConfig {
        /// The file.
        path: PathBuf,
        /// Why.
        source: TrainConfigError,
    },
    /// The schedule (after overrides) is invalid.
    #[error("the experiment's schedule")]
    Schedule {
        /// Why.
        source: TrainConfigError,
    },
    /// A training's config is invalid, or a run's saved one does not load (the message
    /// names the file).
    #[error(transparent)]
    TrainConfig(#[from] TrainConfigError),
    /// A run's saved environment does not load (the message names the file).
    #[error(transparent)]
    EnvConfig(#[from] socnav_sim::ConfigError),
    /// A run directory was trained with other settings than the plan's.
    #[error(
        "{} was trained with other settings than this call asks for ({}); \
         use another --output, or delete that directory to train it again",
        dir.display(),
        shown_differences(differences)
    )]
    SettingsDiffer {
        /// The run directory.
        dir: PathBuf,
        /// `field: saved in the run, planned now`, one per differing field.
        differences: Vec<String>,
    },
    /// Settings that do not parse back from their own TOML (a bug).
    #[error("settings do not parse back: {message}")]
    Unparsable {
        /// The parser's message.
        message: String,
    },
    /// A training failed.
    #[error(transparent)]
    Train(#[from] TrainError),
    /// A trained model does not load.
    #[error(transparent)]
    LoadPolicy(#[from] LoadPolicyError),
    /// An evaluation could not run.
    #[error(transparent)]
    Suite(#[from] socnav_eval::SuiteError),
    /// An evaluation's files could not be written.
    #[error(transparent)]
    WriteEval(#[from] socnav_eval::WriteError),
    /// A training record (`train.csv`, `predictor.csv`) or trajectory file is unreadable.
    #[error("{message}")]
    Record {
        /// The file.
        path: PathBuf,
        /// Why (the message names the file).
        message: String,
    },
    /// A trajectory file (`episodes.jsonl`) is unreadable.
    #[error("reading {}", path.display())]
    Trajectories {
        /// The file.
        path: PathBuf,
        /// Why.
        source: socnav_sim::LogError,
    },
    /// A plot or render failed.
    #[error(transparent)]
    Render(#[from] socnav_render::RenderError),
    /// A plot could not be written.
    #[error("writing {}", path.display())]
    WritePlot {
        /// The file.
        path: PathBuf,
        /// Why.
        source: socnav_render::RenderError,
    },
    /// A file-system operation failed.
    #[error("{action} {}", path.display())]
    Io {
        /// What was being done (`creating`, `writing`, `clearing the unfinished`, ...).
        action: &'static str,
        /// On what.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

impl ExperimentError {
    /// The message followed by every cause, joined by `": "` (what the CLI prints).
    pub fn full_message(&self) -> String {
        let mut s = self.to_string();
        let mut cause = std::error::Error::source(self);
        while let Some(c) = cause {
            s.push_str(": ");
            s.push_str(&c.to_string());
            cause = c.source();
        }
        s
    }

    /// An [`ExperimentError::Io`] maker for `map_err`.
    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
    ) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| Self::Io {
            action,
            path,
            source,
        }
    }

    /// An [`ExperimentError::Record`] maker for `map_err`.
    pub(crate) fn record<E: std::fmt::Display>(path: impl Into<PathBuf>) -> impl FnOnce(E) -> Self {
        let path = path.into();
        move |e| Self::Record {
            path,
            message: e.to_string(),
        }
    }
}

/// The first six differences, and how many more there are.
fn shown_differences(diffs: &[String]) -> String {
    let shown = diffs.iter().take(6).map(String::as_str).collect::<Vec<_>>();
    let more = diffs.len() - shown.len();
    let tail = if more > 0 {
        format!("; and {more} more")
    } else {
        String::new()
    };
    format!("{}{tail}", shown.join("; "))
}

/// This crate's result.
pub type Result<T, E = ExperimentError> = std::result::Result<T, E>;
