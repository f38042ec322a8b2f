//! `socnav check orca`: replay an RVO2 golden-data file through socnav's ORCA and report
//! the largest errors.

use crate::cli::CheckOrcaArgs;
use anyhow::{Context, Result};
use socnav_orca::fixture;
use std::process::ExitCode;

/// Runs `socnav check orca`; exit code 1 when an error exceeds `tolerance`.
pub fn orca(args: &CheckOrcaArgs) -> Result<ExitCode> {
    let (path, tolerance) = (&args.fixture, args.tolerance);
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        anyhow::bail!("--tolerance must be a finite number >= 0, got {tolerance}");
    }
    let fx =
        fixture::load(path).with_context(|| format!("loading ORCA fixture {}", path.display()))?;
    let report = fixture::replay(&fx);
    let pass = report.passes(tolerance);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.table(tolerance));
    }
    Ok(if pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
