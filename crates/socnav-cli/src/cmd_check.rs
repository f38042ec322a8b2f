//! `socnav check orca`: replay an RVO2 golden-data file through socnav's ORCA and report
//! the largest errors.

use anyhow::{Context, Result};
use socnav_orca::fixture;
use std::path::Path;
use std::process::ExitCode;

/// Runs `socnav check orca`; exit code 1 when an error exceeds `tolerance`.
pub fn orca(path: &Path, tolerance: f64, json: bool) -> Result<ExitCode> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        anyhow::bail!("--tolerance must be a finite number >= 0, got {tolerance}");
    }
    let fx =
        fixture::load(path).with_context(|| format!("loading ORCA fixture {}", path.display()))?;
    let report = fixture::replay(&fx);
    let t = &report.total;
    let worst = t
        .max_velocity_error
        .max(t.max_position_error)
        .max(t.max_rollout_position_error);
    let pass =
        worst <= tolerance && t.obstacle_vertex_count_mismatches == 0 && t.obstacle_errors == 0;
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "{:<28} {:>7} {:>7} {:>12} {:>12} {:>9} {:>14}",
            "case", "frames", "solves", "max |dv|", "max |dp|", "rollouts", "rollout |dp|"
        );
        for c in &report.cases {
            println!(
                "{:<28} {:>7} {:>7} {:>12.3e} {:>12.3e} {:>9} {:>14.3e}",
                c.name,
                c.frames,
                c.agent_solves,
                c.max_velocity_error,
                c.max_position_error,
                c.rollouts,
                c.max_rollout_position_error
            );
        }
        println!(
            "frames: {}   max velocity error: {:.3e} m/s   max position error: {:.3e} m   rollout position error: {:.3e} m ({} rollouts, {} steps)",
            t.frames,
            t.max_velocity_error,
            t.max_position_error,
            t.max_rollout_position_error,
            t.rollouts,
            t.rollout_steps
        );
        println!(
            "bit-exact: {}   velocity bit mismatches: {}   rollout bit mismatches: {}   obstacle vertex-count mismatches: {}",
            if t.bit_exact { "yes" } else { "no" },
            t.velocity_bit_mismatches,
            t.rollout_position_bit_mismatches,
            t.obstacle_vertex_count_mismatches
        );
        println!(
            "{} (tolerance {tolerance:e})",
            if pass { "PASS" } else { "FAIL" }
        );
    }
    Ok(if pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
