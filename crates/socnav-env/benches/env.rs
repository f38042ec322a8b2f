//! Criterion benches of the environments, side by side with the simulator's own step
//! (`socnav-sim/benches/env_step.rs`, repeated here so both run on the same machine
//! state): one `CrowdNavEnv` step (Dict and Rotated observations), the 81-action
//! look-ahead batch, and a `VecEnv` of 16, 64 and 256 worlds on 1 and 2 threads beside a
//! plain loop over as many single envs, at 5 / 10 / 20 humans on CrowdNav test case 0 (the
//! vector env's worlds run whole episodes with resets, so compare them with the loop, not
//! with the single step). The vector groups report env steps per second (one element per
//! world per step).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use socnav_env::{
    ActionBatch, CrowdNavEnv, CrowdNavOptions, Env, EnvAction, ObservationKind, ResetRequest,
    VecBuffers, VecEnv, VecEnvOptions,
};
use socnav_sim::{Action, CrowdEnv, EnvConfig, Phase, ResetOptions};
use std::hint::black_box;

fn config(humans: u32) -> EnvConfig {
    let mut c = EnvConfig::default();
    c.sim.human_num = humans;
    c
}

/// The simulator bench's state: test case 0 after 8 standing steps.
fn sim_with(humans: u32) -> CrowdEnv {
    let mut env = CrowdEnv::new(config(humans)).unwrap();
    env.reset(ResetOptions {
        phase: Phase::Test,
        case: Some(0),
        multiagent: true,
    })
    .unwrap();
    for _ in 0..8 {
        env.world_mut().step(Action::STOP);
    }
    env
}

/// The same state through the environment (action 0 is CrowdNav's stop).
fn env_with(humans: u32, observation: ObservationKind) -> CrowdNavEnv {
    let options = CrowdNavOptions {
        observation,
        phase: Phase::Test,
        ..Default::default()
    };
    let mut env = CrowdNavEnv::new(config(humans), options).unwrap();
    let mut obs = vec![0.0; env.obs_len()];
    env.reset_into(ResetRequest::case(Phase::Test, 0), &mut obs)
        .unwrap();
    for _ in 0..8 {
        env.step_into(EnvAction::Discrete(0), &mut obs).unwrap();
    }
    env
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("crowdnav");
    for humans in [5u32, 10, 20] {
        let sim = sim_with(humans);
        g.bench_with_input(BenchmarkId::new("sim_step", humans), &sim, |b, sim| {
            b.iter_batched_ref(
                || sim.world().clone(),
                |w| black_box(w.step(Action::Holonomic { vx: 0.0, vy: 0.5 })),
                criterion::BatchSize::SmallInput,
            )
        });
        for kind in [ObservationKind::Dict, ObservationKind::Rotated] {
            let env = env_with(humans, kind);
            // Index 23: heading pi/2 at 0.48 m/s, the set's closest to the sim's (0, 0.5).
            let name = format!("env_step_{}", kind.name());
            g.bench_with_input(BenchmarkId::new(name, humans), &env, |b, env| {
                let mut obs = vec![0.0; env.obs_len()];
                b.iter_batched_ref(
                    || env.clone(),
                    |e| black_box(e.step_into(EnvAction::Discrete(23), &mut obs).unwrap()),
                    criterion::BatchSize::SmallInput,
                )
            });
        }
        let env = env_with(humans, ObservationKind::Rotated);
        g.bench_with_input(
            BenchmarkId::new("env_lookahead_81", humans),
            &env,
            |b, env| {
                let mut obs = vec![0.0; env.lookahead_len() * env.obs_len()];
                let mut steps = Vec::new();
                b.iter_batched_ref(
                    || env.clone(),
                    |e| {
                        e.lookahead_into(&mut obs, &mut steps).unwrap();
                        black_box(&obs);
                    },
                    criterion::BatchSize::SmallInput,
                )
            },
        );
    }
    g.finish();

    for n in [16usize, 64, 256] {
        vec_env_group(c, n);
    }
}

/// Group `vec_env_{n}`: `n` worlds on 1 and 2 threads at 5 / 10 / 20 humans, in env steps
/// per second (throughput `n` elements per iteration), beside a plain loop over `n` single
/// envs.
fn vec_env_group(c: &mut Criterion, n: usize) {
    let mut g = c.benchmark_group(format!("vec_env_{n}"));
    g.throughput(Throughput::Elements(n as u64));
    for humans in [5u32, 10, 20] {
        // The baseline: n single envs stepped in a loop, reset by hand as next-step does.
        let options = CrowdNavOptions {
            phase: Phase::Test,
            ..Default::default()
        };
        let one = CrowdNavEnv::new(config(humans), options).unwrap();
        let mut envs: Vec<_> = (0..n)
            .map(|i| {
                let mut e = one.clone();
                e.reset_seeded(Some(socnav_env::world_seed(0, i))).unwrap();
                e
            })
            .collect();
        let mut obs = vec![0.0; one.obs_len()];
        g.bench_function(BenchmarkId::new("loop_of_single_envs", humans), |b| {
            b.iter(|| {
                for (i, e) in envs.iter_mut().enumerate() {
                    if e.is_running() {
                        let a = EnvAction::Discrete(1 + (i * 5) % 80);
                        black_box(e.step_into(a, &mut obs).unwrap());
                    } else {
                        e.reset_seeded_into(None, &mut obs).unwrap();
                    }
                }
            })
        });
        for threads in [1usize, 2] {
            let options = CrowdNavOptions {
                phase: Phase::Test,
                ..Default::default()
            };
            let env = CrowdNavEnv::new(config(humans), options).unwrap();
            let vec_options = VecEnvOptions {
                threads,
                ..Default::default()
            };
            let mut v = VecEnv::new(env, n, vec_options).unwrap();
            let mut buf = VecBuffers::for_env(&v);
            v.reset(Some(0), &mut buf).unwrap();
            let actions: Vec<i64> = (0..n as i64).map(|i| 1 + (i * 5) % 80).collect();
            let id = BenchmarkId::new(format!("step_{threads}_threads"), humans);
            g.bench_function(id, |b| {
                b.iter(|| {
                    v.step(ActionBatch::Discrete(&actions), &mut buf).unwrap();
                    black_box(&buf.rewards);
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
