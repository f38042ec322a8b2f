//! `socnav experiment sarl-f` and `orders`: the flags
//! ([`socnav_experiment::SarlFRequest`], [`socnav_experiment::OrdersRequest`]) become a plan,
//! [`socnav_experiment::run_sarl_f`] / [`socnav_experiment::run_orders`] run it, and
//! [`TrainBar`] shows its progress: a bar per training, a line per reused training
//! and per evaluation, the report on standard output.

use crate::train_bar::TrainBar;
use anyhow::Result;
use socnav_experiment::{OrdersRequest, Outcome, SarlFRequest};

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
pub fn sarl_f(request: SarlFRequest, command: &str) -> Result<()> {
    let plan = request.plan()?;
    present(socnav_experiment::run_sarl_f(
        &plan,
        command,
        &mut TrainBar::hidden(),
    )?);
    Ok(())
}

/// Runs `socnav experiment orders`.
pub fn orders(request: OrdersRequest, command: &str) -> Result<()> {
    let plan = request.plan()?;
    present(socnav_experiment::run_orders(
        &plan,
        command,
        &mut TrainBar::hidden(),
    )?);
    Ok(())
}
