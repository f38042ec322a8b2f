//! Criterion benches of the simulator: one crowd plan (all humans' ORCA), one full step,
//! and a 81-action look-ahead, at 5 / 10 / 20 humans on CrowdNav test cases.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use socnav_sim::{Action, CrowdEnv, EnvConfig, Phase, ResetOptions};
use std::hint::black_box;

fn env_with(humans: u32) -> CrowdEnv {
    let mut config = EnvConfig::default();
    config.sim.human_num = humans;
    let mut env = CrowdEnv::new(config).unwrap();
    env.reset(ResetOptions {
        phase: Phase::Test,
        case: Some(0),
        multiagent: true,
    })
    .expect("test case 0 samples");
    // Walk a few steps so humans have velocities and neighbours.
    for _ in 0..8 {
        env.world_mut().step(Action::STOP);
    }
    env
}

fn actions() -> Vec<Action> {
    let mut a = vec![Action::STOP];
    for k in 0..16 {
        let th = k as f64 * std::f64::consts::PI / 8.0;
        for s in [0.13, 0.29, 0.48, 0.71, 1.0] {
            a.push(Action::Holonomic {
                vx: s * th.cos(),
                vy: s * th.sin(),
            });
        }
    }
    a
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("env");
    for humans in [5u32, 10, 20] {
        let env = env_with(humans);
        g.bench_with_input(BenchmarkId::new("plan", humans), &env, |b, env| {
            let mut world = env.world().clone();
            let mut plan = socnav_sim::HumanPlan::default();
            b.iter(|| {
                world.plan_into(&mut plan);
                black_box(&plan);
            })
        });
        g.bench_with_input(BenchmarkId::new("step", humans), &env, |b, env| {
            b.iter_batched_ref(
                || env.world().clone(),
                |w| black_box(w.step(Action::Holonomic { vx: 0.0, vy: 0.5 })),
                criterion::BatchSize::SmallInput,
            )
        });
        let acts = actions();
        g.bench_with_input(BenchmarkId::new("lookahead_81", humans), &env, |b, env| {
            let w = env.world();
            b.iter(|| {
                for a in &acts {
                    black_box(w.lookahead(*a));
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
