//! `socnav experiment orders`: the flags become a [`socnav_experiment::OrdersPlan`],
//! [`socnav_experiment::run_orders`] runs it, drawn as `experiment sarl-f` is
//! ([`crate::cmd_experiment::Terminal`]).

use crate::cli::OrdersArgs;
use crate::cmd_experiment::{Terminal, present};
use anyhow::Result;
use socnav_experiment::{OrdersPlan, Schedule};

/// Runs `socnav experiment orders`.
pub fn orders(args: OrdersArgs, command: &str) -> Result<()> {
    let schedule = Schedule::resolve(
        args.quick,
        args.config.as_deref(),
        args.episodes,
        socnav_experiment::ORDERS_DEFAULT_EPISODES,
    )?;
    let plan = OrdersPlan {
        objectives: args.objectives,
        humans: args.humans,
        schedule,
        test_episodes: args.test_episodes,
        output: args.output,
        seed: args.seed,
    };
    present(socnav_experiment::run_orders(
        &plan,
        command,
        &mut Terminal::default(),
    )?);
    Ok(())
}
