//! `socnav experiment goal-seeking`: the paper's comparison (III.C). The flags as a
//! `socnav_goal_learn::ExperimentRequest`, one call of
//! `socnav_goal_learn::run_goal_experiment` (the runs, `episodes.csv`, `results.json`,
//! fig. 6, the renders and `report.md` are the library's), a progress bar and the report
//! printed.
#![allow(clippy::print_stdout)]

use crate::goal_common::policy_error;
use crate::progress::bar;
use socnav_goal_learn::{ExperimentRequest, ExperimentRunError, run_goal_experiment};

/// `socnav experiment goal-seeking`.
pub fn goal_seeking(request: ExperimentRequest) -> anyhow::Result<()> {
    let pb = bar(request.total_episodes(), "episodes");
    let result = run_goal_experiment(&request, || pb.inc(1));
    pb.finish_and_clear();
    let (_, report) = result.map_err(|e| match e {
        ExperimentRunError::NoEpisodes => anyhow::anyhow!("--episodes must be at least 1"),
        ExperimentRunError::Policy(e) => policy_error(e),
        e => e.into(),
    })?;
    println!("{report}");
    Ok(())
}
