//! Criterion benches: SARL action selection (81 look-aheads as one batch) at 5 / 10 / 20
//! humans, and one training batch (B = 100, 5 humans) per network.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use socnav_learn::Learner;
use socnav_learn::{CrowdNavReward, NetKind, ValueNetwork, ValuePolicy};
use socnav_learn::{ReplayMemory, Sample};
use socnav_nn::SplitMix64;
use socnav_sim::{CrowdEnv, EnvConfig, Kinematics, Phase, ResetOptions};
use std::hint::black_box;
use std::sync::Arc;

fn act(c: &mut Criterion) {
    let mut g = c.benchmark_group("act");
    let net = Arc::new(ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 0));
    for humans in [5u32, 10, 20] {
        let mut config = EnvConfig::default();
        config.sim.human_num = humans;
        let mut env = CrowdEnv::new(config).expect("valid config");
        env.reset(ResetOptions {
            phase: Phase::Test,
            case: Some(0),
            multiagent: true,
        })
        .expect("case 0");
        let world = env.world_mut();
        let plan = world.plan();
        let mut policy = ValuePolicy::new(
            net.clone(),
            Arc::new(CrowdNavReward),
            0.9,
            Kinematics::Holonomic,
            0.785,
        );
        g.bench_with_input(BenchmarkId::new("sarl", humans), &humans, |b, _| {
            b.iter(|| black_box(policy.greedy(world, &plan.next_states)))
        });
    }
    g.finish();
}

fn train_batch(c: &mut Criterion) {
    let mut g = c.benchmark_group("train_batch_b100_h5");
    for kind in [NetKind::Sarl, NetKind::Cadrl, NetKind::LstmRl] {
        let net = ValueNetwork::new(kind, Kinematics::Holonomic, 0);
        let width = net.encoding().row_width();
        let mut memory = ReplayMemory::new(1000, width);
        let mut rng = SplitMix64::new(1);
        let humans = if kind == NetKind::Cadrl { 1 } else { 5 };
        for _ in 0..1000 {
            let rows = (0..humans * width).map(|_| rng.next_f64() as f32).collect();
            memory.push(Sample {
                rows,
                humans,
                value: rng.next_f64() as f32,
            });
        }
        let mut learner = Learner::new(net, memory, 0.001, 0.9, 1, 0);
        g.bench_function(kind.name(), |b| {
            b.iter(|| black_box(learner.optimize_batches(1, 100)))
        });
    }
    g.finish();
}

criterion_group!(benches, act, train_batch);
criterion_main!(benches);
