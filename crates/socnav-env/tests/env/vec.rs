//! VecEnv: thread-count independence, autoreset modes, seeds and buffer checks.

use socnav_env::{
    ActionBatch, AutoresetMode, CrowdNavEnv, CrowdNavOptions, Env, EnvError, GoalEnvOptions,
    GoalSeekingEnv, ObservationKind, VecBuffers, VecEnv, VecEnvOptions, world_seed,
};
use socnav_sim::{EnvConfig, Phase};

pub(crate) fn crowd(humans: u32) -> CrowdNavEnv {
    let mut config = EnvConfig::default();
    config.sim.human_num = humans;
    config.env.time_limit = 8.0; // short episodes: many autoresets
    let options = CrowdNavOptions {
        observation: ObservationKind::Flat,
        ..Default::default()
    };
    CrowdNavEnv::new(config, options).unwrap()
}

/// Every buffer of every step of a run of `steps` steps.
pub(crate) fn trajectory<E: Env>(
    env: E,
    n: usize,
    threads: usize,
    autoreset: AutoresetMode,
    steps: usize,
) -> Vec<VecBuffers> {
    let options = VecEnvOptions { threads, autoreset };
    let mut v = VecEnv::new(env, n, options).unwrap();
    assert_eq!(v.threads(), threads.min(n));
    let mut buf = VecBuffers::for_env(&v);
    v.reset(Some(17), &mut buf).unwrap();
    let mut out = vec![buf.clone()];
    for t in 0..steps {
        let actions: Vec<i64> = (0..n).map(|i| ((i * 13 + t * 7) % 15) as i64).collect();
        v.step(ActionBatch::Discrete(&actions), &mut buf).unwrap();
        out.push(buf.clone());
    }
    out
}

#[test]
fn vec_env_trajectories_are_identical_for_one_and_two_threads() {
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
        let one = trajectory(crowd(5), 5, 1, mode, 60);
        let two = trajectory(crowd(5), 5, 2, mode, 60);
        assert_eq!(one, two, "{mode:?}");
        assert!(
            one.iter()
                .any(|b| b.terminated.iter().chain(&b.truncated).any(|d| *d))
        );
        let four = trajectory(crowd(5), 5, 4, mode, 20);
        assert_eq!(&one[..21], &four[..]);
    }
    let goal = || {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../maps/cluttered.toml");
        GoalSeekingEnv::from_map_file(path.as_ref(), GoalEnvOptions::default()).unwrap()
    };
    let one = trajectory(goal(), 3, 1, AutoresetMode::NextStep, 80);
    assert_eq!(one, trajectory(goal(), 3, 2, AutoresetMode::NextStep, 80));
}

#[test]
fn vec_env_trajectories_are_identical_for_one_three_and_four_threads_with_uneven_lanes() {
    // 7 and 10 worlds split unevenly over 3 and 4 lanes (sizes 2/2/3, 1/2/2/2, 3/3/4,
    // 2/3/2/3).
    for mode in [AutoresetMode::NextStep, AutoresetMode::SameStep] {
        for n in [7, 10] {
            let one = trajectory(crowd(5), n, 1, mode, 50);
            assert!(
                one.iter()
                    .any(|b| b.terminated.iter().chain(&b.truncated).any(|d| *d)),
                "episodes end and autoreset"
            );
            for threads in [3, 4] {
                let many = trajectory(crowd(5), n, threads, mode, 50);
                assert_eq!(one, many, "{mode:?}, {n} worlds, {threads} threads");
            }
        }
    }
}

#[test]
fn vec_env_world_i_replays_a_single_env_seeded_with_world_seed_i() {
    let n = 3;
    let run = trajectory(crowd(5), n, 2, AutoresetMode::NextStep, 40);
    let w = crowd(5).obs_len();
    for i in 0..n {
        let mut e = crowd(5);
        let (obs, _) = e.reset_seeded(Some(world_seed(17, i))).unwrap();
        assert_eq!(&run[0].observations[i * w..(i + 1) * w], &obs[..]);
        let mut pending = false;
        for t in 0..40 {
            let b = &run[t + 1];
            let obs = if pending {
                pending = false;
                let (obs, _) = e.reset_seeded(None).unwrap();
                assert_eq!(
                    (b.rewards[i], b.terminated[i], b.truncated[i]),
                    (0.0, false, false)
                );
                obs
            } else {
                let a = (i * 13 + t * 7) % 15;
                let (obs, s) = e.step(socnav_env::EnvAction::Discrete(a)).unwrap();
                assert_eq!(b.rewards[i], s.reward);
                assert_eq!(
                    (b.terminated[i], b.truncated[i]),
                    (s.terminated, s.truncated)
                );
                pending = s.done();
                obs
            };
            assert_eq!(
                &b.observations[i * w..(i + 1) * w],
                &obs[..],
                "world {i} step {t}"
            );
        }
    }
}

#[test]
fn same_step_autoreset_keeps_the_final_observation_and_info() {
    let next = trajectory(crowd(5), 4, 1, AutoresetMode::NextStep, 60);
    let same = trajectory(crowd(5), 4, 1, AutoresetMode::SameStep, 60);
    let w = crowd(5).obs_len();
    // Up to the first episode end, both modes agree; at it, same-step's final observation
    // is next-step's observation, and same-step already shows the new episode.
    let (t, i) = (1..next.len())
        .find_map(|t| {
            (0..4)
                .find(|&i| next[t].terminated[i] || next[t].truncated[i])
                .map(|i| (t, i))
        })
        .expect("an episode ends within 60 steps");
    assert!(same[t].has_final[i]);
    assert_eq!(
        &same[t].final_observations[i * w..(i + 1) * w],
        &next[t].observations[i * w..(i + 1) * w]
    );
    assert_eq!(same[t].rewards[i], next[t].rewards[i]);
    // Next-step's reset observation (one step later) is same-step's at the end step.
    assert_eq!(
        &same[t].observations[i * w..(i + 1) * w],
        &next[t + 1].observations[i * w..(i + 1) * w]
    );
    assert!(!next[t + 1].terminated[i] && !next[t + 1].truncated[i]);
    let mut v = VecEnv::new(
        crowd(5),
        2,
        VecEnvOptions {
            threads: 1,
            autoreset: AutoresetMode::SameStep,
        },
    )
    .unwrap();
    let mut buf = VecBuffers::for_env(&v);
    v.reset(Some(17), &mut buf).unwrap();
    for _ in 0..t {
        let actions: Vec<i64> = vec![0; 2];
        v.step(ActionBatch::Discrete(&actions), &mut buf).unwrap();
    }
    assert_eq!(v.final_infos().len(), 2);
}

#[test]
fn vec_env_refuses_bad_batches_before_any_world_moves_and_names_bad_options() {
    let mut v = VecEnv::new(crowd(5), 2, VecEnvOptions::default()).unwrap();
    let mut buf = VecBuffers::for_env(&v);
    v.reset(Some(1), &mut buf).unwrap();
    let before = buf.clone();
    assert!(matches!(
        v.step(ActionBatch::Discrete(&[0, 81]), &mut buf),
        Err(EnvError::ActionOutOfRange { index: 81, .. })
    ));
    assert!(v.step(ActionBatch::Discrete(&[0]), &mut buf).is_err());
    assert!(
        v.step(ActionBatch::Continuous(&[0.0; 4]), &mut buf)
            .is_err()
    );
    assert_eq!(buf, before);
    assert_eq!(v.env(0).world().steps(), 0);
    let mut short = VecBuffers::for_env(&v);
    short.rewards.pop();
    assert!(matches!(
        v.step(ActionBatch::Discrete(&[0, 0]), &mut short),
        Err(EnvError::BufferSize {
            what: "rewards",
            ..
        })
    ));
    for (n, threads, field) in [(0, 1, "num_envs"), (2, 257, "threads")] {
        let options = VecEnvOptions {
            threads,
            ..Default::default()
        };
        match VecEnv::new(crowd(5), n, options) {
            Err(EnvError::InvalidOption { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    assert_eq!(v.reward_dim(), 5);
    assert_eq!(v.options().autoreset, AutoresetMode::NextStep);
    assert_eq!(v.env(0).options().phase, Phase::Train);
}

#[test]
fn world_seeds_are_distinct_and_do_not_overflow() {
    let seeds: std::collections::BTreeSet<u64> =
        (0..1000).map(|i| world_seed(u64::MAX, i)).collect();
    assert_eq!(seeds.len(), 1000);
    assert_ne!(world_seed(0, 0), world_seed(1, 0));
}
