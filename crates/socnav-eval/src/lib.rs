//! socnav-eval: evaluation of robot policies on named suites.
//!
//! [`evaluate`] is the one pipeline every front end calls: a [`Suite`] and [`Policies`]
//! in, an [`Evaluation`] out, written by [`Evaluation::write`]; its thread rule is
//! [`worker_threads`] (results never depend on the thread count). The modules are private;
//! everything public is re-exported here. Module map:
//! - `suite`: [`run_suite`] runs a phase's cases in parallel (deterministically);
//! - `episode_stats`: each episode log's figures ([`EpisodeStats`]);
//! - `metrics`: [`aggregate`] combines them into the metric set ([`Metrics`],
//!   `docs/file-formats.md`) with 95 % intervals from `stats` ([`mean_ci`], [`wilson`]);
//! - `evaluation`: [`evaluate`] and [`Evaluation`];
//! - `report`: `metrics.json`, `episodes.csv`, `episodes.jsonl` and a readable [`table`];
//! - `request`: a front end's request (episodes, threads, output directory) checked by
//!   [`EvalRequest::new`], one rule for every front end;
//! - `run_info`: `run.json`, how an output was made ([`RunInfo`],
//!   [`Evaluation::write_run_info`]);
//! - `speed`: [`measure_sim`], the simulator's whole episode loop (`socnav bench sim`),
//!   and [`sim_table`], its rows as printed.

mod episode_stats;
mod evaluation;
mod metrics;
mod report;
mod request;
mod run_info;
mod speed;
mod stats;
mod suite;

pub use episode_stats::{EpisodeStats, INTIMATE_ZONE, PERSONAL_ZONE};
pub use evaluation::{
    EvalFiles, Evaluation, Policies, WriteError, evaluate, read_metrics, worker_threads,
};
pub use metrics::{Metrics, aggregate};
pub use report::{table, write_atomic, write_episodes_csv, write_episodes_jsonl, write_json};
pub use request::{EvalRequest, EvalRequestError, MAX_THREADS};
pub use run_info::RunInfo;
pub use speed::{CROWDNAV_STEPS_PER_SECOND, SimRow, SpeedError, measure_sim, sim_table};
pub use stats::{Z95, mean_ci, ratio_bootstrap, wilson};
pub use suite::{Suite, SuiteError, run_suite};
