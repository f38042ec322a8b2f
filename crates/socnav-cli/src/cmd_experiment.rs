//! `socnav experiment sarl-f` (and, in [`crate::cmd_experiment_orders`], `orders`): the
//! flags become a [`socnav_experiment::SarlFPlan`], [`socnav_experiment::run_sarl_f`] runs
//! it, and [`Terminal`] shows its progress: a bar per training, a line per reused training
//! and per evaluation, the report on standard output.

use crate::cli::SarlFArgs;
use crate::train_bar::TrainBar;
use anyhow::Result;
use socnav_experiment::{Event, ExperimentObserver, Outcome, SarlFPlan, Schedule};
use socnav_learn::{TrainObserver, TrainRow};

/// Draws an experiment on the terminal: the training bar ([`TrainBar`]) and the stage
/// lines.
pub struct Terminal {
    bar: TrainBar,
}

impl Default for Terminal {
    fn default() -> Self {
        let bar = TrainBar::new();
        bar.pb
            .set_draw_target(indicatif::ProgressDrawTarget::hidden());
        Self { bar }
    }
}

impl TrainObserver for Terminal {
    fn stage(&mut self, name: &str, total: usize, done: usize) {
        self.bar.stage(name, total, done);
    }

    fn row(&mut self, row: &TrainRow) {
        self.bar.row(row);
    }

    fn log(&mut self, line: &str) {
        self.bar.log(line);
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
                self.bar = TrainBar::new();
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
                self.bar.pb.finish_and_clear();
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
    let schedule = Schedule::resolve(
        args.quick,
        args.config.as_deref(),
        args.episodes,
        socnav_experiment::SARL_F_DEFAULT_EPISODES,
    )?;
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
