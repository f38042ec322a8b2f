//! `socnav bench sim`: environment steps per second, reset included, ORCA robot, test cases,
//! one thread.

use anyhow::{Result, bail};
use serde::Serialize;
use socnav_policy::{OrcaRobot, run_episode_summary};
use socnav_sim::{CrowdEnv, EnvConfig, Phase, ResetOptions};
use std::time::Instant;

/// CrowdNav + Python-RVO2 as users install them, measured on this project's machine kind
/// (`spec/crowdnav.md`): env steps per second including reset.
const CROWDNAV_STEPS_PER_SECOND: [(u32, f64); 3] = [(5, 3_700.0), (10, 850.0), (20, 120.0)];

/// One measured crowd size.
#[derive(Debug, Serialize)]
pub struct SimRow {
    /// Humans in the scene.
    pub humans: u32,
    /// Environment steps per second (resets included in the time).
    pub steps_per_second: f64,
    /// Episodes per second.
    pub episodes_per_second: f64,
    /// Mean steps per episode.
    pub mean_steps: f64,
    /// Episodes measured.
    pub episodes: u64,
}

/// Measures one crowd size for at least `seconds`.
pub fn measure(humans: u32, seconds: f64) -> Result<SimRow> {
    let config = EnvConfig {
        sim: socnav_sim::config::SimSection {
            human_num: humans,
            ..Default::default()
        },
        ..Default::default()
    };
    config.validate()?;
    let test_size = config.env.test_size as u64;
    let mut env = CrowdEnv::new(config.clone())?;
    let mut robot = OrcaRobot::new(0.0, config.orca.clone(), config.env.time_step);
    // Warm-up: one pass over a few cases.
    for case in 0..5.min(test_size) {
        run_episode_summary(
            &mut env,
            &mut robot,
            ResetOptions {
                phase: Phase::Test,
                case: Some(case),
                multiagent: true,
            },
        )?;
    }
    let (mut steps, mut episodes) = (0u64, 0u64);
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < seconds {
        let case = episodes % test_size;
        let s = run_episode_summary(
            &mut env,
            &mut robot,
            ResetOptions {
                phase: Phase::Test,
                case: Some(case),
                multiagent: true,
            },
        )?;
        steps += s.steps as u64;
        episodes += 1;
    }
    let elapsed = start.elapsed().as_secs_f64();
    Ok(SimRow {
        humans,
        steps_per_second: steps as f64 / elapsed,
        episodes_per_second: episodes as f64 / elapsed,
        mean_steps: steps as f64 / episodes as f64,
        episodes,
    })
}

/// Runs `socnav bench sim`.
pub fn run(humans: &[u32], seconds: f64, json: bool) -> Result<()> {
    if !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seconds must be a positive number, got {seconds}");
    }
    let rows = humans
        .iter()
        .map(|&h| measure(h, seconds))
        .collect::<Result<Vec<_>>>()?;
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
