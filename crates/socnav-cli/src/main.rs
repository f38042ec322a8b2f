//! The `socnav` binary: parses the command line, runs the subcommand, maps errors to a
//! non-zero exit code with the full error chain.
#![allow(clippy::print_stdout)]

mod cli;
mod cmd_bench;
mod cmd_check;
mod cmd_config;
mod cmd_eval;
mod cmd_experiment;
mod cmd_goal;
mod cmd_goal_args;
mod cmd_goal_bridge;
mod cmd_goal_play;
mod cmd_goal_train;
mod cmd_plot;
mod cmd_render;
mod cmd_train;
mod goal_common;
mod progress;
mod train_bar;

use clap::Parser;
use cli::{
    BenchCommand, CheckCommand, Cli, Command, ConfigCommand, ExperimentCommand, PlotCommand,
};
use std::process::ExitCode;

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Eval(args) => cmd_eval::run(args)?,
        Command::Check(CheckCommand::Orca(args)) => return cmd_check::orca(&args),
        Command::Bench(BenchCommand::Sim {
            humans,
            seconds,
            json,
        }) => cmd_bench::run(&humans, seconds, json)?,
        Command::Bench(BenchCommand::Policy(args)) => cmd_bench::policy(&args)?,
        Command::Train(args) => cmd_train::run(args)?,
        Command::Config(ConfigCommand::Show { env }) => cmd_config::show(&env)?,
        Command::Config(ConfigCommand::Check { files }) => cmd_config::check(&files)?,
        Command::Render(args) => cmd_render::run(args)?,
        Command::View(args) => cmd_render::view(args)?,
        Command::Plot(PlotCommand::Train(args)) => cmd_plot::train(&args)?,
        Command::Plot(PlotCommand::Eval {
            dirs,
            labels,
            output,
        }) => cmd_plot::eval(&dirs, &labels, &output)?,
        Command::Plot(PlotCommand::Probes { dir, output }) => cmd_plot::probes(&dir, output)?,
        Command::Experiment(ExperimentCommand::SarlF(args)) => {
            cmd_experiment::sarl_f(args, &invocation())?
        }
        Command::Experiment(ExperimentCommand::Orders(args)) => {
            cmd_experiment::orders(args, &invocation())?
        }
        Command::Report(args) => cmd_plot::report(args, &invocation())?,
        Command::Experiment(ExperimentCommand::GoalSeeking(args)) => cmd_goal::goal_seeking(args)?,
        Command::Goal(cmd) => return cmd_goal::goal(cmd),
        Command::Demos(args) => cmd_goal::demos(args)?,
        Command::Play(args) => cmd_goal_play::run(args)?,
    }
    Ok(ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// The command line as a user would type it (`socnav ...`, whatever path the binary ran
/// from), for reports that say how they were made.
fn invocation() -> String {
    std::iter::once("socnav".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ")
}
