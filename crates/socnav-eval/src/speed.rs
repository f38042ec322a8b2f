//! Speed of the simulator as a user meets it (`socnav bench sim`): environment steps per
//! second of whole episodes, resets included, with the ORCA robot on CrowdNav's test cases,
//! one thread; and CrowdNav's own figures on the same machine kind to compare with.
//! Criterion benches (`crates/*/benches`) measure the parts; this measures the whole loop.

use serde::Serialize;
use socnav_policy::{OrcaRobot, run_episode_summary};
use socnav_sim::{ConfigError, CrowdEnv, EnvConfig, Phase, ResetOptions, ScenarioError};
use std::time::Instant;

/// Why a speed measurement could not run.
#[derive(Debug, thiserror::Error)]
pub enum SpeedError {
    /// The measuring time is not a positive number.
    #[error("--seconds must be a positive number, got {0}")]
    Seconds(f64),
    /// The crowd size makes an invalid environment.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A scene could not be sampled.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// CrowdNav + Python-RVO2 as users install them, measured on this project's machine kind
/// (`docs/performance.md`): env steps per second including reset.
pub const CROWDNAV_STEPS_PER_SECOND: [(u32, f64); 3] = [(5, 3_700.0), (10, 850.0), (20, 120.0)];

/// One measured crowd size.
#[derive(Clone, Debug, PartialEq, Serialize)]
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

/// Measures one crowd size for at least `seconds` (positive and finite): ORCA robot,
/// CrowdNav's test cases in turn, resets included, one thread.
pub fn measure_sim(humans: u32, seconds: f64) -> Result<SimRow, SpeedError> {
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(SpeedError::Seconds(seconds));
    }
    let config = EnvConfig {
        sim: socnav_sim::SimSection {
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

/// The rows as `socnav bench sim` prints them: a table with each crowd size's ratio to
/// [`CROWDNAV_STEPS_PER_SECOND`] where CrowdNav was measured, and what was measured.
pub fn sim_table(rows: &[SimRow]) -> String {
    let mut s = format!(
        "{:>6}  {:>14}  {:>12}  {:>10}  {:>18}\n",
        "humans", "steps/s", "episodes/s", "steps/ep", "vs CrowdNav"
    );
    for r in rows {
        let reference = CROWDNAV_STEPS_PER_SECOND
            .iter()
            .find(|(h, _)| *h == r.humans);
        let ratio = reference.map_or("-".to_string(), |(_, c)| {
            format!("{:.0}x ({c:.0}/s)", r.steps_per_second / c)
        });
        s += &format!(
            "{:>6}  {:>14.0}  {:>12.0}  {:>10.1}  {:>18}\n",
            r.humans, r.steps_per_second, r.episodes_per_second, r.mean_steps, ratio
        );
    }
    s + "one thread, ORCA robot, CrowdNav test cases, reset included; CrowdNav figures measured on this machine kind\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_measurement_counts_whole_episodes_and_refuses_a_bad_duration() {
        let r = measure_sim(5, 0.05).unwrap();
        assert!(r.episodes >= 1 && r.steps_per_second > 0.0, "{r:?}");
        assert!((r.mean_steps - r.steps_per_second / r.episodes_per_second).abs() < 1e-6);
        for bad in [0.0, -1.0, f64::NAN] {
            assert!(matches!(measure_sim(5, bad), Err(SpeedError::Seconds(_))));
        }
    }

    #[test]
    fn the_table_compares_with_crowdnav_where_it_was_measured() {
        let row = |humans| SimRow {
            humans,
            steps_per_second: 37_000.0,
            episodes_per_second: 1000.0,
            mean_steps: 37.0,
            episodes: 10,
        };
        let t = sim_table(&[row(5), row(7)]);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 4, "{t}");
        assert!(lines[1].ends_with("10x (3700/s)"), "{t}");
        assert!(lines[2].ends_with(" -"), "{t}");
    }
}
