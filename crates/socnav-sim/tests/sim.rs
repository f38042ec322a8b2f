//! Integration tests of the simulator: CrowdNav-compatible scenes, step semantics,
//! determinism, configuration presets and robustness properties.

use proptest::prelude::*;
use socnav_sim::{
    Action, Collider, CrowdEnv, EnvConfig, FullState, Human, Kinematics, Obstacles, Outcome, Phase,
    ResetOptions, ScenarioKind, World, WorldParams,
};
use socnav_sim::{HumanPolicyKind, ObstacleConfig};
use std::sync::Arc;

fn test_case(config: EnvConfig, case: u64) -> CrowdEnv {
    let mut env = CrowdEnv::new(config).unwrap();
    env.reset(ResetOptions {
        phase: Phase::Test,
        case: Some(case),
        multiagent: true,
    })
    .unwrap();
    env
}

#[test]
fn test_case_0_places_humans_exactly_where_crowdnav_does() {
    let env = test_case(EnvConfig::default(), 0);
    let expected = [
        (-2.662555908466, -2.837985290327),
        (-3.602510721859, 0.158978184990),
        (3.767053271373, 0.745156303018),
        (1.887199241037, -3.111198654676),
        (-3.434022685176, 2.751288189028),
    ];
    let humans = env.world().humans();
    assert_eq!(humans.len(), 5);
    for (h, (x, y)) in humans.iter().zip(expected) {
        assert!(
            (h.state.px - x).abs() < 1e-11 && (h.state.py - y).abs() < 1e-11,
            "{:?}",
            h.state
        );
        assert_eq!((h.state.gx, h.state.gy), (-h.state.px, -h.state.py));
    }
    let r = env.world().robot();
    assert_eq!(
        (r.px, r.py, r.gx, r.gy, r.theta),
        (0.0, -4.0, 0.0, 4.0, std::f64::consts::FRAC_PI_2)
    );
}

fn params(config: &EnvConfig) -> Arc<WorldParams> {
    Arc::new(WorldParams::from_config(config))
}

fn robot_at(px: f64, py: f64, gx: f64, gy: f64) -> FullState {
    FullState {
        px,
        py,
        vx: 0.0,
        vy: 0.0,
        radius: 0.3,
        gx,
        gy,
        v_pref: 1.0,
        theta: std::f64::consts::FRAC_PI_2,
    }
}

fn human(px: f64, py: f64, vx: f64, vy: f64, gx: f64, gy: f64, policy: HumanPolicyKind) -> Human {
    Human {
        state: FullState {
            px,
            py,
            vx,
            vy,
            radius: 0.3,
            gx,
            gy,
            v_pref: 1.0,
            theta: 0.0,
        },
        policy,
    }
}

fn world(robot: FullState, humans: Vec<Human>) -> World {
    let c = EnvConfig::default();
    World::new(params(&c), Arc::new(Obstacles::none()), robot, humans)
}

#[test]
fn standing_still_times_out_on_step_97_with_zero_reward() {
    let mut w = world(robot_at(0.0, -4.0, 0.0, 4.0), vec![]);
    for step in 1..=97 {
        let t = w.step(Action::STOP);
        if step < 97 {
            assert_eq!(t.outcome, Outcome::Nothing, "step {step}");
        } else {
            assert_eq!(t.outcome, Outcome::Timeout);
            assert_eq!(t.reward, 0.0);
        }
    }
    assert_eq!(w.steps(), 97);
}

#[test]
fn collision_is_detected_on_the_swept_segment_not_just_the_end_points() {
    // A human 1.0 m to the right, moving left at 8 m/s: during the step it passes through
    // the robot (start gap 0.4 m, end position 1 m to the left, gap 0.4 m again).
    let h = human(1.0, 0.0, -8.0, 0.0, -10.0, 0.0, HumanPolicyKind::Static);
    let w = world(robot_at(0.0, 0.0, 0.0, 4.0), vec![h]);
    let t = w.lookahead(Action::STOP);
    assert_eq!(
        t.outcome,
        Outcome::Collision {
            collider: Collider::Human(0)
        }
    );
    assert_eq!(t.reward, -0.25);
    assert_eq!(t.reward_vector.collision, -1.0);
}

#[test]
fn danger_reward_is_gap_minus_discomfort_times_half_time_step() {
    // Gap 0.1 m (centres 0.7 apart, radii 0.3 + 0.3).
    let h = human(0.7, 0.0, 0.0, 0.0, 0.7, 0.0, HumanPolicyKind::Static);
    let w = world(robot_at(0.0, 0.0, 0.0, 4.0), vec![h]);
    let t = w.lookahead(Action::STOP);
    match t.outcome {
        Outcome::Danger { d_min } => assert!((d_min - 0.1).abs() < 1e-12),
        o => panic!("expected danger, got {o:?}"),
    }
    assert!((t.reward - (0.1 - 0.2) * 0.5 * 0.25).abs() < 1e-12);
    assert!((t.reward_vector.discomfort - (-(0.2 - 0.1) * 0.25)).abs() < 1e-12);
    assert!(!t.outcome.is_terminal());
}

#[test]
fn reaching_goal_ends_with_success_reward() {
    let w = world(robot_at(0.0, 3.85, 0.0, 4.0), vec![]);
    let t = w.lookahead(Action::Holonomic { vx: 0.0, vy: 0.5 });
    assert_eq!(t.outcome, Outcome::ReachGoal);
    assert_eq!(t.reward, 1.0);
    assert_eq!(t.reward_vector.goal, 1.0);
    assert!((t.reward_vector.progress - 0.125).abs() < 1e-12);
}

#[test]
fn lookahead_equals_apply_and_changes_nothing() {
    let mut env = test_case(EnvConfig::default(), 3);
    let w = env.world_mut();
    let before = format!("{:?}", w.humans());
    let plan = w.plan();
    let action = Action::Holonomic { vx: 0.2, vy: 0.7 };
    let looked = w.lookahead(action);
    assert_eq!(format!("{:?}", w.humans()), before);
    let applied = w.apply(&plan, action);
    assert_eq!(looked, applied);
    for (h, next) in w.humans().iter().zip(&plan.next_states) {
        assert_eq!(
            (h.state.px, h.state.py, h.state.vx, h.state.vy),
            (next.px, next.py, next.vx, next.vy)
        );
    }
}

#[test]
fn humans_avoid_each_other_with_orca_and_walk_to_their_goals() {
    let mut env = test_case(EnvConfig::default(), 0);
    let w = env.world_mut();
    for _ in 0..96 {
        w.step(Action::Holonomic { vx: 0.0, vy: 0.0 });
    }
    // With 24 s, every human of test case 0 reaches its goal at some point.
    assert!(
        w.human_goal_times().iter().all(|t| t.is_some()),
        "{:?}",
        w.human_goal_times()
    );
}

#[test]
fn visible_robot_is_avoided_by_humans() {
    // A human walking straight at a standing robot: invisible robot -> it walks into it;
    // visible robot -> ORCA steers around.
    let mk = |visible: bool| {
        let mut c = EnvConfig::default();
        c.robot.visible = visible;
        let h = human(0.0, 3.0, 0.0, 0.0, 0.0, -3.0, HumanPolicyKind::Orca);
        let mut w = World::new(
            params(&c),
            Arc::new(Obstacles::none()),
            robot_at(0.0, 0.0, 5.0, 5.0),
            vec![h],
        );
        (0..20)
            .map(|_| w.step(Action::STOP))
            .any(|t| matches!(t.outcome, Outcome::Collision { .. }))
    };
    assert!(mk(false));
    assert!(!mk(true));
}

#[test]
fn robot_collides_with_static_obstacles() {
    let c = EnvConfig {
        obstacles: vec![ObstacleConfig {
            vertices: vec![[-1.0, 0.5], [1.0, 0.5], [1.0, 1.0], [-1.0, 1.0]],
        }],
        ..Default::default()
    };
    c.validate().unwrap();
    let obstacles = Arc::new(c.obstacle_set().unwrap());
    // Start 0.8 m below the obstacle edge: the first step ends 0.5 m from it (free), the
    // second 0.25 m (< the robot radius 0.3: collision).
    let mut w = World::new(
        params(&c),
        obstacles,
        robot_at(0.0, -0.25, 0.0, 4.0),
        vec![],
    );
    let outcomes: Vec<Outcome> = (0..3)
        .map(|_| w.step(Action::Holonomic { vx: 0.0, vy: 1.0 }).outcome)
        .collect();
    assert_eq!(outcomes[0], Outcome::Nothing);
    assert_eq!(
        outcomes[1],
        Outcome::Collision {
            collider: Collider::Obstacle(0)
        }
    );
}

#[test]
fn unicycle_robot_turns_then_drives_along_its_heading() {
    let mut c = EnvConfig::default();
    c.robot.kinematics = Kinematics::Unicycle;
    let mut w = World::new(
        params(&c),
        Arc::new(Obstacles::none()),
        robot_at(0.0, 0.0, 0.0, 4.0),
        vec![],
    );
    let t = w.step(Action::Unicycle {
        v: 1.0,
        r: -std::f64::consts::FRAC_PI_2,
    });
    // Heading pi/2 - pi/2 = 0: moves along +x.
    assert!((t.robot_position.x - 0.25).abs() < 1e-12 && t.robot_position.y.abs() < 1e-12);
    assert!(w.robot().theta.abs() < 1e-12);
    // A holonomic command (almost straight behind, slightly left) becomes a bounded left turn.
    let t = w.step(Action::Holonomic { vx: -1.0, vy: 0.1 });
    assert!(
        (t.robot_theta - std::f64::consts::FRAC_PI_4).abs() < 1e-12,
        "{}",
        t.robot_theta
    );
}

#[test]
fn same_seed_gives_bit_identical_trajectories() {
    let run = || {
        let mut env = CrowdEnv::new(EnvConfig::default()).unwrap();
        let mut trace = Vec::new();
        for case in 0..50 {
            env.reset(ResetOptions {
                phase: Phase::Test,
                case: Some(case),
                multiagent: true,
            })
            .unwrap();
            let w = env.world_mut();
            for k in 0..30 {
                let a = (k as f64 * 0.37).sin();
                let t = w.step(Action::Holonomic {
                    vx: 0.3 * a,
                    vy: 0.8,
                });
                trace.push(t.reward.to_bits());
                trace.extend(
                    w.humans()
                        .iter()
                        .flat_map(|h| [h.state.px.to_bits(), h.state.vy.to_bits()]),
                );
                if t.outcome.is_terminal() {
                    break;
                }
            }
        }
        trace
    };
    assert_eq!(run(), run());
}

#[test]
fn case_counter_advances_and_wraps_at_the_phase_size() {
    let mut c = EnvConfig::default();
    c.env.val_size = 3;
    let mut env = CrowdEnv::new(c).unwrap();
    let cases: Vec<u64> = (0..7)
        .map(|_| {
            env.reset(ResetOptions {
                phase: Phase::Val,
                case: None,
                multiagent: true,
            })
            .unwrap()
            .case
        })
        .collect();
    assert_eq!(cases, [0, 1, 2, 0, 1, 2, 0]);
    let err = env
        .reset(ResetOptions {
            phase: Phase::Val,
            case: Some(3),
            multiagent: true,
        })
        .unwrap_err();
    assert!(err.to_string().contains("0..3"), "{err}");
}

#[test]
fn single_agent_policies_get_one_circle_crossing_human_in_training() {
    let mut c = EnvConfig::default();
    c.sim.train_val_sim = ScenarioKind::SquareCrossing;
    let mut env = CrowdEnv::new(c).unwrap();
    let id = env
        .reset(ResetOptions {
            phase: Phase::Train,
            case: None,
            multiagent: false,
        })
        .unwrap();
    assert_eq!(env.world().humans().len(), 1);
    assert_eq!((id.scenario, id.seed), (ScenarioKind::CircleCrossing, 2000));
    let id = env
        .reset(ResetOptions {
            phase: Phase::Test,
            case: None,
            multiagent: false,
        })
        .unwrap();
    assert_eq!((env.world().humans().len(), id.seed), (5, 1000));
}

#[test]
fn every_scenario_samples_valid_scenes_for_many_seeds() {
    for kind in [
        ScenarioKind::CircleCrossing,
        ScenarioKind::SquareCrossing,
        ScenarioKind::Mixed,
    ] {
        let mut c = EnvConfig::default();
        c.sim.test_sim = kind;
        c.sim.human_num = 10;
        c.env.test_size = 1000;
        c.env.randomize_attributes = kind == ScenarioKind::SquareCrossing;
        let mut env = CrowdEnv::new(c).unwrap();
        for case in 0..200 {
            env.reset(ResetOptions {
                phase: Phase::Test,
                case: Some(case),
                multiagent: true,
            })
            .unwrap();
            let humans = env.world().humans();
            assert!(!humans.is_empty() && humans.len() <= 10);
            for h in humans {
                assert!(h.state.position().is_finite() && h.state.goal().is_finite());
                assert!((0.3..=0.5).contains(&h.state.radius));
            }
        }
    }
}

#[test]
fn impossible_scene_fails_with_a_clear_error_instead_of_hanging() {
    let mut c = EnvConfig::default();
    c.sim.human_num = 200;
    c.sim.circle_radius = 1.0;
    c.env.max_sampling_attempts = 500;
    let mut env = CrowdEnv::new(c).unwrap();
    let err = env
        .reset(ResetOptions {
            phase: Phase::Test,
            case: Some(0),
            multiagent: true,
        })
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("too crowded") && err.contains("500 draws"),
        "{err}"
    );
}

#[test]
fn shipped_presets_all_load_and_validate() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            EnvConfig::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            count += 1;
        }
    }
    assert!(
        count >= 5,
        "found only {count} presets in {}",
        dir.display()
    );
    let crowdnav = EnvConfig::load(&dir.join("crowdnav.toml")).unwrap();
    assert_eq!(crowdnav, EnvConfig::default());
}

#[test]
fn every_invalid_value_names_its_field_and_range() {
    let cases: &[(&str, &str)] = &[
        ("[env]\ntime_step = 0.0", "env.time_step"),
        ("[env]\ntime_step = nan", "env.time_step"),
        ("[env]\ntime_limit = 1.0", "env.time_limit"),
        ("[env]\nval_size = 0", "env.val_size"),
        ("[env]\nval_size = 1001", "env.val_size"),
        ("[env]\ntest_size = 5000", "env.test_size"),
        (
            "[env]\nmax_sampling_attempts = 0",
            "env.max_sampling_attempts",
        ),
        ("[reward]\nsuccess_reward = inf", "reward.success_reward"),
        (
            "[reward]\ncollision_penalty = nan",
            "reward.collision_penalty",
        ),
        ("[reward]\ndiscomfort_dist = -0.1", "reward.discomfort_dist"),
        (
            "[reward]\ndiscomfort_penalty_factor = -1.0",
            "reward.discomfort_penalty_factor",
        ),
        ("[sim]\nsquare_width = 0.0", "sim.square_width"),
        ("[sim]\ncircle_radius = -4.0", "sim.circle_radius"),
        ("[sim]\nhuman_num = 100000", "sim.human_num"),
        ("[humans]\nradius = 0.0", "humans.radius"),
        ("[humans]\nv_pref = -1.0", "humans.v_pref"),
        ("[robot]\nradius = 0.0", "robot.radius"),
        ("[robot]\nv_pref = 0.0", "robot.v_pref"),
        ("[robot]\nmax_rotation = 4.0", "robot.max_rotation"),
        ("[orca]\nneighbor_dist = -1.0", "orca.neighbor_dist"),
        ("[orca]\nmax_neighbors = 5000", "orca.max_neighbors"),
        ("[orca]\ntime_horizon = 0.0", "orca.time_horizon"),
        ("[orca]\ntime_horizon_obst = -5.0", "orca.time_horizon_obst"),
        ("[orca]\nradius_margin = -0.01", "orca.radius_margin"),
        ("[orca]\nothers_max_speed = -1.0", "orca.others_max_speed"),
        (
            "[[obstacles]]\nvertices = [[0.0, 0.0], [1.0, 0.0]]",
            "obstacles[0].vertices",
        ),
        (
            "[[obstacles]]\nvertices = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]]",
            "obstacles[0].vertices",
        ),
        (
            "[[obstacles]]\nvertices = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]",
            "obstacles[0].vertices",
        ),
        ("[sim]\ntest_sim = \"spiral\"", "test_sim"),
        ("[humans]\npolicy = \"sfm\"", "policy"),
        ("[robot]\nkinematics = \"car\"", "kinematics"),
        ("[robot]\nvisibl = true", "visibl"),
        ("[sim]\nhuman_num = -3", "human_num"),
    ];
    for (text, field) in cases {
        let err = EnvConfig::from_toml_str(text).expect_err(text).to_string();
        assert!(
            err.contains(field),
            "error for {text:?} does not name {field}: {err}"
        );
        if err.contains("invalid config value") {
            assert!(err.contains("allowed"), "{err}");
        }
    }
}

fn arb_human() -> impl Strategy<Value = Human> {
    // Positions on a coarse grid so that coincident agents and agents exactly at their goal
    // occur often.
    let coord = prop_oneof![(-8i32..8).prop_map(|v| v as f64 * 0.5), -5.0f64..5.0];
    let vel = prop_oneof![Just(0.0), -2.0f64..2.0];
    let policy = prop_oneof![
        Just(HumanPolicyKind::Orca),
        Just(HumanPolicyKind::Linear),
        Just(HumanPolicyKind::Static)
    ];
    (
        coord.clone(),
        coord.clone(),
        vel.clone(),
        vel,
        prop::bool::ANY,
        coord.clone(),
        coord,
        0.05f64..0.6,
        0.0f64..2.0,
        policy,
    )
        .prop_map(
            |(px, py, vx, vy, at_goal, gx, gy, radius, v_pref, policy)| {
                let (gx, gy) = if at_goal { (px, py) } else { (gx, gy) };
                Human {
                    state: FullState {
                        px,
                        py,
                        vx,
                        vy,
                        radius,
                        gx,
                        gy,
                        v_pref,
                        theta: 0.0,
                    },
                    policy,
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_valid_worlds_never_panic_or_produce_nan(
        humans in prop::collection::vec(arb_human(), 0..50),
        robot_visible in prop::bool::ANY,
        unicycle in prop::bool::ANY,
        vx in -1.0f64..1.0, vy in -1.0f64..1.0,
    ) {
        let mut c = EnvConfig::default();
        c.robot.visible = robot_visible;
        if unicycle { c.robot.kinematics = Kinematics::Unicycle; }
        let mut w = World::new(params(&c), Arc::new(Obstacles::none()), robot_at(0.0, 0.0, 0.0, 0.0), humans);
        for _ in 0..10 {
            let t = w.step(Action::Holonomic { vx, vy });
            prop_assert!(t.reward.is_finite());
            prop_assert!(!t.d_min.is_nan());
            prop_assert!(t.robot_position.is_finite());
            for h in w.humans() {
                prop_assert!(h.state.position().is_finite() && h.state.velocity().is_finite(), "{:?}", h);
            }
        }
    }

    #[test]
    fn fifty_coincident_humans_stay_finite(px in -2.0f64..2.0, py in -2.0f64..2.0) {
        let humans = (0..50).map(|_| human(px, py, 0.0, 0.0, -px, -py, HumanPolicyKind::Orca)).collect();
        let mut w = world(robot_at(px, py, 1.0, 1.0), humans);
        for _ in 0..5 {
            let t = w.step(Action::STOP);
            prop_assert!(t.reward.is_finite());
            prop_assert!(w.humans().iter().all(|h| h.state.position().is_finite()));
        }
    }
}

#[test]
fn episode_log_round_trips_through_jsonl() {
    let mut env = test_case(EnvConfig::default(), 1);
    let case = env.case().unwrap();
    let mut log = socnav_sim::EpisodeLog::begin(case, "test", env.world());
    for _ in 0..5 {
        let a = Action::Holonomic { vx: 0.0, vy: 1.0 };
        let t = env.world_mut().step(a);
        log.record(a, &t, None, env.world());
    }
    let dir = std::env::temp_dir().join(format!("socnav-sim-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("episodes.jsonl");
    let mut f = std::fs::File::create(&path).unwrap();
    socnav_sim::write_jsonl_line(&mut f, &log).unwrap();
    drop(f);
    let back = socnav_sim::read_jsonl(&path).unwrap();
    assert_eq!(back, vec![log.clone()]);
    assert_eq!(log.frames.len(), log.steps.len() + 1);
    // A truncated file names the line.
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(
        &path,
        format!("{}\n{}", text.trim_end(), &text[..text.len() / 2]),
    )
    .unwrap();
    let err = socnav_sim::read_jsonl(&path).unwrap_err().to_string();
    assert!(err.contains(":2:"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn infeasible_training_cases_are_skipped_and_counted_but_benchmark_cases_fail_loudly() {
    // 20 humans on CrowdNav's radius-4 circle with a small draw budget: many scenes jam.
    let mut config = EnvConfig::default();
    config.sim.human_num = 20;
    config.env.max_sampling_attempts = 2000;
    let train = |c: &EnvConfig| -> (Vec<Result<u64, String>>, u64) {
        let mut env = CrowdEnv::new(c.clone()).unwrap();
        let cases = (0..30)
            .map(|_| {
                env.reset(ResetOptions {
                    phase: Phase::Train,
                    case: None,
                    multiagent: true,
                })
                .map(|id| id.case)
                .map_err(|e| e.to_string())
            })
            .collect();
        (cases, env.skipped_train_cases())
    };
    let (cases, skipped) = train(&config);
    let cases: Vec<u64> = cases.into_iter().map(Result::unwrap).collect();
    assert!(
        skipped > 0,
        "no case jammed; the test needs a tighter budget"
    );
    // Cases still come in order, the jammed ones missing: 30 scenes over 30 + skipped cases.
    assert!(cases.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(*cases.last().unwrap(), 29 + skipped);
    // A second environment skips exactly the same cases (the skips depend on seeds only).
    assert_eq!(
        train(&config)
            .0
            .into_iter()
            .map(Result::unwrap)
            .collect::<Vec<_>>(),
        cases
    );
    // Without the option the first jammed training case is an error naming the way out.
    config.env.skip_infeasible_train_cases = false;
    let err = train(&config).0.into_iter().find_map(Result::err).unwrap();
    assert!(err.contains("max_sampling_attempts"), "{err}");
    // A benchmark case is never skipped, whatever the option.
    config.env.skip_infeasible_train_cases = true;
    let mut env = CrowdEnv::new(config.clone()).unwrap();
    let jammed = (0..config.env.val_size as u64).find(|&c| {
        env.reset(ResetOptions {
            phase: Phase::Val,
            case: Some(c),
            multiagent: true,
        })
        .is_err()
    });
    assert!(jammed.is_some(), "some validation case jams at this budget");
}

/// Values that used to load and then silently broke a result (issue 23): each is refused
/// with its field and the allowed range.
#[test]
fn values_that_silently_broke_results_are_refused_naming_field_and_range() {
    let cases = [
        (
            "[orca]\nmax_neighbors = 0",
            "orca.max_neighbors",
            "1..=1000",
        ),
        (
            "[orca]\nneighbor_dist = 0.0",
            "orca.neighbor_dist",
            "(0, 1e4]",
        ),
        ("[humans]\nv_pref = 0.0", "humans.v_pref", "(0, 100]"),
        ("[humans]\nv_pref = 1e308", "humans.v_pref", "(0, 100]"),
        (
            "[reward]\ncollision_penalty = 1e308",
            "reward.collision_penalty",
            "[-1e6, 1e6]",
        ),
        (
            "[reward]\nsuccess_reward = -1e300",
            "reward.success_reward",
            "[-1e6, 1e6]",
        ),
        (
            "[reward]\ndiscomfort_penalty_factor = 1e9",
            "reward.discomfort_penalty_factor",
            "[0, 1e6]",
        ),
        (
            "[reward]\ndiscomfort_dist = 1e300",
            "reward.discomfort_dist",
            "[0, 1e4]",
        ),
        (
            "[sim]\ncircle_radius = 1e308",
            "sim.circle_radius",
            "(0, 1e4]",
        ),
        ("[sim]\nsquare_width = 1e5", "sim.square_width", "(0, 1e4]"),
        ("[humans]\nradius = 1e6", "humans.radius", "(0, 1e4]"),
        ("[robot]\nv_pref = 1e300", "robot.v_pref", "(0, 100]"),
        ("[robot]\nradius = -0.3", "robot.radius", "(0, 1e4]"),
        ("[env]\ntime_step = 1e300", "env.time_step", "(0, 10]"),
        (
            "[orca]\ntime_horizon = 1e300",
            "orca.time_horizon",
            "(0, 1e4]",
        ),
        (
            "[orca]\nradius_margin = 1e300",
            "orca.radius_margin",
            "[0, 1e4]",
        ),
        (
            "[orca]\nothers_max_speed = -1.0",
            "orca.others_max_speed",
            "[0, 100]",
        ),
        (
            "[[obstacles]]\nvertices = [[0.0, 0.0], [1e6, 0.0], [0.0, 1.0]]",
            "obstacles[0].vertices",
            "[-1e4, 1e4]",
        ),
    ];
    for (text, field, range) in cases {
        let err = EnvConfig::from_toml_str(text).expect_err(text).to_string();
        assert!(
            err.contains(field) && err.contains(range),
            "error for {text:?} does not name {field} and {range}: {err}"
        );
    }
    // A crowd that stands still needs no speed.
    EnvConfig::from_toml_str("[humans]\npolicy = \"static\"\nv_pref = 0.0").unwrap();
}

#[test]
fn a_config_file_over_one_mebibyte_is_refused_and_parser_messages_stay_short() {
    let dir = std::env::temp_dir().join(format!("socnav-sim-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let big = dir.join("big.toml");
    std::fs::write(&big, format!("[env]\nnote = \"{}\"\n", "x".repeat(2 << 20))).unwrap();
    let err = EnvConfig::load(&big).unwrap_err().to_string();
    assert!(err.contains("at most 1048576 bytes"), "{err}");
    // A long line quoted by the parser is cut.
    let text = format!("[env]\ntime_step = \"{}\"\n", "y".repeat(500_000));
    let err = EnvConfig::from_toml_str(&text).unwrap_err().to_string();
    assert!(
        err.len() < 2_000 && err.contains("more bytes"),
        "{} bytes",
        err.len()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Random bytes, and random values under real keys, never panic the loader and are
    /// answered within a bound; whatever loads is within the documented ranges.
    #[test]
    fn env_config_loader_survives_random_text_within_a_time_bound(
        bytes in prop::collection::vec(any::<u8>(), 0..400),
        section in prop::sample::select(vec!["env", "reward", "sim", "humans", "robot", "orca"]),
        key in prop::sample::select(vec![
            "time_step", "time_limit", "collision_penalty", "success_reward", "human_num",
            "circle_radius", "v_pref", "radius", "max_neighbors", "neighbor_dist",
            "time_horizon", "max_rotation", "discomfort_dist", "val_size",
        ]),
        value in prop_oneof![
            any::<f64>().prop_map(|v| format!("{v:?}")),
            any::<i64>().prop_map(|v| v.to_string()),
            Just("nan".to_string()),
            Just("inf".to_string()),
            Just("-inf".to_string()),
            Just("\"text\"".to_string()),
            Just("[1, 2]".to_string()),
            Just("{ a = 1 }".to_string()),
        ],
    ) {
        let start = std::time::Instant::now();
        let _ = EnvConfig::from_toml_str(&String::from_utf8_lossy(&bytes));
        if let Ok(c) = EnvConfig::from_toml_str(&format!("[{section}]\n{key} = {value}\n")) {
            prop_assert!(c.env.time_step > 0.0 && c.env.time_step <= 10.0);
            prop_assert!(c.reward.collision_penalty.abs() <= 1e6);
            prop_assert!(c.orca.max_neighbors >= 1);
            prop_assert!(c.sim.circle_radius <= 1e4);
        }
        prop_assert!(start.elapsed() < std::time::Duration::from_secs(1));
    }
}
