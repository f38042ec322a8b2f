//! GoalSeekingEnv: the goal controllers' features, reward and flags on the shipped maps.

use socnav_env::{ActionKind, Env, EnvAction, EnvError, GoalEnvOptions, GoalSeekingEnv, Space};
use socnav_goal::{GoalMap, GoalOutcome, GoalWorld, RewardParams, SensorLayout};
use std::path::PathBuf;
use std::sync::Arc;

fn map_path(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../maps")).join(name)
}

fn open_env(options: GoalEnvOptions) -> GoalSeekingEnv {
    GoalSeekingEnv::from_map_file(&map_path("open.toml"), options).unwrap()
}

#[test]
fn goal_env_observation_is_the_controllers_features_and_reward_is_the_paper_frame_reward() {
    let mut e = open_env(GoalEnvOptions::default());
    assert_eq!(e.action_space(), &Space::Discrete { n: 15 });
    assert_eq!(e.observation_space().flat_len(), 4 + 2 * 3);
    let map = Arc::new(GoalMap::load(&map_path("open.toml")).unwrap());
    let (obs, info) = e.reset(Some(7)).unwrap();
    assert_eq!(info.episode, 7);
    // The same episode driven directly through socnav-goal.
    let layout = SensorLayout::front3();
    let scale = socnav_goal::distance_scale(&map);
    let mut world = GoalWorld::new(map, 7);
    let mut before = world.observe(&layout);
    assert_eq!(obs, before.features(scale, layout.range));
    let reward = RewardParams::default();
    let mut buf = vec![0.0; e.obs_len()];
    for t in 0.. {
        let a = (t * 4 + 7) % 15;
        let step = e.step_into(EnvAction::Discrete(a), &mut buf).unwrap();
        assert!(e.observation_space().contains(&buf));
        let info = world.step(e.commands()[a]);
        let after = world.observe(&layout);
        assert_eq!(buf, after.features(scale, layout.range));
        assert_eq!(
            step.reward,
            reward.frame(&before, &after, info.outcome, layout.range)
        );
        assert_eq!(step.info.outcome, info.outcome);
        assert_eq!(
            step.terminated,
            matches!(info.outcome, GoalOutcome::Reached | GoalOutcome::Collision)
        );
        assert_eq!(step.truncated, info.outcome == GoalOutcome::Timeout);
        before = after;
        if step.done() {
            assert!(matches!(
                e.step_into(EnvAction::Discrete(0), &mut buf),
                Err(EnvError::NeedsReset)
            ));
            break;
        }
    }
}

#[test]
fn goal_env_unseeded_resets_continue_from_the_last_seed_and_repeat_exactly() {
    let mut e = open_env(GoalEnvOptions::default());
    assert_eq!(e.reset(None).unwrap().1.episode, 0);
    let (a, _) = e.reset(Some(100)).unwrap();
    assert_eq!(e.reset(None).unwrap().1.episode, 101);
    assert_eq!(e.reset(Some(100)).unwrap().0, a);
    assert_eq!(e.reset(Some(u64::MAX)).unwrap().1.episode, u64::MAX);
    assert_eq!(e.reset(None).unwrap().1.episode, 0);
}

#[test]
fn goal_env_continuous_actions_are_clamped_to_the_maps_drive_limits() {
    let options = GoalEnvOptions {
        action: ActionKind::Continuous,
        ..Default::default()
    };
    let mut e = open_env(options);
    e.reset(Some(3)).unwrap();
    let (_, s) = e.step(EnvAction::Continuous([9.0, -9.0])).unwrap();
    assert_eq!((s.info.command.v, s.info.command.omega), (1.0, -2.0));
    assert!(e.step(EnvAction::Continuous([f64::NAN, 0.0])).is_err());
    assert!(e.step(EnvAction::Discrete(0)).is_err());
}

#[test]
fn goal_env_bad_options_name_their_field() {
    let bad = [
        (
            GoalEnvOptions {
                v_actions: vec![],
                ..Default::default()
            },
            "v_actions x omega_actions",
        ),
        (
            GoalEnvOptions {
                distance_scale: Some(0.0),
                ..Default::default()
            },
            "distance_scale",
        ),
        (
            GoalEnvOptions {
                layout: SensorLayout {
                    range: -1.0,
                    ..SensorLayout::front3()
                },
                ..Default::default()
            },
            "layout",
        ),
        (
            GoalEnvOptions {
                reward: RewardParams {
                    beta: 0.0,
                    ..Default::default()
                },
                ..Default::default()
            },
            "reward",
        ),
    ];
    for (options, field) in bad {
        let map = Arc::new(GoalMap::load(&map_path("open.toml")).unwrap());
        match GoalSeekingEnv::new(map, options) {
            Err(EnvError::InvalidOption { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
}
