//! `socnav bench sim` and `socnav bench policy`: the measurements are library calls
//! (`socnav_eval::speed`, `socnav_learn::speed`); this prints them as a table or JSON.

use anyhow::{Result, bail};
use socnav_eval::speed::{measure_sim, sim_table};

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
pub fn policy(
    policies: &[socnav_learn::NetKind],
    humans: &[u32],
    repeats: usize,
    json: bool,
    with_predictor: bool,
) -> Result<()> {
    if repeats == 0 {
        bail!("--repeats must be at least 1");
    }
    let out = socnav_learn::speed::bench_policies(policies, humans, repeats, with_predictor)?;
    if json {
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    print!("{}", out.table(repeats));
    Ok(())
}
