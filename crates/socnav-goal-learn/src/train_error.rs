//! Why a goal-seeking training run ([`train_goal`](crate::train_goal)) was refused or
//! failed ([`GoalTrainError`]): missing inputs, settings files and values out of range
//! (naming the file when the value came from it), the expert's settings, unusable maps or
//! demonstrations, and run-directory files. In words of the library (field names); a
//! front end words them in its own (the CLI names its flags).

use crate::dagger_settings::DaggerSettings;
use crate::error::LearnError;
use crate::run_files::RunFileError;
use crate::settings_file::SettingsError;
use socnav_goal::GoalError;

/// A training run that was refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum GoalTrainError {
    /// Supervised training without demonstration files.
    #[error("supervised training needs demonstration files")]
    NoDemos,
    /// DQN training without maps.
    #[error("DQN training needs at least one map")]
    NoMaps,
    /// DAgger rounds without maps for the expert to label states on.
    #[error("DAgger rounds need maps (the maps the expert labels states on)")]
    DaggerWithoutMaps,
    /// A settings file could not be read or parsed.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// A supervised or DQN setting out of range; `file` is the settings file when the
    /// value came from it (not from an override).
    #[error("{}{error}", in_file(file))]
    Invalid {
        /// The settings file the value came from.
        file: Option<String>,
        /// The setting and its range.
        error: LearnError,
    },
    /// The DAgger settings (file and overrides merged) are inconsistent or out of range.
    #[error("{}{error}", in_file(file))]
    Dagger {
        /// The DAgger settings file the value came from.
        file: Option<String>,
        /// The merged settings.
        settings: Box<DaggerSettings>,
        /// The setting and its range.
        error: LearnError,
    },
    /// An expert setting out of range.
    #[error("expert `{field}` = {problem}")]
    Expert {
        /// The `ExpertParams` field.
        field: &'static str,
        /// Its value and range, e.g. `2: allowed [0, 1]`.
        problem: String,
    },
    /// A map or demonstration file that cannot be used.
    #[error(transparent)]
    Input(#[from] GoalError),
    /// Training failed, or a model could not be written.
    #[error(transparent)]
    Learn(#[from] LearnError),
    /// A run-directory file could not be written.
    #[error(transparent)]
    File(#[from] RunFileError),
}

fn in_file(file: &Option<String>) -> String {
    file.as_ref().map(|f| format!("{f}: ")).unwrap_or_default()
}

/// The settings file (or recipe section) to blame for `error`: `origin`, unless the
/// failing field is one of `overridden` (its value came from an override).
pub(crate) fn blamed_file(
    origin: Option<String>,
    overridden: &[&str],
    error: &LearnError,
) -> Option<String> {
    match error {
        LearnError::Config { field, .. } if overridden.contains(field) => None,
        _ => origin,
    }
}
