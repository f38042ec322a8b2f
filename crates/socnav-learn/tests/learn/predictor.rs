//! The reward predictor on real crowd data: fitted on ORCA-robot episodes at 5 humans
//! (invisible robot, so collisions, discomfort and successes all occur), it ranks held-out
//! state and segment pairs as the objective order does, and its normalised reward orders
//! the four probe classes Success > Other > Discomfort > Collision.

use socnav_learn::rollout;
use socnav_learn::{CrowdNavReward, NetKind, SarlSizes, ValueNetwork};
use socnav_learn::{FitConfig, RewardPredictor};
use socnav_learn::{PreferenceData, StepClass};
use socnav_mo::ObjectiveOrder;
use socnav_policy::OrcaRobot;
use socnav_sim::{CrowdEnv, EnvConfig, Kinematics, Phase, ResetOptions};

fn crowd_data(episodes: usize) -> PreferenceData {
    let config = EnvConfig::default();
    let mut env = CrowdEnv::new(config.clone()).unwrap();
    let net = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 0);
    let mut data = PreferenceData::new(net.encoding().row_width(), 1_000_000);
    for e in 0..episodes {
        // Alternate a cautious and a bold demonstrator for a mix of outcomes.
        let safety = if e % 2 == 0 { 0.15 } else { 0.0 };
        let mut robot =
            OrcaRobot::new(safety, config.orca.clone(), config.env.time_step).with_multiagent(true);
        let r = rollout(
            &mut env,
            &mut robot,
            &net,
            &CrowdNavReward,
            0.9,
            ResetOptions {
                phase: Phase::Train,
                case: None,
                multiagent: true,
            },
        )
        .unwrap();
        data.push_rollout(&r);
    }
    data
}

#[test]
fn predictor_ranks_held_out_pairs_like_the_order_and_orders_the_probe_classes() {
    let data = crowd_data(300);
    let order = ObjectiveOrder::sarl_f_default();
    let mut p = RewardPredictor::new(
        order.clone(),
        FitConfig::default(),
        &SarlSizes::default(),
        Kinematics::Holonomic,
        1,
    );
    let before = p.accuracy(&data, 1000);
    let mut curve = Vec::new();
    for _ in 0..4 {
        let loss = p.fit_steps(&data, 250);
        curve.push((loss, p.accuracy(&data, 1000)));
    }
    let after = curve.last().unwrap().1;
    eprintln!("before {before:?}");
    for (loss, acc) in &curve {
        eprintln!(
            "loss {loss:.4}  state {:.3} (balanced {:.3})  segment {:.3}",
            acc.state, acc.state_balanced, acc.segment
        );
    }
    assert!(
        after.state_pairs >= 900 && after.segment_pairs >= 900,
        "{after:?}"
    );
    // A short fit (1000 SGD steps; the reported fits run longer and reach >= 0.95 / 0.9).
    assert!(after.state >= 0.85, "state ranking accuracy {after:?}");
    assert!(after.segment >= 0.85, "segment ranking accuracy {after:?}");
    assert!(after.state > before.state + 0.2 && after.segment > before.segment + 0.4);
    // Median normalised reward per class on the fit data.
    let (fit, _) = data.split(0.2);
    let classes = data.classes(&order, &fit);
    let median = |c: StepClass| {
        let refs = &classes[&c];
        let mut r = p.predict(&data.batch(refs.iter().take(400).map(|&s| data.step(s))));
        r.sort_by(f64::total_cmp);
        r[r.len() / 2]
    };
    let success = median(StepClass::First(2, true));
    let other = median(StepClass::Other);
    let discomfort = median(StepClass::First(1, false));
    let collision = median(StepClass::First(0, false));
    eprintln!(
        "success {success:.3} other {other:.3} discomfort {discomfort:.3} collision {collision:.3}"
    );
    assert!(success > other && other > discomfort && discomfort > collision);
    // The anchored calibration (defaults): class medians at their levels — Other -0.02,
    // discomfort -0.05, success +1, collision -1 — measured on another sample than the one
    // the anchors were set on, hence the slack.
    assert!(
        other <= 0.0 && other > -0.06,
        "Other's median {other} is just below 0"
    );
    assert!(
        (success - 1.0).abs() < 0.3,
        "success median {success} near +1"
    );
    assert!(
        (collision + 1.0).abs() < 0.3,
        "collision median {collision} near -1"
    );
    assert!(
        discomfort < other && discomfort > -0.3,
        "discomfort median {discomfort} near -0.05"
    );
}

/// The tiny schedule of the other training tests, trained on the predictor.
fn tiny_predictor() -> socnav_learn::TrainConfig {
    let mut c = super::tiny(NetKind::Sarl);
    c.reward.source = socnav_learn::RewardKind::Predictor;
    c.reward.predictor.warmup_steps = 30;
    c.reward.predictor.refit_interval = 3;
    c.reward.predictor.refit_steps = 10;
    c.reward.predictor.accuracy_pairs = 50;
    c
}

#[test]
fn predictor_training_resumed_after_a_kill_equals_the_uninterrupted_run() {
    use socnav_learn::Silent;
    let whole = super::temp_dir("pred-whole");
    let expected = super::run(&whole, tiny_predictor(), false, &mut Silent);
    let csv = std::fs::read_to_string(whole.join("predictor.csv")).unwrap();
    // Warm-up plus a refit every 3 of 12 episodes.
    assert_eq!(csv.lines().count(), 1 + 1 + 4, "{csv}");
    assert!(csv.lines().nth(1).unwrap().starts_with("warmup,0,30,"));
    let killed = super::temp_dir("pred-killed");
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        super::run(
            &killed,
            tiny_predictor(),
            false,
            &mut super::Crash { at: 9 },
        );
    }));
    assert!(result.is_err(), "the simulated kill happened");
    let resumed = super::run(&killed, tiny_predictor(), true, &mut Silent);
    assert_eq!(resumed.params, expected.params);
    assert_eq!(
        std::fs::read_to_string(killed.join("predictor.csv")).unwrap(),
        csv
    );
    // The reward model for evaluation: identical files, loadable, and bad files refused.
    let model = std::fs::read(whole.join("reward_model.safetensors")).unwrap();
    assert_eq!(
        model,
        std::fs::read(killed.join("reward_model.safetensors")).unwrap()
    );
    let loaded = RewardPredictor::load_model(&whole.join("reward_model.safetensors")).unwrap();
    // The value network's file names the reward model it was trained with.
    let saved =
        socnav_learn::checkpoint::load_saved_model(&whole.join("model.safetensors"), None).unwrap();
    assert_eq!(saved.reward_model, Some(loaded.fingerprint()));
    assert_eq!(loaded.order.names(), "collision,discomfort,goal");
    assert!(loaded.calibration.scale > 0.0);
    assert!(loaded.calibration.anchors.len() >= 2, "anchored by default");
    assert_eq!(loaded.fit.nonterminal_max, None, "no bound by default");
    let not_a_reward_model = RewardPredictor::load_model(&whole.join("model.safetensors"));
    assert!(matches!(
        not_a_reward_model,
        Err(socnav_learn::RewardModelError::NotARewardModel { .. })
    ));
    // Only the predictor file the last checkpoint names is kept.
    let files: Vec<String> = std::fs::read_dir(&killed)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("predictor-"))
        .collect();
    assert_eq!(files, vec!["predictor-12.safetensors".to_string()]);
    // A different order is a different reward: resuming with it is refused.
    let mut other = tiny_predictor();
    other.reward.order = vec!["goal".into(), "collision".into()];
    let err = socnav_learn::TrainRun {
        dir: killed.clone(),
        config: other,
        env: super::small_env(),
    }
    .run(true, &mut Silent)
    .map(|_| ())
    .expect_err("refused")
    .to_string();
    assert!(
        err.contains("predictor(collision,discomfort,goal)"),
        "{err}"
    );
    for d in [whole, killed] {
        std::fs::remove_dir_all(d).ok();
    }
}

#[test]
fn a_nonterminal_bound_caps_only_steps_that_end_nothing_and_travels_with_the_reward_model() {
    use socnav_learn::Calibration;
    use socnav_learn::PredictorReward;
    use socnav_learn::{RewardSource, StateBatch};
    use socnav_sim::{Collider, Outcome, RewardVector, Transition, Vec2};
    let fit = FitConfig {
        nonterminal_max: Some(0.0),
        ..FitConfig::default()
    };
    let mut p = RewardPredictor::new(
        ObjectiveOrder::sarl_f_default(),
        fit,
        &SarlSizes::default(),
        Kinematics::Holonomic,
        3,
    );
    // An affine map that pays every state well above zero.
    p.calibration = Calibration {
        shift: -1e3,
        scale: 1e3,
        anchors: Vec::new(),
    };
    let outcomes = [
        Outcome::Nothing,
        Outcome::Danger { d_min: 0.1 },
        Outcome::Timeout,
        Outcome::ReachGoal,
        Outcome::Collision {
            collider: Collider::Human(0),
        },
    ];
    let transitions: Vec<Transition> = outcomes
        .iter()
        .map(|&outcome| Transition {
            outcome,
            reward: 0.0,
            reward_vector: RewardVector::default(),
            d_min: 1.0,
            robot_velocity: Vec2::new(0.0, 0.0),
            robot_position: Vec2::new(0.0, 0.0),
            robot_theta: 0.0,
        })
        .collect();
    let width = p.net.encoding().row_width();
    let rows: Vec<f32> = (0..outcomes.len() * 2 * width)
        .map(|i| (i % 7) as f32 * 0.1)
        .collect();
    let next = StateBatch::new(rows, width, &[2; 5]);
    let uncapped = p.predict(&next);
    assert!(uncapped.iter().all(|&r| r > 0.5), "{uncapped:?}");
    let dir = super::temp_dir("nonterminal-max");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("reward_model.safetensors");
    p.save_model(&path).unwrap();
    let reward = PredictorReward::fixed(p);
    let mut out = vec![f64::NAN]; // appended to, not overwritten
    reward.rewards(&transitions, Some(&next), &mut out);
    assert_eq!(
        &out[1..4],
        &[0.0, 0.0, 0.0],
        "nothing, danger and timeout capped"
    );
    assert_eq!(&out[4..], &uncapped[3..], "goal and collision steps keep f");
    // The bound is saved with the model and read back; files without it have none.
    let loaded = RewardPredictor::load_model(&path).unwrap();
    assert_eq!(loaded.fit.nonterminal_max, Some(0.0));
    // A bad or missing metadata field is an error naming the file and the field.
    let edited = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut f = socnav_nn::TensorFile::load(&path).unwrap();
        let mut meta: serde_json::Value =
            serde_json::from_str(&f.metadata["socnav_reward_model"]).unwrap();
        edit(&mut meta);
        f.metadata
            .insert("socnav_reward_model".into(), meta.to_string());
        let bad = dir.join("edited.safetensors");
        f.save(&bad).unwrap();
        RewardPredictor::load_model(&bad).unwrap_err()
    };
    for (field, edit) in [
        (
            "scale",
            &(|m: &mut serde_json::Value| m["scale"] = (-1.0).into()) as &dyn Fn(&mut _),
        ),
        ("nonterminal_max", &|m: &mut serde_json::Value| {
            m["nonterminal_max"] = 9.0.into()
        }),
        ("order", &|m: &mut serde_json::Value| {
            m.as_object_mut().unwrap().remove("order");
        }),
        ("anchors", &|m: &mut serde_json::Value| {
            m["anchors"] = serde_json::json!([[1.0, 1.0], [0.5, 2.0]]);
        }),
    ] {
        let err = edited(edit);
        let text = err.to_string();
        match err {
            socnav_learn::RewardModelError::Field {
                path, field: named, ..
            } => {
                assert!(path.ends_with("edited.safetensors"), "{path}");
                assert_eq!(named, field);
                assert!(text.contains(&format!("metadata `{field}`: ")), "{text}");
                assert!(
                    !text.contains(&format!("`: {field}")),
                    "named twice: {text}"
                );
            }
            other => panic!("{field}: {other}"),
        }
    }
    // Configs: out of range is refused naming the field; unset is not written out.
    let mut config = socnav_learn::TrainConfig::default();
    assert!(!config.to_toml_string().contains("nonterminal_max"));
    config.reward.predictor.nonterminal_max = Some(3.0);
    let err = config.validate().unwrap_err().to_string();
    assert!(err.contains("reward.predictor.nonterminal_max"), "{err}");
    config.reward.predictor.nonterminal_max = Some(0.0);
    let text = config.to_toml_string();
    let back = socnav_learn::TrainConfig::from_toml_str(&text).unwrap();
    assert_eq!(back.reward.predictor.fit().nonterminal_max, Some(0.0));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_run_without_its_checkpoint_goes_on_from_its_model_files_with_its_own_probes() {
    use socnav_learn::Silent;
    let whole = super::temp_dir("rebuild-whole");
    super::run(&whole, tiny_predictor(), false, &mut Silent);
    // What a committed record keeps: no checkpoint, no predictor state.
    let record = super::temp_dir("rebuild-record");
    std::fs::create_dir_all(&record).unwrap();
    for f in [
        "config.toml",
        "env.toml",
        "train.csv",
        "train.log",
        "predictor.csv",
        "model.safetensors",
        "reward_model.safetensors",
    ] {
        std::fs::copy(whole.join(f), record.join(f)).unwrap();
    }
    let mut longer = tiny_predictor();
    longer.rl.episodes = 15;
    let run = socnav_learn::TrainRun {
        dir: record.clone(),
        config: longer.clone(),
        env: super::small_env(),
    };
    let refused = run
        .rebuild_checkpoint(0, &mut Silent)
        .unwrap_err()
        .to_string();
    assert!(refused.contains("allowed 1..=100000"), "{refused}");
    // A reward model from elsewhere is refused by the model's recorded fingerprint.
    let own = std::fs::read(record.join("reward_model.safetensors")).unwrap();
    let stranger = RewardPredictor::new(
        longer.reward.objective_order().unwrap(),
        FitConfig::default(),
        &SarlSizes::default(),
        Kinematics::Holonomic,
        99,
    );
    stranger
        .save_model(&record.join("reward_model.safetensors"))
        .unwrap();
    let refused = run
        .rebuild_checkpoint(3, &mut Silent)
        .unwrap_err()
        .to_string();
    assert!(refused.contains("is not the reward model"), "{refused}");
    assert!(!record.join("checkpoint.safetensors").exists());
    std::fs::write(record.join("reward_model.safetensors"), own).unwrap();
    let summary = run.rebuild_checkpoint(3, &mut Silent).unwrap();
    assert_eq!(summary.episode, 12);
    assert!(summary.memory > 0);
    // The probes drawn again from the replayed demonstrations are the run's own.
    let (now, recorded) = summary.probes.expect("a predictor run has probes");
    for (a, b) in now.iter().zip(recorded) {
        assert!(
            (a - b).abs() < 1e-5,
            "probes {now:?} vs recorded {recorded:?}"
        );
    }
    let again = run
        .rebuild_checkpoint(3, &mut Silent)
        .unwrap_err()
        .to_string();
    assert!(again.contains("exists: resume from it"), "{again}");
    // An ordinary resume goes on to the extended schedule.
    super::run(&record, longer, true, &mut Silent);
    let csv = std::fs::read_to_string(record.join("train.csv")).unwrap();
    let rl: Vec<usize> = csv
        .lines()
        .filter(|l| l.starts_with("rl,"))
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(rl, (0..15).collect::<Vec<_>>());
    let log = std::fs::read_to_string(record.join("train.log")).unwrap();
    assert!(log.contains("checkpoint rebuilt at RL episode 12"), "{log}");
    assert!(log.contains("refilled with 3 episodes"), "{log}");
    for d in [whole, record] {
        std::fs::remove_dir_all(d).ok();
    }
}
