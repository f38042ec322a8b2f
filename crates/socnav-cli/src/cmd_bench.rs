//! `socnav bench sim` and `socnav bench policy`: the measurements are library calls
//! (`socnav_eval::speed`, `socnav_learn::speed`); this prints them as a table or JSON.

use anyhow::{Result, bail};
use socnav_eval::{CROWDNAV_STEPS_PER_SECOND, measure_sim};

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
    println!(
        "{:>6}  {:>14}  {:>12}  {:>10}  {:>18}",
        "humans", "steps/s", "episodes/s", "steps/ep", "vs CrowdNav"
    );
    for r in &rows {
        let reference = CROWDNAV_STEPS_PER_SECOND
            .iter()
            .find(|(h, _)| *h == r.humans);
        let ratio = reference.map_or("-".to_string(), |(_, s)| {
            format!("{:.0}x ({s:.0}/s)", r.steps_per_second / s)
        });
        println!(
            "{:>6}  {:>14.0}  {:>12.0}  {:>10.1}  {:>18}",
            r.humans, r.steps_per_second, r.episodes_per_second, r.mean_steps, ratio
        );
    }
    println!(
        "one thread, ORCA robot, CrowdNav test cases, reset included; CrowdNav figures measured on this machine kind"
    );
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
    println!(
        "action selection (81 one-step look-aheads in one batch), one thread, median of {repeats}:"
    );
    for r in &out.act_ms {
        let name = if r.reward == "predictor" {
            format!("{}+f", r.policy)
        } else {
            r.policy.to_string()
        };
        println!(
            "  {:<10} {:>3} humans  {:>8.3} ms  ({:.0} GFLOP/s)",
            name, r.humans, r.ms, r.gflops
        );
    }
    println!("one training batch (forward + backward + SGD step), B = 100, 5 humans:");
    for r in &out.train_batch_ms {
        println!("  {:<8} {} thread(s) {:>8.3} ms", r.policy, r.threads, r.ms);
    }
    println!(
        "CrowdNav's full default schedule, extrapolated from these medians (~30 steps per episode):"
    );
    for e in &out.full_schedule_estimate {
        println!("  {:<8} {:>6.1} min", e.policy, e.minutes);
    }
    println!(
        "CrowdNav on this machine kind: SARL action selection ~79 ms (5 humans), a SARL batch ~5 ms"
    );
    Ok(())
}
