//! Criterion benches for the speed targets of issue 4: a 100-step, 5-human episode to an
//! animated GIF (target < 2 s on one core), and the learning curves of the committed SARL
//! run's `train.csv` (13 000 rows, target < 0.5 s), parse + draw + PNG encode.

use criterion::{Criterion, criterion_group, criterion_main};
use socnav_render::ReplayOptions;
use socnav_sim::{
    Action, CaseId, EpisodeLog, Outcome, Phase, PolicyInfo, RewardVector, ScenarioKind,
};
use socnav_sim::{AgentSpec, Frame, StepRecord};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

/// A 100-step episode: the robot crosses the arena, five humans walk on circles.
fn episode() -> EpisodeLog {
    let steps = 100;
    let spec = |start: [f64; 2], goal: [f64; 2]| AgentSpec {
        radius: 0.3,
        v_pref: 1.0,
        start,
        goal,
    };
    let human = |i: usize, k: usize| {
        let a = i as f64 * 1.2566 + k as f64 * 0.03;
        [
            4.0 * a.cos(),
            4.0 * a.sin(),
            -0.12 * a.sin(),
            0.12 * a.cos(),
        ]
    };
    EpisodeLog {
        case: CaseId {
            phase: Phase::Test,
            case: 0,
            seed: 1000,
            scenario: ScenarioKind::CircleCrossing,
        },
        policy: "sarl".into(),
        time_step: 0.25,
        discomfort_dist: 0.2,
        robot: spec([0.0, -4.0], [0.0, 4.0]),
        humans: (0..5)
            .map(|i| spec([human(i, 0)[0], human(i, 0)[1]], [0.0, 0.0]))
            .collect(),
        obstacles: Vec::new(),
        frames: (0..=steps)
            .map(|k| Frame {
                t: 0.25 * k as f64,
                robot: [0.0, -4.0 + 0.08 * k as f64, 0.0, 0.32, 1.57],
                humans: (0..5).map(|i| human(i, k)).collect(),
            })
            .collect(),
        steps: (0..steps)
            .map(|k| StepRecord {
                action: Action::Holonomic { vx: 0.0, vy: 0.32 },
                reward: 0.0,
                reward_vector: RewardVector::default(),
                outcome: if k + 1 == steps {
                    Outcome::ReachGoal
                } else {
                    Outcome::Nothing
                },
                d_min: Some(1.0),
                policy_info: Some(PolicyInfo {
                    attention: Some(vec![0.3, 0.1, 0.2, 0.25, 0.15]),
                    value: Some(0.4),
                    action_values: None,
                }),
            })
            .collect(),
        outcome: Outcome::ReachGoal,
        time: 25.0,
        human_goal_times: vec![None; 5],
    }
}

fn render(c: &mut Criterion) {
    let log = episode();
    let opts = ReplayOptions::default();
    let mut g = c.benchmark_group("render");
    g.sample_size(10).measurement_time(Duration::from_secs(4));
    g.bench_function("gif_100_steps_480px", |b| {
        b.iter(|| black_box(socnav_render::replay::gif_bytes(&log, &opts).unwrap()))
    });
    let csv = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/sarl-5/train.csv");
    g.bench_function("learning_curves_sarl_train_csv", |b| {
        b.iter(|| {
            let run = socnav_render::train_csv::read(&csv).unwrap();
            let canvas =
                socnav_render::curves::learning_curves(&[("sarl".into(), run)], 200).unwrap();
            black_box(canvas.png())
        })
    });
    g.finish();
}

criterion_group!(benches, render);
criterion_main!(benches);
