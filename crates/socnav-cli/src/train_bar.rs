//! [`TrainBar`], the progress bar of a training (`socnav train`, and each training of
//! `socnav experiment`), drawn from the trainer's events.

use indicatif::{ProgressBar, ProgressStyle};
use socnav_learn::train_log::Stage as RowStage;
use socnav_learn::{TrainObserver, TrainRow};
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
}
