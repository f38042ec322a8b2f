//! The objective-order study (`socnav experiment orders`), the slides' future work — SARL_f trained with every
//! permutation of a set of objectives at one density, each evaluated on CrowdNav's test
//! cases, tabulated (success, collision, timeout, navigation time, discomfort, with 95 %
//! intervals), with the reward predictor's last fit and the wall time per order, a bar
//! chart and the learning curves of all orders in one figure, and a Markdown report.
//!
//! Each order is one SARL vs SARL_f training of SARL_f ([`crate::run_sarl_f`]) (`ORDER/train/hN-sarl_f`,
//! the order's names joined by `-`), so orders can also be trained one by one or in
//! parallel with `socnav experiment sarl-f --methods sarl_f --order A,B,C --output
//! DIR/A-B-C`, and [`run_orders`] picks them up; like there, every stage resumes. The
//! report's tables and plots are in [`crate::orders_report`].

use crate::error::{ExperimentError, Result};
use crate::observer::ExperimentObserver;
use crate::orders_plan::OrdersPlan;
use crate::orders_report::{OrderResult, plots, report_tables, results_json};
use crate::outcome::{Outcome, Report, write_results};
use crate::plan::Method;
use crate::stages::{Trained, evaluate_model, train_into};
use socnav_records::names::run;

/// Runs the objective-order study (resuming whatever a previous call finished); `command`
/// is quoted in the report as the way it was made.
pub fn run_orders(
    plan: &OrdersPlan,
    command: &str,
    observer: &mut dyn ExperimentObserver,
) -> Result<Outcome> {
    plan.validate()?;
    let mut rows = Vec::new();
    for order in plan.orders() {
        let sub = plan.order_plan(&order);
        // The same training `experiment sarl-f --methods sarl_f --order ...` would run.
        let dir = sub.train_dir(plan.humans, Method::SarlF);
        let config = sub.training_config(Method::SarlF);
        if !observer.keep_going() {
            return Ok(Outcome::Stopped);
        }
        if train_into(&dir, config, plan.humans, Method::SarlF, observer)? == Trained::Stopped {
            return Ok(Outcome::Stopped);
        }
        if !observer.keep_going() {
            return Ok(Outcome::Stopped);
        }
        let metrics = evaluate_model(&sub, plan.humans, Method::SarlF, plan.humans, observer)?;
        let csv = dir.join(run::TRAIN_CSV);
        let log = socnav_render::read_train_log(&csv).map_err(ExperimentError::record(&csv))?;
        rows.push(OrderResult {
            order,
            plan: sub,
            metrics,
            log,
        });
    }
    let mut s = report_tables(plan, &rows, command);
    plots(plan, &rows, &mut s)?;
    write_results(&plan.output, &results_json(&rows))?;
    Ok(Outcome::Complete(Report::write(&plan.output, s)?))
}
