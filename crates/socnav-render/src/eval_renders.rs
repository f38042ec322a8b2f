//! The GIFs of an evaluation (`socnav eval --render N --render-failures`):
//! [`render_evaluation`] draws the first N episodes and, if asked, every episode that did
//! not reach the goal, as `case-K.gif` in one folder.

use crate::error::RenderError;
use crate::replay::{ReplayOptions, render_episode};
use socnav_sim::{EpisodeLog, Outcome};
use std::path::{Path, PathBuf};

/// Why an evaluation's GIFs could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum EvalRenderError {
    /// The folder could not be created.
    #[error("creating {}", dir.display())]
    Folder {
        /// The folder.
        dir: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// One episode could not be drawn.
    #[error("rendering case {case}")]
    Case {
        /// Its case index.
        case: u64,
        /// Why.
        #[source]
        source: RenderError,
    },
}

/// The episodes of `logs` to draw: the first `first`, and with `failures` every one that
/// did not reach the goal.
pub fn chosen_episodes(logs: &[EpisodeLog], first: usize, failures: bool) -> Vec<&EpisodeLog> {
    logs.iter()
        .enumerate()
        .filter(|(i, l)| *i < first || (failures && !matches!(l.outcome, Outcome::ReachGoal)))
        .map(|(_, l)| l)
        .collect()
}

/// Draws [`chosen_episodes`] with the default options as `dir/case-K.gif` (`dir` created
/// when there is one to draw); returns how many were drawn.
pub fn render_evaluation(
    logs: &[EpisodeLog],
    dir: &Path,
    first: usize,
    failures: bool,
) -> Result<usize, EvalRenderError> {
    let chosen = chosen_episodes(logs, first, failures);
    if chosen.is_empty() {
        return Ok(0);
    }
    std::fs::create_dir_all(dir).map_err(|source| EvalRenderError::Folder {
        dir: dir.to_path_buf(),
        source,
    })?;
    let opts = ReplayOptions::default();
    for log in &chosen {
        let path = dir.join(format!("case-{}.gif", log.case.case));
        render_episode(log, &path, &opts).map_err(|source| EvalRenderError::Case {
            case: log.case.case,
            source,
        })?;
    }
    Ok(chosen.len())
}
