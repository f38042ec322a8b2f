//! socnav-experiment: the experiments of the SARL_f slides as library calls, so every
//! front end (the `socnav experiment` CLI, Python bindings, a Ray trial) runs the same
//! code: SARL vs SARL_f per human count with the generalisation matrix ([`run_sarl_f`]),
//! and the objective-order study ([`run_orders`]), each resumable stage by stage, each
//! ending in `results.json` and a Markdown report with 95 % intervals, plots and renders.
//!
//! Module map:
//! - `plan`: [`Method`], the shared [`Schedule`], [`SarlFPlan`] with its checks and
//!   directory layout; `orders_plan`: [`OrdersPlan`];
//! - `stages`: the two resumable stages, [`train_into`] and [`evaluate_model`] (through
//!   [`socnav_eval::evaluate`]); `reuse`: whether a finished run may be reused
//!   ([`check_same_settings`], [`trained`]);
//! - `sarl_f`, `orders`: the two experiments end to end;
//! - `sarl_f_report` (tables and the slides' claims), `flatness` (has training
//!   flattened?), `training_records` (the predictor's last fit, training cost),
//!   `sarl_f_figures` (plots, renders), `orders_report`, `format` (shared cells): the
//!   reports;
//! - `observer`: [`ExperimentObserver`] (progress, metrics, stopping) and its [`Event`]s;
//!   `outcome`: [`Outcome`], [`Report`]; `error`: [`ExperimentError`];
//! - `requests`: a front end's raw inputs, [`SarlFRequest`] and [`OrdersRequest`], made
//!   plans (with the `clap` feature, the flags of `socnav experiment sarl-f` / `orders`).
//!
//! ```
//! use socnav_experiment::{Method, SarlFPlan, Schedule};
//!
//! let plan = SarlFPlan {
//!     humans: vec![5, 10],
//!     schedule: Schedule::resolve(true, None, Some(100), 20_000)?,
//!     test_episodes: 100,
//!     order: None,
//!     methods: vec!["sarl".parse()?, Method::SarlF],
//!     output: "runs/sarl-f".into(),
//!     seed: 0,
//! };
//! plan.validate()?;
//! assert!(plan.train_dir(5, Method::SarlF).ends_with("train/h5-sarl_f"));
//! assert!(plan.schedule.summary().contains("100 RL episodes"));
//! // socnav_experiment::run_sarl_f(&plan, "socnav experiment sarl-f ...", &mut Quiet)
//! // trains, evaluates and writes the report.
//! # Ok::<(), socnav_experiment::ExperimentError>(())
//! ```

mod error;
mod flatness;
mod format;
mod observer;
mod orders;
mod orders_plan;
mod orders_report;
mod outcome;
mod plan;
mod requests;
mod reuse;
mod sarl_f;
mod sarl_f_figures;
mod sarl_f_report;
mod stages;
mod training_records;

pub use error::{ExperimentError, Result};
pub use observer::{Event, ExperimentObserver, Quiet};
pub use orders::run_orders;
pub use orders_plan::OrdersPlan;
pub use outcome::{Outcome, Report};
pub use plan::{
    Method, ORDERS_DEFAULT_EPISODES, SARL_F_DEFAULT_EPISODES, SarlFPlan, Schedule, parse_order,
};
pub use requests::{OrdersRequest, SarlFRequest};
pub use reuse::{check_same_settings, trained};
pub use sarl_f::run_sarl_f;
pub use sarl_f_report::MatrixCell;
pub use stages::{Trained, evaluate_model, train_into};
