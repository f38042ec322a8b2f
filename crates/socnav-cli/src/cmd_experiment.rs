//! `socnav experiment sarl-f` (and, in [`crate::cmd_experiment_orders`], `orders`): the
//! flags become a [`socnav_experiment::SarlFPlan`], [`socnav_experiment::run_sarl_f`] runs
//! it, and [`Terminal`] shows its progress: a bar per training, a line per reused training
//! and per evaluation, the report on standard output.

use crate::cli::SarlFArgs;
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use socnav_experiment::{Event, ExperimentObserver, Outcome, SarlFPlan, Schedule};
use socnav_learn::train_log::Stage as RowStage;
use socnav_learn::{TrainObserver, TrainRow};
use std::collections::VecDeque;

/// Draws an experiment on the terminal: the training bar (stage, recent success and
/// collision rates, speed) and the stage lines.
pub struct Terminal {
    pb: ProgressBar,
    recent: VecDeque<&'static str>,
}

impl Default for Terminal {
    fn default() -> Self {
        Self {
            pb: ProgressBar::hidden(),
            recent: VecDeque::new(),
        }
    }
}

impl TrainObserver for Terminal {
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

impl ExperimentObserver for Terminal {
    fn event(&mut self, event: &Event<'_>) {
        match event {
            Event::TrainingReused {
                method,
                humans,
                dir,
            } => eprintln!("{method} at {humans} humans: trained ({})", dir.display()),
            Event::TrainingStarted { run, .. } => {
                self.pb = ProgressBar::new(1);
                if let Ok(style) = ProgressStyle::with_template(
                    "{prefix:>18} [{bar:30}] {pos}/{len} {elapsed_precise} eta {eta} {msg}",
                ) {
                    self.pb.set_style(style.progress_chars("=> "));
                }
                self.recent.clear();
                eprintln!(
                    "training {} into {} ({} IL episodes, {} RL episodes, seed {})",
                    run.config.policy.name(),
                    run.dir.display(),
                    run.config.imitation.episodes,
                    run.config.rl.episodes,
                    run.config.seed
                );
            }
            Event::TrainingFinished { run, summary } => {
                self.pb.finish_and_clear();
                if let Some(m) = &summary.test {
                    let title = format!("{} | TEST", run.config.policy.name());
                    println!("{}", socnav_eval::report::table(&title, m));
                }
                println!(
                    "wrote {}/model.safetensors ({:.1} min, {} env steps)",
                    run.dir.display(),
                    summary.wall_seconds / 60.0,
                    summary.env_steps
                );
            }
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

/// Prints how a call ended: the report (and where it is), or what is still to train.
pub fn present(outcome: Outcome) {
    match outcome {
        Outcome::Complete(report) => {
            println!("{}", report.markdown);
            eprintln!("wrote {}", report.path.display());
        }
        Outcome::Incomplete { missing, evaluated } => {
            let missing: Vec<String> = missing
                .iter()
                .map(|(m, h)| format!("{m} at {h} humans"))
                .collect();
            eprintln!(
                "not trained yet: {}; evaluated the {evaluated} model(s) trained so far; run \
                 again with --methods sarl,sarl_f for the rest and the report",
                missing.join(", "),
            );
        }
        Outcome::Stopped => eprintln!("stopped; run again to continue"),
    }
}

/// Runs `socnav experiment sarl-f`.
pub fn sarl_f(args: SarlFArgs, command: &str) -> Result<()> {
    let schedule = Schedule::resolve(args.quick, args.config.as_deref(), args.episodes, 20_000)?;
    let plan = SarlFPlan {
        humans: args.humans,
        schedule,
        test_episodes: args.test_episodes,
        order: args.order.as_deref().map(socnav_experiment::parse_order),
        methods: args
            .methods
            .iter()
            .map(|m| m.parse())
            .collect::<Result<_, _>>()?,
        output: args.output,
        seed: args.seed,
    };
    present(socnav_experiment::run_sarl_f(
        &plan,
        command,
        &mut Terminal::default(),
    )?);
    Ok(())
}
