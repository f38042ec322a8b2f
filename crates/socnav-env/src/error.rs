//! The crate's one error type. Errors arise at construction (options that do not fit the
//! configuration, each naming its field and allowed range), at reset (a scene that cannot
//! be sampled) and at the boundary of a step (an action outside the action space, a
//! buffer of the wrong length, a step after the episode ended); the simulation inside a
//! step never fails. A vector env can also fail at construction to start its threads.

use socnav_sim::{ConfigError, ScenarioError};

/// Why an environment could not be built, reset or stepped.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    /// An environment option is outside its allowed range.
    #[error("invalid environment option `{field}`: {value} (allowed: {allowed})")]
    InvalidOption {
        /// Option name, e.g. `max_humans`.
        field: &'static str,
        /// The offending value as written.
        value: String,
        /// The allowed range in words.
        allowed: String,
    },
    /// The simulator configuration is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A goal-seeking map could not be loaded.
    #[error(transparent)]
    Map(#[from] socnav_goal::GoalError),
    /// An observed scene with a value out of range.
    #[error(transparent)]
    Scene(#[from] socnav_policy::SceneError),
    /// A scene could not be sampled (or the case index is out of range).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A discrete action index outside `0..n`.
    #[error("action {index} is outside the discrete action space (allowed: 0..{n})")]
    ActionOutOfRange {
        /// The index given.
        index: i64,
        /// Number of actions.
        n: usize,
    },
    /// A continuous action with a NaN or infinite component.
    #[error("action {values:?} has a non-finite component (allowed: finite numbers)")]
    ActionNotFinite {
        /// The action given.
        values: [f64; 2],
    },
    /// A discrete action for a continuous space or the other way round.
    #[error("a {got} action was given to a {expected} action space")]
    ActionKind {
        /// The space's kind (`discrete` or `continuous`).
        expected: &'static str,
        /// The action's kind.
        got: &'static str,
    },
    /// A buffer of the wrong length.
    #[error("buffer `{what}` has {got} elements, expected {expected}")]
    BufferSize {
        /// Which buffer.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// `step` before the first `reset` or after the episode ended.
    #[error("the episode has ended (or never started): call reset before step")]
    NeedsReset,
    /// A vector env's worker threads could not be started.
    #[error("could not start the vector env's {workers} worker threads: {source}")]
    Threads {
        /// Worker threads asked for (the calling thread is the first of `threads`).
        workers: usize,
        /// The operating system's refusal.
        source: std::io::Error,
    },
}

impl EnvError {
    /// An [`EnvError::InvalidOption`].
    pub(crate) fn option(
        field: &'static str,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        EnvError::InvalidOption {
            field,
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Checks that a caller's buffer has the required length.
pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), EnvError> {
    if expected == got {
        Ok(())
    } else {
        Err(EnvError::BufferSize {
            what,
            expected,
            got,
        })
    }
}
