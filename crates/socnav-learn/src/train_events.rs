//! What a training run tells its caller while it runs, and how the caller answers.
//!
//! The run sends typed [`TrainEvent`]s (a stage starts, a `train.csv` row is written, a
//! log line, a checkpoint is saved) to a [`TrainObserver`]. The observer's answer is a
//! [`ControlFlow`]: `Break` asks the run to stop at its next checkpointable point, where
//! it saves a checkpoint and returns with [`crate::TrainSummary::stopped`] set; a later
//! `--resume` goes on bit for bit, as after a kill. This is what a progress bar, a Ray Tune
//! trial reporting each validation, or an early-stopping scheduler (ASHA) plugs into.
//!
//! An observer written against the older, per-kind methods ([`TrainObserver::stage`],
//! [`TrainObserver::row`], [`TrainObserver::log`]) keeps working: the default
//! [`TrainObserver::on_event`] dispatches to them and never stops the run.

pub use std::ops::ControlFlow;

use socnav_eval::Metrics;
pub use socnav_records::train_csv::Stage as RowStage;

/// One line of `train.csv`: the row the observer sees, with the full validation / test
/// [`Metrics`]; written through the schema of [`socnav_records::train_csv`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrainRow {
    /// The stage the row belongs to.
    pub stage: RowStage,
    /// Episode (or epoch) index within the stage.
    pub episode: usize,
    /// Outcome name (episode rows).
    pub outcome: Option<&'static str>,
    /// Episode time, seconds.
    pub time: Option<f64>,
    /// Discounted return.
    pub discounted_return: Option<f64>,
    /// Exploration rate.
    pub epsilon: Option<f64>,
    /// Mean batch loss after the episode.
    pub loss: Option<f32>,
    /// Validation / test metrics.
    pub metrics: Option<Metrics>,
    /// Seconds since the run started (counted on across resumes).
    pub wall_seconds: f64,
    /// Environment steps per second over the last episode (episode rows).
    pub steps_per_second: Option<f64>,
}

/// A stage of a run with a known amount of work (what a progress bar follows).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TrainStage {
    /// Playing the ORCA demonstrations of imitation learning (units: episodes).
    Demonstrations,
    /// The imitation-learning epochs (units: epochs).
    ImitationEpochs,
    /// The RL episodes (units: episodes).
    RlEpisodes,
    /// A checkpoint rebuild replaying the demonstrations for the predictor's probes.
    ReplayingDemonstrations,
    /// A checkpoint rebuild refilling the replay memory (units: episodes).
    RefillingMemory,
}

impl TrainStage {
    /// Every stage.
    pub const ALL: [TrainStage; 5] = [
        TrainStage::Demonstrations,
        TrainStage::ImitationEpochs,
        TrainStage::RlEpisodes,
        TrainStage::ReplayingDemonstrations,
        TrainStage::RefillingMemory,
    ];

    /// The stage's identifier for machine consumers (`demonstrations`,
    /// `imitation_epochs`, `rl_episodes`, `replaying_demonstrations`, `refilling_memory`):
    /// the `stage` of the Python callback's events.
    pub fn name(self) -> &'static str {
        match self {
            TrainStage::Demonstrations => "demonstrations",
            TrainStage::ImitationEpochs => "imitation_epochs",
            TrainStage::RlEpisodes => "rl_episodes",
            TrainStage::ReplayingDemonstrations => "replaying_demonstrations",
            TrainStage::RefillingMemory => "refilling_memory",
        }
    }

    /// A short label for progress displays.
    pub fn label(self) -> &'static str {
        match self {
            TrainStage::Demonstrations => "imitation episodes",
            TrainStage::ImitationEpochs => "imitation epochs",
            TrainStage::RlEpisodes => "rl episodes",
            TrainStage::ReplayingDemonstrations => "replaying demonstrations",
            TrainStage::RefillingMemory => "refilling memory",
        }
    }
}

/// Something that happened in a run.
#[derive(Clone, Copy, Debug)]
pub enum TrainEvent<'a> {
    /// A stage starts (or resumes) with `total` units, `done` of them already done.
    StageStarted {
        /// The stage.
        stage: TrainStage,
        /// Units of the stage.
        total: usize,
        /// Units done before this invocation.
        done: usize,
    },
    /// A row was written to `train.csv`.
    Row(&'a TrainRow),
    /// A line was written to `train.log`.
    Log(&'a str),
    /// `checkpoint.safetensors` (and `model.safetensors`) now hold the run at this point:
    /// a resume from here is bit-identical to going on.
    Checkpointed {
        /// RL episodes done.
        rl_episode: usize,
        /// Imitation epochs done, while imitation learning is in progress.
        imitation_epoch: Option<usize>,
    },
}

/// Receives a run's events; its answer can stop the run (see the module docs).
pub trait TrainObserver {
    /// Receives an event. `ControlFlow::Break(())` asks the run to stop at its next
    /// checkpointable point: after the current imitation epoch or RL episode, or, during
    /// the demonstrations, once they are stored. The default dispatches to the per-kind
    /// methods below and continues.
    fn on_event(&mut self, event: TrainEvent<'_>) -> ControlFlow<()> {
        match event {
            TrainEvent::StageStarted { stage, total, done } => {
                self.stage(stage.label(), total, done)
            }
            TrainEvent::Row(row) => self.row(row),
            TrainEvent::Log(line) => self.log(line),
            TrainEvent::Checkpointed { .. } => {}
        }
        ControlFlow::Continue(())
    }
    /// A stage starts with `total` units (episodes or epochs), `done` already done.
    fn stage(&mut self, _name: &str, _total: usize, _done: usize) {}
    /// A row was written.
    fn row(&mut self, _row: &TrainRow) {}
    /// A line for the log.
    fn log(&mut self, _line: &str) {}
}

/// An observer that ignores everything and never stops a run.
pub struct Silent;
impl TrainObserver for Silent {}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Legacy {
        seen: Vec<String>,
    }
    impl TrainObserver for Legacy {
        fn stage(&mut self, name: &str, total: usize, done: usize) {
            self.seen.push(format!("{name} {done}/{total}"));
        }
        fn row(&mut self, row: &TrainRow) {
            self.seen.push(format!("row {}", row.stage.name()));
        }
        fn log(&mut self, line: &str) {
            self.seen.push(line.to_string());
        }
    }

    #[test]
    fn the_default_on_event_dispatches_to_the_per_kind_methods_and_continues() {
        let mut o = Legacy::default();
        let row = TrainRow {
            stage: RowStage::Rl,
            ..TrainRow::default()
        };
        let events = [
            TrainEvent::StageStarted {
                stage: TrainStage::RlEpisodes,
                total: 10,
                done: 2,
            },
            TrainEvent::Row(&row),
            TrainEvent::Log("hello"),
            TrainEvent::Checkpointed {
                rl_episode: 3,
                imitation_epoch: None,
            },
        ];
        for e in events {
            assert_eq!(o.on_event(e), ControlFlow::Continue(()));
        }
        assert_eq!(o.seen, ["rl episodes 2/10", "row rl", "hello"]);
    }

    #[test]
    fn stage_labels_are_distinct() {
        let labels: std::collections::HashSet<_> =
            TrainStage::ALL.iter().map(|s| s.label()).collect();
        assert_eq!(labels.len(), TrainStage::ALL.len());
        let names: std::collections::HashSet<_> =
            TrainStage::ALL.iter().map(|s| s.name()).collect();
        assert_eq!(names.len(), TrainStage::ALL.len());
    }
}
