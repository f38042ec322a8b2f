//! `socnav bench sim` and `socnav bench policy`: the measurements are library calls
//! (`socnav_eval::measure_sim`, `socnav_learn::speed`); this prints them as a table or JSON.

use crate::cli::BenchPolicyArgs;
use anyhow::{Result, bail};
use socnav_eval::{measure_sim, sim_table};

/// Runs `socnav bench sim`.
pub fn run(humans: &[u32], seconds: f64, json: bool) -> Result<()> {
    let rows = humans
        .iter()
        .map(|&h| measure_sim(h, seconds))
        .collect::<Result<Vec<_>, _>>()?;
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    print!("{}", sim_table(&rows));
    Ok(())
}

/// Runs `socnav bench policy`.
pub fn policy(a: &BenchPolicyArgs) -> Result<()> {
    if a.repeats == 0 {
        bail!("--repeats must be at least 1");
    }
    let out = socnav_learn::bench_policies(&a.policies, &a.humans, a.repeats, a.with_predictor)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    print!("{}", out.table(a.repeats));
    Ok(())
}
