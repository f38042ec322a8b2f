//! [`TrainBar`], the progress bar of a training (`socnav train`, and each training of
//! `socnav experiment`, whose stage lines it prints as its [`ExperimentObserver`]), drawn
//! from the trainer's events.

use indicatif::{ProgressBar, ProgressStyle};
use socnav_experiment::{Event, ExperimentObserver};
use socnav_learn::RowStage;
use socnav_learn::{TrainObserver, TrainRow, TrainRun, TrainSummary};
use std::collections::VecDeque;

/// The training progress bar: stage, position, recent success and collision rates over
/// the last 100 episodes, exploration rate, steps per second; log lines printed above it.
pub struct TrainBar {
    /// The bar.
    pub pb: ProgressBar,
    recent: VecDeque<&'static str>,
}

impl TrainObserver for TrainBar {
    fn stage(&mut self, name: &str, total: usize, done: usize) {
        self.pb.set_length(total as u64);
        self.pb.set_position(done as u64);
        self.pb.set_prefix(name.to_string());
        self.recent.clear();
    }

    fn row(&mut self, row: &TrainRow) {
        match row.stage {
            RowStage::Il | RowStage::Rl => {
                if let Some(o) = row.outcome {
                    self.recent.push_back(o);
                    if self.recent.len() > 100 {
                        self.recent.pop_front();
                    }
                }
                let n = self.recent.len().max(1) as f64;
                let rate = |o: &str| self.recent.iter().filter(|x| **x == o).count() as f64 / n;
                let eps = row
                    .epsilon
                    .map(|e| format!("eps {e:.3} "))
                    .unwrap_or_default();
                self.pb.set_message(format!(
                    "{eps}success {:.2} collision {:.2} (last {}) | {:.0} steps/s",
                    rate("reach_goal"),
                    rate("collision"),
                    self.recent.len(),
                    row.steps_per_second.unwrap_or(0.0)
                ));
                self.pb.set_position(row.episode as u64 + 1);
            }
            RowStage::IlEpoch => {
                self.pb
                    .set_message(format!("loss {:.5}", row.loss.unwrap_or(0.0)));
                self.pb.set_position(row.episode as u64 + 1);
            }
            _ => {}
        }
    }

    fn log(&mut self, line: &str) {
        self.pb.println(line);
    }
}

impl TrainBar {
    /// A bar (hidden when standard error is not a terminal).
    pub fn new() -> Self {
        let pb = ProgressBar::new(1);
        if let Ok(style) = ProgressStyle::with_template(
            "{prefix:>18} [{bar:30}] {pos}/{len} {elapsed_precise} eta {eta} {msg}",
        ) {
            pb.set_style(style.progress_chars("=> "));
        }
        Self {
            pb,
            recent: VecDeque::new(),
        }
    }

    /// A bar that draws nothing until the first training starts (an experiment's).
    pub fn hidden() -> Self {
        let bar = Self::new();
        bar.pb
            .set_draw_target(indicatif::ProgressDrawTarget::hidden());
        bar
    }

    /// Prints what `run` trains.
    pub fn started(run: &TrainRun) {
        eprintln!(
            "training {} into {} ({} IL episodes, {} RL episodes, seed {})",
            run.config.policy.name(),
            run.dir.display(),
            run.config.imitation.episodes,
            run.config.rl.episodes,
            run.config.seed
        );
    }

    /// Clears the bar and prints the run's test table and where its model is.
    pub fn finished(&self, run: &TrainRun, summary: &TrainSummary) {
        self.pb.finish_and_clear();
        if let Some(m) = &summary.test {
            let title = format!("{} | TEST", run.config.policy.name());
            println!("{}", socnav_eval::table(&title, m));
        }
        println!(
            "wrote {}/model.safetensors ({:.1} min, {} env steps)",
            run.dir.display(),
            summary.wall_seconds / 60.0,
            summary.env_steps
        );
    }
}

impl ExperimentObserver for TrainBar {
    fn event(&mut self, event: &Event<'_>) {
        match event {
            Event::TrainingReused {
                method,
                humans,
                dir,
            } => eprintln!("{method} at {humans} humans: trained ({})", dir.display()),
            Event::TrainingStarted { run, .. } => {
                *self = TrainBar::new();
                Self::started(run);
            }
            Event::TrainingFinished { run, summary } => self.finished(run, summary),
            Event::EvaluationStarted {
                method,
                train_humans,
                test_humans,
                episodes,
            } => eprintln!(
                "evaluating {method} (trained at {train_humans}) at {test_humans} humans on \
                 {episodes} test cases"
            ),
            Event::EvaluationFinished { .. } => {}
        }
    }
}
