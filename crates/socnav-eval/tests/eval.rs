//! Integration tests of evaluation: the ORCA baseline against CrowdNav's published row,
//! determinism across runs and thread counts, and the metric file schema.

use socnav_eval::{EpisodeStats, Suite, aggregate, run_suite};
use socnav_policy::{LinearRobot, OrcaRobot, RobotPolicy};
use socnav_sim::{EnvConfig, EpisodeLog, Phase};

fn orca_factory(config: &EnvConfig) -> impl Fn() -> Box<dyn RobotPolicy> + Sync + use<> {
    let (orca, dt) = (config.orca.clone(), config.env.time_step);
    move || Box::new(OrcaRobot::new(0.0, orca.clone(), dt)) as Box<dyn RobotPolicy>
}

fn run(config: &EnvConfig, episodes: usize, threads: usize) -> Vec<EpisodeLog> {
    let suite = Suite {
        config: config.clone(),
        phase: Phase::Test,
        episodes,
    };
    run_suite(&suite, &orca_factory(config), threads, &|_| {}).unwrap()
}

#[test]
fn orca_robot_reproduces_crowdnavs_published_orca_row_on_the_500_test_cases() {
    // CrowdNav paper, ORCA, 5 humans, invisible robot: success 0.43, collision 0.57,
    // navigation time 10.86 s.
    let config = EnvConfig::default();
    let logs = run(&config, 500, 2);
    let stats: Vec<EpisodeStats> = logs.iter().map(|l| EpisodeStats::of(l, 0.9)).collect();
    let m = aggregate(&stats, config.env.time_limit, config.env.time_step);
    assert!(
        (m.success_rate - 0.43).abs() <= 0.01,
        "success {}",
        m.success_rate
    );
    assert!(
        (m.collision_rate - 0.57).abs() <= 0.01,
        "collision {}",
        m.collision_rate
    );
    assert!(
        (m.nav_time - 10.86).abs() <= 0.01,
        "nav time {}",
        m.nav_time
    );
    // Pinned regression figures of this implementation (bit-faithful ORCA + CrowdNav seeds).
    let count = |o: &str| stats.iter().filter(|s| s.outcome == o).count();
    assert_eq!(
        (count("reach_goal"), count("collision"), count("timeout")),
        (213, 284, 3)
    );
    // The published reward 0.054 is the discounted success + collision part; the danger
    // penalties of CrowdNav's current code bring the total to -0.022.
    let terminal: f64 = logs
        .iter()
        .map(|l| {
            l.steps
                .iter()
                .enumerate()
                .filter(|(_, s)| s.outcome.is_terminal())
                .map(|(t, s)| 0.9f64.powf(t as f64 * 0.25) * s.reward)
                .sum::<f64>()
        })
        .sum::<f64>()
        / 500.0;
    assert!(
        (terminal - 0.054).abs() < 0.001,
        "terminal part of the return {terminal}"
    );
    assert!(
        (m.discounted_reward - -0.022).abs() < 0.001,
        "{}",
        m.discounted_reward
    );
}

#[test]
fn same_seed_same_result_bit_for_bit_across_runs_and_thread_counts() {
    let mut config = EnvConfig::default();
    config.sim.human_num = 10;
    let a = run(&config, 300, 1);
    let b = run(&config, 300, 2);
    let c = run(&config, 300, 2);
    assert_eq!(a.len(), 300);
    let bits = |logs: &[EpisodeLog]| -> Vec<u64> {
        logs.iter()
            .flat_map(|l| {
                l.frames.iter().flat_map(|f| {
                    f.robot
                        .iter()
                        .chain(f.humans.iter().flatten())
                        .map(|v| v.to_bits())
                })
            })
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a, b);
    assert_eq!(b, c);
}

#[test]
fn linear_robot_walks_straight_and_mostly_collides_with_the_invisible_crowd() {
    let config = EnvConfig::default();
    let suite = Suite {
        config: config.clone(),
        phase: Phase::Test,
        episodes: 100,
    };
    let logs = run_suite(
        &suite,
        &|| Box::new(LinearRobot) as Box<dyn RobotPolicy>,
        2,
        &|_| {},
    )
    .unwrap();
    let stats: Vec<EpisodeStats> = logs.iter().map(|l| EpisodeStats::of(l, 0.9)).collect();
    let m = aggregate(&stats, 25.0, 0.25);
    assert!(m.collision_rate > 0.9, "{}", m.collision_rate);
    for s in stats.iter().filter(|s| s.outcome == "reach_goal") {
        // 8 m at 1 m/s, done once within 0.3 m of the goal: 31 steps.
        assert_eq!(s.steps, 31);
        assert!((s.spl - 1.0).abs() < 1e-9);
    }
}

#[test]
fn metrics_json_has_every_documented_key_with_intervals() {
    let config = EnvConfig::default();
    let logs = run(&config, 20, 2);
    let stats: Vec<EpisodeStats> = logs.iter().map(|l| EpisodeStats::of(l, 0.9)).collect();
    let json = serde_json::to_value(aggregate(&stats, 25.0, 0.25)).unwrap();
    for key in [
        "success_rate",
        "collision_rate",
        "timeout_rate",
        "nav_time",
        "discounted_reward",
        "discomfort_frequency",
        "min_separation_in_danger",
        "path_length",
        "spl",
        "min_distance",
        "jerk",
    ] {
        assert!(json.get(key).is_some(), "missing {key}");
        let ci = json
            .get(format!("{key}_ci"))
            .unwrap_or_else(|| panic!("missing {key}_ci"));
        let pair = ci
            .as_array()
            .unwrap_or_else(|| panic!("{key}_ci is not a pair: {ci}"));
        assert_eq!(pair.len(), 2);
        let v = json[key].as_f64().unwrap();
        let (lo, hi) = (pair[0].as_f64().unwrap(), pair[1].as_f64().unwrap());
        assert!(
            lo <= v + 1e-12 && v <= hi + 1e-12,
            "{key}: {v} outside [{lo}, {hi}]"
        );
    }
}

#[test]
fn too_many_episodes_is_a_clear_error() {
    let config = EnvConfig::default();
    let suite = Suite {
        config: config.clone(),
        phase: Phase::Test,
        episodes: 501,
    };
    let err = run_suite(&suite, &orca_factory(&config), 1, &|_| {})
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("501") && err.contains("500") && err.contains("test_size"),
        "{err}"
    );
}
