//! Integration tests of the policies and the episode loop.

use socnav_policy::{
    ActContext, Decision, LinearRobot, OrcaRobot, RobotPolicy, run_episode, run_episode_summary,
};
use socnav_sim::{Action, Collider, CrowdEnv, EnvConfig, Outcome, Phase, ResetOptions};

fn test_opts(case: u64) -> ResetOptions {
    ResetOptions {
        phase: Phase::Test,
        case: Some(case),
        multiagent: true,
    }
}

fn orca(config: &EnvConfig, safety_space: f64) -> OrcaRobot {
    OrcaRobot::new(safety_space, config.orca.clone(), config.env.time_step)
}

#[test]
fn orca_and_linear_robots_reach_the_goal_in_an_empty_world() {
    let mut config = EnvConfig::default();
    config.sim.human_num = 0;
    let mut env = CrowdEnv::new(config.clone()).unwrap();
    let mut policies: Vec<Box<dyn RobotPolicy>> =
        vec![Box::new(orca(&config, 0.0)), Box::new(LinearRobot)];
    for p in policies.iter_mut() {
        let log = run_episode(&mut env, p.as_mut(), test_opts(0)).unwrap();
        assert_eq!(log.outcome, Outcome::ReachGoal, "{}", p.name());
        assert_eq!(log.frames.len(), log.steps.len() + 1);
        assert_eq!(log.policy, p.name());
        // 8 m at 1 m/s; ORCA slows down within 1 m of the goal, so it needs a little longer.
        assert!(
            (7.75..=9.0).contains(&log.time),
            "{} took {}",
            p.name(),
            log.time
        );
    }
}

#[test]
fn safety_space_keeps_the_orca_robot_further_from_humans() {
    let config = EnvConfig::default();
    let mut env = CrowdEnv::new(config.clone()).unwrap();
    let mean_gap = |ss: f64, env: &mut CrowdEnv| {
        let mut robot = orca(&config, ss);
        let gaps: Vec<f64> = (0..100)
            .map(|c| {
                let log = run_episode(env, &mut robot, test_opts(c)).unwrap();
                log.steps
                    .iter()
                    .filter_map(|s| s.d_min)
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        gaps.iter().sum::<f64>() / gaps.len() as f64
    };
    let plain = mean_gap(0.0, &mut env);
    let padded = mean_gap(0.15, &mut env);
    assert!(
        padded > plain + 0.05,
        "safety space 0.15: {padded}, none: {plain}"
    );
}

#[test]
fn orca_robot_steers_around_static_obstacles() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs/static-obstacles.toml");
    let mut config = EnvConfig::load(&path).unwrap();
    config.sim.human_num = 0;
    let mut env = CrowdEnv::new(config.clone()).unwrap();
    let mut robot = orca(&config, 0.0);
    let log = run_episode(&mut env, &mut robot, test_opts(0)).unwrap();
    // The wall juts into the straight line, so ORCA slides past its corner (a wall squarely
    // across the path would be ORCA's classic dead end: it has no global planner).
    assert_eq!(log.outcome, Outcome::ReachGoal, "after {} s", log.time);
    let mut linear = LinearRobot;
    let log = run_episode(&mut env, &mut linear, test_opts(0)).unwrap();
    assert_eq!(
        log.outcome,
        Outcome::Collision {
            collider: Collider::Obstacle(2)
        }
    );
}

/// A policy that explores like CrowdNav: one `random()` per step, a random action index
/// when below epsilon.
struct Explorer {
    draws: Vec<f64>,
}

impl RobotPolicy for Explorer {
    fn name(&self) -> &str {
        "explorer"
    }
    fn act(&mut self, ctx: &mut ActContext<'_>) -> Decision {
        let p = ctx.rng.random();
        self.draws.push(p);
        let k = if p < 0.5 {
            ctx.rng.below(81) as f64
        } else {
            0.0
        };
        Action::Holonomic {
            vx: (k / 81.0) - 0.5,
            vy: 0.5,
        }
        .into()
    }
}

#[test]
fn policies_draw_from_the_scenario_stream_reproducibly() {
    let mut env = CrowdEnv::new(EnvConfig::default()).unwrap();
    let mut a = Explorer { draws: vec![] };
    let mut b = Explorer { draws: vec![] };
    let la = run_episode(&mut env, &mut a, test_opts(7)).unwrap();
    let lb = run_episode(&mut env, &mut b, test_opts(7)).unwrap();
    assert_eq!(a.draws, b.draws);
    assert_eq!(la, lb);
    // The stream continues after the scene draws (5 humans x 3 draws at least).
    let mut rng = socnav_sim::NumpyRandom::new(1007);
    let first = rng.random();
    assert_ne!(a.draws[0], first);
}

#[test]
fn summary_and_full_log_agree() {
    let config = EnvConfig::default();
    let mut env = CrowdEnv::new(config.clone()).unwrap();
    let mut robot = orca(&config, 0.0);
    for case in 0..20 {
        let log = run_episode(&mut env, &mut robot, test_opts(case)).unwrap();
        let s = run_episode_summary(&mut env, &mut robot, test_opts(case)).unwrap();
        assert_eq!(
            (s.outcome, s.steps as usize, s.time),
            (log.outcome, log.steps.len(), log.time)
        );
    }
}

#[test]
fn single_agent_policy_trains_against_one_human() {
    let config = EnvConfig::default();
    let mut env = CrowdEnv::new(config.clone()).unwrap();
    let mut robot = orca(&config, 0.0);
    let opts = ResetOptions {
        phase: Phase::Train,
        case: None,
        multiagent: true,
    };
    let log = run_episode(&mut env, &mut robot, opts).unwrap();
    assert_eq!(
        log.humans.len(),
        1,
        "ORCA is not a multi-agent policy: CrowdNav gives it one human"
    );
}
