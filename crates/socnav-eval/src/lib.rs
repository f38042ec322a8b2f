//! socnav-eval: evaluation of robot policies on named suites.
//!
//! [`evaluate`] is the one pipeline every front end calls: a [`Suite`] and [`Policies`]
//! in, an [`Evaluation`] out, written by [`Evaluation::write`]; its thread rule is
//! [`worker_threads`] (results never depend on the thread count). Underneath,
//! [`suite::run_suite`] runs a phase's cases in parallel (deterministically),
//! [`episode_stats`] turns each episode log into figures, [`metrics::aggregate`] combines
//! them into the metric set (`docs/file-formats.md`) with 95 % intervals, and [`report`] writes
//! `metrics.json`, `episodes.csv`, `episodes.jsonl` and a readable table. A front end's
//! request (episodes, threads, output directory) is checked by [`EvalRequest::new`], one
//! rule for every front end ([`request`]); how the output was made is `run.json`
//! ([`RunInfo`], [`Evaluation::write_run_info`]). [`speed`] measures the simulator's whole
//! episode loop (`socnav bench sim`).

pub mod episode_stats;
mod evaluation;
pub mod metrics;
pub mod report;
pub mod request;
mod run_info;
pub mod speed;
pub mod stats;
pub mod suite;

pub use episode_stats::EpisodeStats;
pub use evaluation::{
    EvalFiles, Evaluation, Policies, WriteError, evaluate, read_metrics, worker_threads,
};
pub use metrics::{Metrics, aggregate};
pub use request::{EvalRequest, EvalRequestError, MAX_THREADS};
pub use run_info::RunInfo;
pub use suite::{Suite, SuiteError, run_suite};
