//! Integration tests of learned navigation: network gradients and shapes, model files,
//! deterministic and resumable training, and a smoke training that learns.

use socnav_learn::checkpoint::{
    TrainedWith, TrainingReward, load_model, load_saved_model, save_model,
};
use socnav_learn::{
    NetKind, StateBatch, TrainConfig, TrainObserver, TrainRow, TrainRun, ValueNetwork,
};
use socnav_nn::{SplitMix64, Tape};
use socnav_sim::{EnvConfig, Kinematics};
use std::path::PathBuf;
use std::sync::Arc;

#[path = "learn/predictor.rs"]
mod predictor;

const KINDS: [NetKind; 4] = [
    NetKind::Cadrl,
    NetKind::LstmRl,
    NetKind::Sarl,
    NetKind::LmSarl,
];

fn random_batch(net: &ValueNetwork, sizes: &[usize], seed: u64) -> StateBatch {
    let mut rng = SplitMix64::new(seed);
    let width = net.encoding().row_width();
    let rows: usize = sizes.iter().sum();
    let data = (0..rows * width)
        .map(|_| rng.next_f64() as f32 * 2.0 - 1.0)
        .collect();
    StateBatch::new(data, width, sizes)
}

fn loss_and_grads(
    net: &ValueNetwork,
    batch: &StateBatch,
    target: &[f32],
) -> (f32, socnav_nn::Grads) {
    let mut tape = Tape::new(&net.params);
    let out = net.forward(&mut tape, batch);
    let loss = tape.mse(out.value, target.to_vec());
    let mut g = net.params.zeros_like();
    tape.backward(loss, &mut g);
    (tape.value(loss).data[0], g)
}

#[test]
fn every_network_backward_matches_finite_differences() {
    for kind in KINDS {
        let mut net = ValueNetwork::new(kind, Kinematics::Holonomic, 7);
        // Uneven crowds exercise the group operations and the LSTM's front padding.
        let sizes: &[usize] = if kind == NetKind::Cadrl {
            &[1, 1, 2, 1]
        } else {
            &[1, 3, 2, 5]
        };
        let batch = random_batch(&net, sizes, 11);
        let target = vec![0.3, -0.1, 0.6, 0.2];
        let (_, grads) = loss_and_grads(&net, &batch, &target);
        let mut rng = SplitMix64::new(5);
        let mut checked = 0;
        for id in net.params.ids().collect::<Vec<_>>() {
            let n = net.params.get(id).len();
            for _ in 0..6 {
                let k = rng.below(n as u64) as usize;
                let analytic = grads.get(id).data[k] as f64;
                let orig = net.params.get(id).data[k];
                let mut best = f64::INFINITY;
                // Several step sizes: a ReLU kink within eps of a pre-activation spoils a
                // difference, and random batches put some pre-activations near 0.
                for eps in [1e-2f32, 1e-3, 3e-4, 1e-4] {
                    net.params.get_mut(id).data[k] = orig + eps;
                    let lp = loss_and_grads(&net, &batch, &target).0 as f64;
                    net.params.get_mut(id).data[k] = orig - eps;
                    let lm = loss_and_grads(&net, &batch, &target).0 as f64;
                    net.params.get_mut(id).data[k] = orig;
                    let numeric = (lp - lm) / (2.0 * eps as f64);
                    best = best.min(
                        (numeric - analytic).abs() / (numeric.abs() + analytic.abs()).max(1e-3),
                    );
                }
                assert!(
                    best < 0.05,
                    "{} {}[{k}]: analytic {analytic}, rel. error {best}",
                    kind.name(),
                    net.params.name(id)
                );
                checked += 1;
            }
        }
        assert!(checked > 20, "{}", kind.name());
    }
}

#[test]
fn networks_accept_crowds_of_1_to_50_humans() {
    for kind in KINDS {
        let net = ValueNetwork::new(kind, Kinematics::Holonomic, 1);
        for n in [1usize, 2, 5, 13, 50] {
            let batch = random_batch(&net, &[n, n, n], n as u64);
            let (values, attention) = net.values(&batch);
            assert_eq!(values.len(), 3, "{} with {n} humans", kind.name());
            assert!(values.iter().all(|v| v.is_finite()));
            if let Some(a) = attention {
                assert_eq!(a.len(), 3 * n);
                let sum: f32 = a[..n].iter().sum();
                assert!(
                    (sum - 1.0).abs() < 1e-5,
                    "attention weights of one sample sum to {sum}"
                );
            }
        }
    }
}

const HOLONOMIC_CROWDNAV: TrainedWith = TrainedWith {
    kinematics: Kinematics::Holonomic,
    gamma: 0.9,
    reward: TrainingReward::Crowdnav,
    reward_model: None,
};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("socnav-learn-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn model_files_round_trip_bit_exactly_and_reject_mismatches() {
    let dir = temp_dir("model");
    std::fs::create_dir_all(&dir).unwrap();
    for kind in KINDS {
        let net = ValueNetwork::new(kind, Kinematics::Holonomic, 3);
        let path = dir.join(format!("{}.safetensors", kind.name()));
        save_model(&path, &net, &HOLONOMIC_CROWDNAV).unwrap();
        let back = load_model(&path, Some(kind)).unwrap();
        assert_eq!(back.params, net.params);
    }
    let err = load_model(&dir.join("sarl.safetensors"), Some(NetKind::Cadrl))
        .unwrap_err()
        .to_string();
    assert!(err.contains("sarl") && err.contains("cadrl"), "{err}");
    let bytes = std::fs::read(dir.join("sarl.safetensors")).unwrap();
    std::fs::write(dir.join("broken.safetensors"), &bytes[..bytes.len() - 100]).unwrap();
    let err = load_model(&dir.join("broken.safetensors"), None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("broken.safetensors"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn model_files_keep_their_training_gamma_and_reward_and_refuse_an_invalid_gamma() {
    let dir = temp_dir("gamma");
    std::fs::create_dir_all(&dir).unwrap();
    let net = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 4);
    let path = dir.join("m.safetensors");
    let trained = TrainedWith {
        gamma: 0.95,
        reward: TrainingReward::Weighted {
            weights: "collision=1,goal=2".into(),
        },
        ..HOLONOMIC_CROWDNAV
    };
    save_model(&path, &net, &trained).unwrap();
    let saved = load_saved_model(&path, None).unwrap();
    assert_eq!(saved.gamma, Some(0.95));
    assert_eq!(saved.reward, Some(trained.reward));
    // A file written before the schema and before gamma and the reward were recorded
    // (`policy` and a JSON-quoted kinematics only) loads with `None`, and a committed
    // model of that age still loads.
    let mut f = socnav_nn::TensorFile::load(&path).unwrap();
    f.metadata.clear();
    f.metadata.insert("policy".into(), "sarl".into());
    f.metadata
        .insert("kinematics".into(), "\"holonomic\"".into());
    f.save(&path).unwrap();
    let saved = load_saved_model(&path, None).unwrap();
    assert_eq!((saved.gamma, saved.reward), (None, None));
    // The committed models are in the schema (rewritten from that age, tensors untouched).
    let shipped = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/sarl.safetensors");
    let saved = load_saved_model(&shipped, Some(NetKind::Sarl)).unwrap();
    assert_eq!(
        (saved.gamma, saved.reward),
        (Some(0.9), Some(TrainingReward::Crowdnav))
    );
    for bad in ["1.5", "0", "NaN", "x"] {
        f.metadata.insert("gamma".into(), bad.into());
        f.save(&path).unwrap();
        let err = load_saved_model(&path, None).unwrap_err().to_string();
        assert!(
            err.contains("gamma") && err.contains("(0, 1]"),
            "{bad}: {err}"
        );
    }
    // A predictor-trained model keeps its reward model's fingerprint; a malformed one is
    // refused.
    let sarl_f = TrainedWith {
        reward: TrainingReward::Predictor,
        reward_model: Some("0123456789abcdef".into()),
        ..HOLONOMIC_CROWDNAV
    };
    save_model(&path, &net, &sarl_f).unwrap();
    let saved = load_saved_model(&path, None).unwrap();
    assert_eq!(saved.reward_model.as_deref(), Some("0123456789abcdef"));
    let mut f = socnav_nn::TensorFile::load(&path).unwrap();
    f.metadata
        .insert("reward_model".into(), "not-a-hash".into());
    f.save(&path).unwrap();
    let err = load_saved_model(&path, None).unwrap_err().to_string();
    assert!(err.contains("16 hex digits"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A tiny schedule: a few seconds.
fn tiny(policy: NetKind) -> TrainConfig {
    let mut c = TrainConfig::quick();
    c.policy = policy;
    c.imitation.episodes = 20;
    c.imitation.epochs = 2;
    c.rl.episodes = 12;
    c.rl.batches_per_episode = 4;
    c.rl.evaluation_interval = 6;
    c.rl.checkpoint_interval = 4;
    c.rl.target_update_interval = 3;
    c.test_episodes = 0;
    c
}

/// CrowdNav's environment with 3 validation cases: an untrained robot stands still until
/// the time limit, so each validation of a tiny run plays 3 x 100 steps.
fn small_env() -> EnvConfig {
    let mut e = EnvConfig::default();
    e.env.val_size = 3;
    e
}

fn run(
    dir: &std::path::Path,
    config: TrainConfig,
    resume: bool,
    observer: &mut dyn TrainObserver,
) -> ValueNetwork {
    let run = TrainRun {
        dir: dir.to_path_buf(),
        config,
        env: small_env(),
    };
    run.run(resume, observer).unwrap().net
}

#[test]
fn two_trainings_with_the_same_seed_give_identical_weights() {
    for kind in [NetKind::Sarl, NetKind::LstmRl] {
        let (a, b) = (temp_dir("det-a"), temp_dir("det-b"));
        let wa = run(&a, tiny(kind), false, &mut socnav_learn::Silent);
        let wb = run(&b, tiny(kind), false, &mut socnav_learn::Silent);
        assert_eq!(wa.params, wb.params, "{}", kind.name());
        assert!(std::fs::read(a.join("train.csv")).unwrap().len() > 100);
        let mut other = tiny(kind);
        other.seed = 1;
        let c = temp_dir("det-c");
        let wc = run(&c, other, false, &mut socnav_learn::Silent);
        assert_ne!(wa.params, wc.params);
        for d in [a, b, c] {
            std::fs::remove_dir_all(d).ok();
        }
    }
}

/// Simulates a crash: panics when RL episode `at` is logged.
struct Crash {
    at: usize,
}

impl TrainObserver for Crash {
    fn row(&mut self, row: &TrainRow) {
        if row.stage == socnav_learn::RowStage::Rl && row.episode == self.at {
            panic!("simulated kill at episode {}", self.at);
        }
    }
}

#[test]
fn resuming_a_killed_run_ends_with_the_same_weights_as_an_uninterrupted_one() {
    let whole = temp_dir("whole");
    let expected = run(
        &whole,
        tiny(NetKind::Sarl),
        false,
        &mut socnav_learn::Silent,
    );
    let killed = temp_dir("killed");
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run(&killed, tiny(NetKind::Sarl), false, &mut Crash { at: 9 });
    }));
    assert!(result.is_err(), "the simulated kill happened");
    let resumed = run(
        &killed,
        tiny(NetKind::Sarl),
        true,
        &mut socnav_learn::Silent,
    );
    assert_eq!(resumed.params, expected.params);
    // The log of the resumed run is the uninterrupted one, row for row (minus wall times).
    let strip = |p: PathBuf| -> Vec<String> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .map(|l| l.split(',').take(12).collect::<Vec<_>>().join(","))
            .collect()
    };
    assert_eq!(
        strip(killed.join("train.csv")),
        strip(whole.join("train.csv"))
    );
    for d in [whole, killed] {
        std::fs::remove_dir_all(d).ok();
    }
}

/// Asks the run to stop when a row of `stage` with index `at` is written; counts the
/// checkpoints it is told about.
struct StopAt {
    stage: socnav_learn::RowStage,
    at: usize,
    checkpoints: Vec<(usize, Option<usize>)>,
}

impl TrainObserver for StopAt {
    fn on_event(&mut self, event: socnav_learn::TrainEvent<'_>) -> socnav_learn::ControlFlow<()> {
        use socnav_learn::{ControlFlow, TrainEvent};
        match event {
            TrainEvent::Row(row) if row.stage == self.stage && row.episode == self.at => {
                ControlFlow::Break(())
            }
            TrainEvent::Checkpointed {
                rl_episode,
                imitation_epoch,
            } => {
                self.checkpoints.push((rl_episode, imitation_epoch));
                ControlFlow::Continue(())
            }
            _ => ControlFlow::Continue(()),
        }
    }
}

#[test]
fn an_observer_that_stops_a_run_leaves_a_checkpoint_that_resumes_to_the_uninterrupted_weights() {
    use socnav_learn::RowStage as Stage;
    let whole = temp_dir("stop-whole");
    let mut config = tiny(NetKind::Sarl);
    config.test_episodes = 3;
    let expected = run(&whole, config.clone(), false, &mut socnav_learn::Silent);
    // Stop once in imitation (after epoch 0 of 2) and once in RL (after episode 5, between
    // the checkpoints at 4 and 8), resuming after each.
    let stopped = temp_dir("stop-twice");
    let train = |resume, observer: &mut dyn TrainObserver| {
        TrainRun {
            dir: stopped.clone(),
            config: config.clone(),
            env: small_env(),
        }
        .run(resume, observer)
        .unwrap()
    };
    let mut in_il = StopAt {
        stage: Stage::IlEpoch,
        at: 0,
        checkpoints: Vec::new(),
    };
    let first = train(false, &mut in_il);
    assert!(first.stopped && first.test.is_none());
    assert_eq!(
        in_il.checkpoints.last(),
        Some(&(0, Some(1))),
        "{:?}",
        in_il.checkpoints
    );
    let mut in_rl = StopAt {
        stage: Stage::Rl,
        at: 5,
        checkpoints: Vec::new(),
    };
    let second = train(true, &mut in_rl);
    assert!(second.stopped && second.test.is_none());
    assert_eq!(in_rl.checkpoints, [(0, None), (4, None), (6, None)]);
    assert!(
        !stopped.join("test").exists(),
        "a stopped run is not tested"
    );
    let last = train(true, &mut socnav_learn::Silent);
    assert!(!last.stopped && last.test.is_some());
    assert_eq!(last.net.params, expected.params);
    let strip = |p: PathBuf| -> Vec<String> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .map(|l| l.split(',').take(12).collect::<Vec<_>>().join(","))
            .collect()
    };
    assert_eq!(
        strip(stopped.join("train.csv")),
        strip(whole.join("train.csv"))
    );
    for d in [whole, stopped] {
        std::fs::remove_dir_all(d).ok();
    }
}

/// Greedy evaluation of `net` on the first `episodes` cases of `phase` in CrowdNav's
/// environment.
fn evaluate(net: &ValueNetwork, phase: socnav_sim::Phase, episodes: usize) -> socnav_eval::Metrics {
    evaluate_with(
        net,
        Arc::new(socnav_learn::CrowdNavReward),
        EnvConfig::default(),
        phase,
        episodes,
    )
}

/// As [`evaluate`], with `reward` in the look-ahead, in `config`.
fn evaluate_with(
    net: &ValueNetwork,
    reward: Arc<dyn socnav_learn::RewardSource>,
    config: EnvConfig,
    phase: socnav_sim::Phase,
    episodes: usize,
) -> socnav_eval::Metrics {
    use socnav_eval::{EpisodeStats, Suite, aggregate, run_suite};
    use socnav_policy::RobotPolicy;
    let policy = socnav_learn::ValuePolicy::new(
        Arc::new(net.clone()),
        reward,
        0.9,
        Kinematics::Holonomic,
        std::f64::consts::FRAC_PI_4,
    );
    let suite = Suite {
        config,
        phase,
        episodes,
    };
    let logs = run_suite(
        &suite,
        &|| Box::new(policy.clone()) as Box<dyn RobotPolicy>,
        2,
        &|_| {},
    )
    .unwrap();
    let stats: Vec<EpisodeStats> = logs.iter().map(|l| EpisodeStats::of(l, 0.9)).collect();
    aggregate(&stats, 25.0, 0.25)
}

#[test]
fn smoke_training_beats_the_untrained_policy_on_validation_cases() {
    // Among 2 humans, 30 demonstrations x 10 epochs of imitation (some 120 SGD steps) teach
    // the robot to walk to its goal. Among CrowdNav's 5, 3,600 steps (100 demonstrations x
    // 80 epochs, or 200 x 40) still leave the value function flat, the robot standing
    // still; 200 x 80 (7,200 steps) learns, in about a minute on 2 cores.
    let mut c = TrainConfig::quick();
    c.imitation.episodes = 30;
    c.imitation.epochs = 10;
    c.rl.episodes = 10;
    c.rl.batches_per_episode = 10;
    c.rl.evaluation_interval = 1000;
    c.test_episodes = 0;
    let mut two = EnvConfig::default();
    two.sim.human_num = 2;
    let val = |net: &ValueNetwork| {
        let reward = Arc::new(socnav_learn::CrowdNavReward);
        evaluate_with(net, reward, two.clone(), socnav_sim::Phase::Val, 20).success_rate
    };
    let mut env = small_env();
    env.sim.human_num = 2;
    let untrained = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, c.seed);
    let before = val(&untrained);
    let dir = temp_dir("smoke");
    let trained = TrainRun {
        dir: dir.clone(),
        config: c,
        env,
    }
    .run(false, &mut socnav_learn::Silent)
    .unwrap()
    .net;
    let after = val(&trained);
    eprintln!("validation success {before} untrained, {after} trained");
    assert!(
        after >= 0.5 && after > before,
        "validation success {before} untrained, {after} trained"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn shipped_train_presets_load_and_quick_matches_its_file() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/train");
    let crowdnav = TrainConfig::load(&dir.join("crowdnav.toml")).unwrap();
    assert_eq!(crowdnav, TrainConfig::default());
    let quick = TrainConfig::load(&dir.join("quick.toml")).unwrap();
    assert_eq!(quick, TrainConfig::quick());
    // SARL_f: CrowdNav's schedule with 20,000 RL episodes on the predictor's defaults.
    let sarl_f = TrainConfig::load(&dir.join("sarl-f.toml")).unwrap();
    let mut expected = TrainConfig::default();
    expected.rl.episodes = 20_000;
    expected.reward.source = socnav_learn::RewardKind::Predictor;
    assert_eq!(sarl_f, expected);
    // The session-sized experiment schedule: CrowdNav's, shortened in proportion.
    let short = TrainConfig::load(&dir.join("sarl-f-short.toml")).unwrap();
    let mut expected = TrainConfig {
        batch_parts: 1,
        ..Default::default()
    };
    expected.imitation.episodes = 1000;
    expected.rl.episodes = 2000;
    expected.rl.epsilon_decay = 800;
    expected.rl.evaluation_interval = 250;
    expected.rl.checkpoint_interval = 250;
    expected.reward.source = socnav_learn::RewardKind::Predictor;
    assert_eq!(short, expected);
    // The same-load cost check: that schedule cut to 300 + 300 episodes, no test.
    let cost = TrainConfig::load(&dir.join("sarl-f-cost.toml")).unwrap();
    expected.imitation.episodes = 300;
    expected.rl.episodes = 300;
    expected.rl.evaluation_interval = 1000;
    expected.rl.checkpoint_interval = 1000;
    expected.test_episodes = 0;
    assert_eq!(cost, expected);
    // The long schedule: the short one with 4000 RL episodes and timeouts stored; the
    // bounded variant adds only the bound on uneventful steps.
    let long = TrainConfig::load(&dir.join("sarl-f-long.toml")).unwrap();
    let mut expected = short.clone();
    expected.rl.episodes = 4000;
    expected.rl.store_timeouts = true;
    assert_eq!(long, expected);
    let bounded = TrainConfig::load(&dir.join("sarl-f-long-capped.toml")).unwrap();
    expected.reward.predictor.nonterminal_max = Some(0.0);
    assert_eq!(bounded, expected);
    // The slides' schedule with the same two changes.
    let slides_bounded = TrainConfig::load(&dir.join("sarl-f-bounded.toml")).unwrap();
    let mut expected = sarl_f.clone();
    expected.rl.store_timeouts = true;
    expected.reward.predictor.nonterminal_max = Some(0.0);
    assert_eq!(slides_bounded, expected);
}

#[test]
fn model_files_are_byte_identical_for_identical_weights() {
    let dir = temp_dir("bytes");
    std::fs::create_dir_all(&dir).unwrap();
    let net = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 9);
    let (a, b) = (dir.join("a.safetensors"), dir.join("b.safetensors"));
    save_model(&a, &net, &HOLONOMIC_CROWDNAV).unwrap();
    save_model(&b, &net, &HOLONOMIC_CROWDNAV).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_tampered_checkpoint_is_refused_with_a_clear_error() {
    use socnav_nn::TensorFile;
    let dir = temp_dir("tamper");
    run(&dir, tiny(NetKind::Sarl), false, &mut socnav_learn::Silent);
    let path = dir.join("checkpoint.safetensors");
    let mut file = TensorFile::load(&path).unwrap();
    let humans = file.tensors.get_mut("memory.humans").unwrap();
    humans.1[0] = 0.0;
    file.save(&path).unwrap();
    let run = TrainRun {
        dir: dir.clone(),
        config: tiny(NetKind::Sarl),
        env: small_env(),
    };
    let err = run
        .run(true, &mut socnav_learn::Silent)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("memory.humans") && err.contains("checkpoint.safetensors"),
        "{err}"
    );
    let err = TrainRun {
        config: {
            let mut c = tiny(NetKind::Sarl);
            c.test_episodes = 5000;
            c
        },
        ..run
    }
    .run(false, &mut socnav_learn::Silent)
    .unwrap_err()
    .to_string();
    assert!(err.contains("5000"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn committed_sarl_model_navigates_the_first_test_cases_without_collision() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/sarl.safetensors");
    let net = load_model(&path, Some(NetKind::Sarl)).unwrap();
    let m = evaluate(&net, socnav_sim::Phase::Test, 60);
    // On all 500 test cases this model (seed 1) scores success 0.998, collision 0.002
    // (case 137, past the first 60), 10.37 s.
    assert!(m.success_rate >= 0.98 && m.collision_rate == 0.0, "{m:?}");
    assert!(m.nav_time < 11.5, "{}", m.nav_time);
}

#[test]
fn committed_bounded_sarl_f_model_keeps_its_bound_and_reaches_the_goal_without_collision() {
    use socnav_learn::{PredictorReward, RewardPredictor};
    let models = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let predictor =
        RewardPredictor::load_model(&models.join("sarl_f-5-capped-reward.safetensors")).unwrap();
    assert_eq!(predictor.fit.nonterminal_max, Some(0.0));
    assert_eq!(predictor.order.names(), "collision,discomfort,goal");
    let net = load_model(
        &models.join("sarl_f-5-capped.safetensors"),
        Some(NetKind::Sarl),
    )
    .unwrap();
    let reward = Arc::new(PredictorReward::new(Arc::new(std::sync::RwLock::new(
        predictor,
    ))));
    let m = evaluate_with(
        &net,
        reward,
        EnvConfig::default(),
        socnav_sim::Phase::Test,
        60,
    );
    // On all 500 test cases: success 0.912, collision 0.004, timeouts 0.084, discomfort
    // 0.003 (SARL on CrowdNav's reward: 0.996 / 0.004 / 0 / 0.021); on the first 60, 55
    // successes and 5 timeouts, none ending nearer the goal than 1.9 m.
    assert!(m.success_rate >= 0.85 && m.collision_rate == 0.0, "{m:?}");
}

#[test]
fn a_checkpoint_rebuild_refuses_a_gapped_log_and_a_model_of_another_policy() {
    use socnav_learn::Silent;
    let dir = temp_dir("rebuild-refusals");
    run(&dir, tiny(NetKind::Sarl), false, &mut Silent);
    std::fs::remove_file(dir.join("checkpoint.safetensors")).unwrap();
    let rebuild = |config: socnav_learn::TrainConfig| {
        socnav_learn::TrainRun {
            dir: dir.clone(),
            config,
            env: small_env(),
        }
        .rebuild_checkpoint(2, &mut Silent)
        .map(|_| ())
        .unwrap_err()
        .to_string()
    };
    let e = rebuild(tiny(NetKind::LstmRl));
    assert!(e.contains("sarl network") && e.contains("lstm_rl"), "{e}");
    let mut shorter = tiny(NetKind::Sarl);
    shorter.rl.episodes = 5;
    let e = rebuild(shorter);
    assert!(
        e.contains("12 RL episodes, more than") && e.contains("rl.episodes 5"),
        "{e}"
    );
    let csv = std::fs::read_to_string(dir.join("train.csv")).unwrap();
    let gapped: String = csv
        .lines()
        .filter(|l| !l.starts_with("rl,4,"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(dir.join("train.csv"), gapped).unwrap();
    let e = rebuild(tiny(NetKind::Sarl));
    assert!(
        e.contains("RL episode 5 where episode 4 was expected"),
        "{e}"
    );
    std::fs::remove_dir_all(dir).ok();
}

/// Training-config values that used to load and then diverged or misread (issue 23): each
/// is refused naming the field, the range and (from a file) the file.
#[test]
fn train_config_values_that_break_a_run_are_refused_naming_field_range_and_file() {
    let cases = [
        (
            "[imitation]\nlearning_rate = 1e30",
            "imitation.learning_rate",
            "(0, 1]",
        ),
        ("[rl]\nlearning_rate = 5.0", "rl.learning_rate", "(0, 1]"),
        ("batch_size = 0", "batch_size", "1..=100000"),
        ("batch_size = 1000000000", "batch_size", "1..=100000"),
        (
            "[imitation]\nsafety_space = 1e300",
            "imitation.safety_space",
            "[0, 10]",
        ),
        (
            "[imitation]\ncheckpoint_interval = 0",
            "imitation.checkpoint_interval",
            ">= 1",
        ),
        ("gamma = 1.5", "gamma", "(0, 1]"),
        ("momentum = 1.0", "momentum", "[0, 1)"),
    ];
    for (text, field, range) in cases {
        let err = TrainConfig::from_toml_str(text)
            .expect_err(text)
            .to_string();
        assert!(
            err.contains(field) && err.contains(range),
            "error for {text:?} does not name {field} and {range}: {err}"
        );
    }
    let dir = std::env::temp_dir().join(format!("socnav-train-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, "batch_size = \"ten\"\n").unwrap();
    let err = TrainConfig::load(&path).unwrap_err().to_string();
    assert!(
        err.starts_with(&format!("{}: not a valid train config", path.display())),
        "{err}"
    );
    assert!(!err.contains("invalid invalid"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Property tests of the training-config loader.
mod train_config_properties {
    use proptest::prelude::*;
    use socnav_learn::TrainConfig;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

        /// Random bytes and random values under real keys never panic the training-config
        /// loader, each within a time bound.
        #[test]
        fn train_config_loader_survives_random_text_within_a_time_bound(
            bytes in prop::collection::vec(any::<u8>(), 0..400),
            key in prop::sample::select(vec![
                "gamma", "batch_size", "momentum", "capacity", "batch_parts", "test_episodes",
                "imitation.learning_rate", "imitation.epochs", "rl.epsilon_decay",
                "rl.learning_rate", "rl.checkpoint_interval", "reward.order",
            ]),
            value in prop_oneof![
                any::<f64>().prop_map(|v| format!("{v:?}")),
                any::<i64>().prop_map(|v| v.to_string()),
                Just("nan".to_string()),
                Just("\"x\"".to_string()),
                Just("[\"goal\", \"goal\"]".to_string()),
            ],
        ) {
            let start = std::time::Instant::now();
            let _ = TrainConfig::from_toml_str(&String::from_utf8_lossy(&bytes));
            let (table, k) = key.split_once('.').map_or(("", key), |(t, k)| (t, k));
            let text = if table.is_empty() {
                format!("{k} = {value}\n")
            } else {
                format!("[{table}]\n{k} = {value}\n")
            };
            if let Ok(c) = TrainConfig::from_toml_str(&text) {
                prop_assert!(c.rl.learning_rate > 0.0 && c.rl.learning_rate <= 1.0);
                prop_assert!(c.imitation.learning_rate > 0.0 && c.imitation.learning_rate <= 1.0);
            }
            prop_assert!(start.elapsed() < std::time::Duration::from_secs(1));
        }
    }
}

/// The learning enums parse from their serde names (what a front end's keyword or flag
/// gives) and refuse other spellings with the allowed list.
#[test]
fn policy_and_reward_names_parse_and_round_trip() {
    use socnav_learn::RewardKind;
    for k in socnav_learn::NetKind::ALL {
        assert_eq!(k.name().parse::<socnav_learn::NetKind>().unwrap(), k);
        assert_eq!(
            serde_json::to_string(&k).unwrap(),
            format!("\"{}\"", k.name())
        );
    }
    for k in RewardKind::ALL {
        assert_eq!(k.name().parse::<RewardKind>().unwrap(), k);
        assert_eq!(
            serde_json::to_string(&k).unwrap(),
            format!("\"{}\"", k.name())
        );
    }
    let e = "sarl_f"
        .parse::<socnav_learn::NetKind>()
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "unknown policy `sarl_f`: allowed cadrl, lstm_rl, sarl, lm_sarl"
    );
}
