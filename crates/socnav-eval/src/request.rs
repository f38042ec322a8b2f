//! What a front end is asked to evaluate, checked once for every front end (`socnav
//! eval`, the Python binding): the episode count, the worker-thread count and the output
//! directory. [`EvalRequest::new`] refuses a bad count with an [`EvalRequestError`] that
//! names the field (`episodes`, `threads`) and what is allowed, without touching the disk;
//! once the front end has loaded what it needs (so a refused model leaves the directory
//! alone), [`EvalRequest::prepare_output`] makes the output directory empty under the rule
//! of [`socnav_records::prepare_output_dir`] (new or empty, or cleared when forced),
//! refusing it as field `output`. [`EvalRequest::check_output`] is the same check without
//! the clearing, for a front end that wants to refuse early.

use socnav_records::{OutputDirError, check_output_dir, prepare_output_dir};
use std::path::{Path, PathBuf};

/// The largest worker-thread count a request may ask for.
pub const MAX_THREADS: usize = 1024;

/// A checked evaluation request: at least one episode, `1..=`[`MAX_THREADS`] threads when
/// given, and the output directory (if any) with whether it may be cleared.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EvalRequest {
    episodes: usize,
    threads: Option<usize>,
    output: Option<PathBuf>,
    force: bool,
}

/// A request field out of range.
#[derive(Debug, thiserror::Error)]
pub enum EvalRequestError {
    /// No episode to run.
    #[error("episodes: {value} (allowed: at least 1)")]
    Episodes {
        /// The value asked for.
        value: usize,
    },
    /// A thread count outside `1..=`[`MAX_THREADS`].
    #[error("threads: {value} (allowed: 1..={MAX_THREADS})")]
    Threads {
        /// The value asked for.
        value: usize,
    },
    /// The output directory cannot be used (a file, or not empty without force).
    #[error("output: {0}")]
    Output(#[from] OutputDirError),
}

impl EvalRequestError {
    /// The request field it is about: `episodes`, `threads` or `output`.
    pub fn field(&self) -> &'static str {
        match self {
            Self::Episodes { .. } => "episodes",
            Self::Threads { .. } => "threads",
            Self::Output(_) => "output",
        }
    }
}

impl EvalRequest {
    /// Checks a request of `episodes` episodes on `threads` workers (none: every core),
    /// writing into `output` (none: nothing written), which [`Self::prepare_output`] will
    /// require new or empty unless `force` (then it clears it). The disk is not read.
    pub fn new(
        episodes: usize,
        threads: Option<usize>,
        output: Option<PathBuf>,
        force: bool,
    ) -> Result<Self, EvalRequestError> {
        if episodes == 0 {
            return Err(EvalRequestError::Episodes { value: episodes });
        }
        if let Some(t) = threads
            && !(1..=MAX_THREADS).contains(&t)
        {
            return Err(EvalRequestError::Threads { value: t });
        }
        Ok(Self {
            episodes,
            threads,
            output,
            force,
        })
    }

    /// Episodes to run (at least 1).
    pub fn episodes(&self) -> usize {
        self.episodes
    }

    /// Worker threads asked for (none: every core; see [`crate::worker_threads`]).
    pub fn threads(&self) -> Option<usize> {
        self.threads
    }

    /// The output directory, if the results are to be written.
    pub fn output(&self) -> Option<&Path> {
        self.output.as_deref()
    }

    /// Checks, without changing anything, that the output directory (if any) may be used:
    /// it does not exist, is empty, or the request was forced.
    pub fn check_output(&self) -> Result<(), EvalRequestError> {
        if let Some(dir) = &self.output {
            check_output_dir(dir, self.force)?;
        }
        Ok(())
    }

    /// Makes the output directory (if any) an empty directory, clearing it when the
    /// request was forced; refuses a file, or a non-empty directory without force.
    pub fn prepare_output(&self) -> Result<(), EvalRequestError> {
        if let Some(dir) = &self.output {
            prepare_output_dir(dir, self.force)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_field_out_of_range_is_named_with_its_range() {
        let e = EvalRequest::new(0, None, None, false).unwrap_err();
        assert_eq!(
            (e.field(), e.to_string().as_str()),
            ("episodes", "episodes: 0 (allowed: at least 1)")
        );
        for t in [0, 1025] {
            let e = EvalRequest::new(1, Some(t), None, false).unwrap_err();
            assert_eq!(e.field(), "threads");
            assert_eq!(e.to_string(), format!("threads: {t} (allowed: 1..=1024)"));
        }
        let r = EvalRequest::new(3, Some(1024), None, false).unwrap();
        assert_eq!(
            (r.episodes(), r.threads(), r.output()),
            (3, Some(1024), None)
        );
        r.prepare_output().unwrap();
    }

    #[test]
    fn a_used_output_is_refused_unless_forced_and_cleared_only_when_prepared() {
        let dir = std::env::temp_dir().join(format!("socnav-eval-request-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("old.gif"), b"GIF89a").unwrap();
        let r = EvalRequest::new(1, None, Some(dir.clone()), false).unwrap();
        let e = r.check_output().unwrap_err();
        assert_eq!(e.field(), "output");
        assert!(r.prepare_output().is_err() && dir.join("old.gif").exists());
        assert!(e.to_string().starts_with("output: "), "{e}");
        assert!(e.to_string().contains("is not empty"), "{e}");
        let r = EvalRequest::new(1, None, Some(dir.clone()), true).unwrap();
        r.check_output().unwrap();
        assert!(dir.join("old.gif").exists());
        r.prepare_output().unwrap();
        assert!(dir.is_dir() && !dir.join("old.gif").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
