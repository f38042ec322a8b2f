//! What a finished call of an experiment hands back ([`Outcome`]), and the writing of its
//! top-level outputs: the report ([`Report`]), `results.json` and the plots' PNGs.

use crate::error::{ExperimentError, Result};
use crate::plan::Method;
use std::path::{Path, PathBuf};

/// How a call of an experiment ended. Every stage it finished stays on disk and is reused
/// by the next call.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// Everything is trained and evaluated: the report is written.
    Complete(Report),
    /// Some trainings were not asked for in this call (`methods`); the models trained so
    /// far were evaluated, there is no report yet.
    Incomplete {
        /// The trainings still missing: method and human count.
        missing: Vec<(Method, u32)>,
        /// How many trained models were evaluated (each at every density).
        evaluated: usize,
    },
    /// The observer stopped the run ([`crate::ExperimentObserver::keep_going`]).
    Stopped,
}

/// A written Markdown report.
#[derive(Clone, Debug)]
pub struct Report {
    /// Its text.
    pub markdown: String,
    /// Where it was written (`OUTPUT/report.md`).
    pub path: PathBuf,
}

impl Report {
    /// Writes `markdown` atomically to `output/report.md`.
    pub(crate) fn write(output: &Path, markdown: String) -> Result<Self> {
        let path = output.join("report.md");
        socnav_eval::write_atomic(&path, |out| out.write_all(markdown.as_bytes()))
            .map_err(ExperimentError::io("writing", &path))?;
        Ok(Self { markdown, path })
    }
}

/// Writes `value` as pretty JSON to `output/results.json`, atomically.
pub(crate) fn write_results(output: &Path, value: &serde_json::Value) -> Result<()> {
    let path = output.join("results.json");
    socnav_eval::write_json(&path, value).map_err(ExperimentError::io("writing", path))
}

/// Writes `canvas` as a PNG to `path`, atomically.
pub(crate) fn write_png(path: &Path, canvas: socnav_render::canvas::Canvas) -> Result<()> {
    socnav_render::replay::write_atomic(path, &canvas.png()).map_err(|source| {
        ExperimentError::WritePlot {
            path: path.to_path_buf(),
            source,
        }
    })
}
