//! The `socnav` binary: parses the command line, runs the subcommand, maps errors to a
//! non-zero exit code with the full error chain.
#![allow(clippy::print_stdout)]

mod cli;
mod cmd_bench;
mod cmd_check;
mod cmd_config;
mod cmd_eval;
mod cmd_goal;
mod cmd_goal_args;
mod cmd_goal_experiment;
mod cmd_goal_game;
mod cmd_goal_play;
mod cmd_goal_svg;
mod cmd_train;
mod env_args;
mod learned;
mod progress;

use clap::Parser;
use cli::{BenchCommand, CheckCommand, Cli, Command, ConfigCommand};
use std::process::ExitCode;

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Eval(args) => cmd_eval::run(args)?,
        Command::Check(CheckCommand::Orca {
            fixture,
            tolerance,
            json,
        }) => {
            return cmd_check::orca(&fixture, tolerance, json);
        }
        Command::Bench(BenchCommand::Sim {
            humans,
            seconds,
            json,
        }) => cmd_bench::run(&humans, seconds, json)?,
        Command::Bench(BenchCommand::Policy {
            policies,
            humans,
            repeats,
            json,
        }) => cmd_bench::policy(&policies, &humans, repeats, json)?,
        Command::Train(args) => cmd_train::run(args)?,
        Command::Config(ConfigCommand::Show { env }) => cmd_config::show(&env)?,
        Command::Config(ConfigCommand::Check { files }) => cmd_config::check(&files)?,
        Command::Goal(cmd) => return cmd_goal::goal(cmd),
        Command::Demos(args) => cmd_goal::demos(args)?,
        Command::Play(args) => cmd_goal_play::run(args)?,
        Command::Experiment(cmd) => cmd_goal_experiment::run(cmd)?,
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
