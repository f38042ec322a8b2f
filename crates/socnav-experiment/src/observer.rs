//! Watching (and stopping) an experiment: [`ExperimentObserver`] receives an [`Event`] at
//! every stage boundary and, being a [`TrainObserver`], every row of every training, so a
//! terminal front end can draw progress bars and a Python or Ray caller can report
//! metrics. Two ways to end a run early (its result is then [`crate::Outcome::Stopped`];
//! whatever finished is kept and reused, a stopped training continues from its checkpoint,
//! on the next call): [`ExperimentObserver::keep_going`], asked before each stage, and,
//! within a training, [`TrainObserver::on_event`] returning `ControlFlow::Break`.

use crate::plan::Method;
use socnav_eval::Metrics;
use socnav_learn::{TrainObserver, TrainRun, TrainSummary};
use std::path::Path;

/// A stage boundary of an experiment.
#[derive(Clone, Copy)]
pub enum Event<'a> {
    /// A finished training at `humans` is reused (SARL vs SARL_f; an order study reuses
    /// its trainings silently).
    TrainingReused {
        /// The method.
        method: Method,
        /// Its human count.
        humans: u32,
        /// Its run directory.
        dir: &'a Path,
    },
    /// A training starts afresh (`resume` false) or continues from its checkpoint.
    TrainingStarted {
        /// The run.
        run: &'a TrainRun,
        /// Whether it continues from a checkpoint.
        resume: bool,
    },
    /// A training finished, or was stopped (`summary.stopped`).
    TrainingFinished {
        /// The run.
        run: &'a TrainRun,
        /// What it reports.
        summary: &'a TrainSummary,
    },
    /// An evaluation starts (a finished one is reused without events).
    EvaluationStarted {
        /// The method.
        method: Method,
        /// The human count it was trained at.
        train_humans: u32,
        /// The human count it is tested at.
        test_humans: u32,
        /// Test cases.
        episodes: usize,
    },
    /// An evaluation finished (or was reused).
    EvaluationFinished {
        /// The method.
        method: Method,
        /// The human count it was trained at.
        train_humans: u32,
        /// The human count it was tested at.
        test_humans: u32,
        /// Its metrics.
        metrics: &'a Metrics,
    },
}

/// Receives an experiment's progress. Every method has a default that ignores it.
pub trait ExperimentObserver: TrainObserver {
    /// A stage boundary.
    fn event(&mut self, _event: &Event<'_>) {}

    /// Asked before every training and evaluation: `false` stops the experiment there.
    fn keep_going(&mut self) -> bool {
        true
    }
}

/// An observer that ignores everything and never stops a run.
#[derive(Clone, Copy, Debug, Default)]
pub struct Quiet;

impl TrainObserver for Quiet {}
impl ExperimentObserver for Quiet {}

/// Runs `run` under `observer` (its training rows go to it), with the start and end events.
pub(crate) fn train(
    run: &TrainRun,
    resume: bool,
    observer: &mut dyn ExperimentObserver,
) -> Result<TrainSummary, socnav_learn::TrainError> {
    observer.event(&Event::TrainingStarted { run, resume });
    let summary = run.run(resume, observer)?;
    observer.event(&Event::TrainingFinished {
        run,
        summary: &summary,
    });
    Ok(summary)
}
