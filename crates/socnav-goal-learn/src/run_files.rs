//! Writing a run directory of the goal-seeking runs (training and the comparison): the
//! file names ([`names`]), the output directory made ready ([`prepare_output`]: refused
//! when not empty unless forced), and text and JSON files written atomically, every
//! error naming the path ([`RunFileError`]). Shared by [`crate::train_run`] and
//! [`crate::experiment_run`], which do not import each other.

use serde::Serialize;
use std::path::Path;

/// The files a goal-seeking training run writes besides `model.safetensors` and
/// `metrics.json` (`socnav_records::names`).
pub mod names {
    /// The settings the run trained with (JSON).
    pub const CONFIG_JSON: &str = "config.json";
    /// Supervised: every held-out frame, demonstrated against predicted.
    pub const TEST_PREDICTIONS_CSV: &str = "test_predictions.csv";
    /// Supervised: the training loss per epoch.
    pub const LOSSES_CSV: &str = "losses.csv";
    /// Supervised: the run the regressor drove after training, the expert labelling.
    pub const DRIVEN_RUN_CSV: &str = "driven_run.csv";
    /// Supervised: the stem of the held-out demonstration's figures (`fig_v.svg`,
    /// `fig_omega.svg`; the paper's figs. 3-4).
    pub const FIG_HELD_OUT: &str = "fig";
    /// Supervised: the stem of the driven run's figures (`fig_driven_v.svg`, ...).
    pub const FIG_DRIVEN: &str = "fig_driven";
    /// DQN: the last weights (`model.safetensors` holds the best evaluation point's).
    pub const FINAL_MODEL: &str = "final.safetensors";
    /// DQN: the greedy evaluations over training.
    pub const CURVE_CSV: &str = "curve.csv";
    /// DQN: distance to the goal over training (the paper's fig. 5a).
    pub const FIG5A: &str = "fig5a_distance_to_goal.svg";
    /// DQN: collision-free distance over training (the paper's fig. 5b).
    pub const FIG5B: &str = "fig5b_collision_free_distance.svg";
}

/// A run-directory file that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RunFileError {
    /// Reading, clearing, creating or writing `path` failed.
    #[error("{action} {path}: {error}")]
    Io {
        /// What was done (`reading`, `clearing`, `creating`, `writing`, `using`).
        action: &'static str,
        /// The file or directory.
        path: String,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The output directory has files and the run was not forced to clear it.
    #[error("output directory {path} is not empty")]
    NotEmpty {
        /// The directory.
        path: String,
    },
}

fn io(action: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> RunFileError {
    let path = path.display().to_string();
    move |error| RunFileError::Io {
        action,
        path,
        error,
    }
}

/// Makes `dir` an empty directory: created when missing; when it has files, refused
/// unless `force`, which removes them first (the rule of
/// [`socnav_records::prepare_output_dir`], which `socnav eval` follows too).
pub fn prepare_output(dir: &Path, force: bool) -> Result<(), RunFileError> {
    use socnav_records::OutputDirError as E;
    socnav_records::prepare_output_dir(dir, force).map_err(|e| match e {
        E::NotEmpty { path } => RunFileError::NotEmpty {
            path: path.display().to_string(),
        },
        E::NotADirectory { path } => RunFileError::Io {
            action: "using",
            path: path.display().to_string(),
            error: std::io::ErrorKind::NotADirectory.into(),
        },
        E::Io {
            doing,
            path,
            source,
        } => RunFileError::Io {
            action: doing.strip_suffix(" output directory").unwrap_or(doing),
            path: path.display().to_string(),
            error: source,
        },
    })
}

/// Creates `dir` and its parents (kept when they exist).
pub fn create_dir(dir: &Path) -> Result<(), RunFileError> {
    std::fs::create_dir_all(dir).map_err(io("creating", dir))
}

/// Writes `text` to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), RunFileError> {
    socnav_records::write_atomic(path, |o| o.write_all(text.as_bytes()))
        .map_err(io("writing", path))
}

/// Writes `value` to `path` as pretty JSON, atomically.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<(), RunFileError> {
    socnav_eval::write_json(path, value).map_err(io("writing", path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_output_directory_is_refused_unless_forced() {
        let dir =
            std::env::temp_dir().join(format!("socnav-goal-run-files-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        prepare_output(&dir, false).unwrap();
        write_text(&dir.join("a.txt"), "x").unwrap();
        let e = prepare_output(&dir, false).unwrap_err().to_string();
        assert_eq!(
            e,
            format!("output directory {} is not empty", dir.display())
        );
        prepare_output(&dir, true).unwrap();
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        let e = write_text(&dir.join("no/such/dir.txt"), "x")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("writing ") && e.contains("dir.txt"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
