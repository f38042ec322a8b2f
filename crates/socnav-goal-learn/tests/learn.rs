//! Integration tests of the learned goal-seeking controllers: supervised training on
//! expert demonstrations, DAgger, DQN smoke training and determinism, model files.

use socnav_goal::{
    DemoFrame, DemoHeader, DemoWriter, Demos, Expert, ExpertParams, GoalMap, GoalOutcome,
    GoalWorld, SensorLayout,
};
use socnav_goal_learn::{
    DaggerConfig, DqnConfig, DqnController, EpisodeResult, GoalController, LearnError, SlConfig,
    SlController, SlEnsemble, Summary, dagger, demo_episodes, drive_and_label, run_episode,
    sl_input_width, train_dqn, train_sl,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn map(name: &str) -> Arc<GoalMap> {
    Arc::new(
        GoalMap::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../maps/{name}.toml")),
        )
        .unwrap(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("socnav-goal-learn-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn expert_demos(map: &Arc<GoalMap>, episodes: u64, path: &Path) -> Demos {
    let layout = SensorLayout::fan6();
    let header = DemoHeader {
        format: "socnav-demos".into(),
        version: 1,
        map: map.name.clone(),
        layout: layout.clone(),
        distance_scale: socnav_goal::distance_scale(map),
        v_max: map.robot.v_max,
        omega_max: map.robot.omega_max,
        source: "expert".into(),
    };
    let mut w = DemoWriter::create(path, &header).unwrap();
    let mut expert = Expert::new(map, ExpertParams::default());
    for e in 0..episodes {
        let mut world = GoalWorld::new(Arc::clone(map), e);
        expert.reset(&world);
        let mut step = 0;
        while !world.outcome.is_terminal() {
            let observation = world.observe(&layout);
            let info = world.step(expert.act(&world));
            w.frame(&DemoFrame::executed_step(
                e as u32,
                step,
                observation,
                &info,
            ))
            .unwrap();
            step += 1;
        }
    }
    w.flush().unwrap();
    Demos::load(path).unwrap()
}

#[test]
fn sl_regressor_beats_predicting_the_mean_on_held_out_episodes() {
    let m = map("open");
    let demos = expert_demos(&m, 20, &tmp("sl.jsonl"));
    let cfg = SlConfig {
        epochs: 15,
        ..SlConfig::default()
    };
    let out = train_sl(std::slice::from_ref(&demos), &cfg, |_, _| {}).unwrap();
    let test = &out.test_predictions;
    assert!(!test.is_empty() && out.frames.0 > 0);
    let mean_v = test.iter().map(|r| r.v).sum::<f64>() / test.len() as f64;
    let rmse_mean_v =
        (test.iter().map(|r| (r.v - mean_v).powi(2)).sum::<f64>() / test.len() as f64).sqrt();
    assert!(
        out.rmse_v < rmse_mean_v,
        "rmse v {} vs mean predictor {}",
        out.rmse_v,
        rmse_mean_v
    );
    assert!(out.losses.last() < out.losses.first());
}

#[test]
fn sl_model_round_trips_and_refuses_a_dqn_file() {
    let m = map("open");
    let demos = expert_demos(&m, 6, &tmp("rt.jsonl"));
    let out = train_sl(
        &[demos],
        &SlConfig {
            epochs: 2,
            ..SlConfig::default()
        },
        |_, _| {},
    )
    .unwrap();
    let path = tmp("sl.safetensors");
    out.controller.save(&path).unwrap();
    let back = SlController::load(&path).unwrap();
    let f = vec![0.5f32; socnav_goal::Observation::feature_width(6)];
    assert_eq!(back.predict(&f), out.controller.predict(&f));
    let e = DqnController::load(&path).unwrap_err().to_string();
    assert!(e.contains("expected `dqn`"), "{e}");
    std::fs::write(&path, b"not a model").unwrap();
    assert!(matches!(
        SlController::load(&path),
        Err(LearnError::Tensor(_))
    ));
}

#[test]
fn sl_with_odometry_feeds_the_last_executed_command_and_round_trips() {
    let m = map("open");
    let demos = expert_demos(&m, 6, &tmp("odo.jsonl"));
    let cfg = SlConfig {
        epochs: 2,
        history: true,
        odometry: true,
        ..SlConfig::default()
    };
    let out = train_sl(&[demos], &cfg, |_, _| {}).unwrap();
    assert_eq!(out.controller.net.input, sl_input_width(6, 1, true));
    let path = tmp("sl-odo.safetensors");
    out.controller.save(&path).unwrap();
    let mut back = SlController::load(&path).unwrap();
    assert!(back.odometry && back.history_frames == 1);
    // Driving: the first frame sees a robot at rest, the next one the command it executed.
    let mut world = GoalWorld::new(Arc::clone(&m), 7);
    back.reset(&world);
    let first = back.act(&world);
    assert_eq!(back.last_command, Some(first));
    world.step(first);
    let second = back.act(&world);
    assert_eq!(back.last_command, Some(second));
    back.reset(&world);
    assert_eq!(back.last_command, None);
}

#[test]
fn sl_with_three_history_frames_feeds_three_changes_per_ray_and_round_trips() {
    let m = map("open");
    let demos = expert_demos(&m, 6, &tmp("frames.jsonl"));
    let cfg = SlConfig {
        epochs: 2,
        history: true,
        history_frames: 3,
        ..SlConfig::default()
    };
    let out = train_sl(&[demos], &cfg, |_, _| {}).unwrap();
    assert_eq!(out.controller.net.input, sl_input_width(6, 3, false));
    let path = tmp("sl-frames.safetensors");
    out.controller.save(&path).unwrap();
    let mut back = SlController::load(&path).unwrap();
    assert_eq!(back.history_frames, 3);
    // Driving keeps the last three observations and forgets them at a reset.
    let mut world = GoalWorld::new(Arc::clone(&m), 7);
    back.reset(&world);
    for _ in 0..5 {
        let c = back.act(&world);
        world.step(c);
    }
    assert_eq!(back.past.len(), 3);
    back.reset(&world);
    assert!(back.past.is_empty());
    let bad = SlConfig {
        history_frames: 9,
        ..cfg
    };
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("history_frames") && e.contains("1..=8"), "{e}");
}

/// Six expert demonstrations on `open` (written to `file`), a 2-epoch regressor config and
/// a DAgger config of `rounds` rounds of 2 episodes with `members` regressors.
fn small_dagger(
    file: &str,
    rounds: usize,
    members: usize,
) -> (
    Arc<GoalMap>,
    Vec<Vec<DemoFrame>>,
    socnav_goal_learn::SlScales,
    SlConfig,
    DaggerConfig,
) {
    let m = map("open");
    let demos = expert_demos(&m, 6, &tmp(file));
    let (episodes, scales) = demo_episodes(&[demos]).unwrap();
    let cfg = SlConfig {
        epochs: 2,
        ..SlConfig::default()
    };
    let dc = DaggerConfig {
        rounds,
        episodes: 2,
        expert: ExpertParams::default(),
        keep_best: false,
        consequences: None,
        members,
        solo_rounds: 0,
    };
    (m, episodes, scales, cfg, dc)
}

#[test]
fn dagger_round_adds_expert_labelled_frames() {
    let (m, episodes, scales, cfg, dc) = small_dagger("dagger.jsonl", 2, 1);
    let (mut out, log) = dagger(
        episodes.clone(),
        &scales,
        &[Arc::clone(&m)],
        dc,
        &cfg,
        |_| {},
    )
    .unwrap();
    let out = out.remove(0);
    let rounds = &log.rounds;
    assert_eq!(rounds.len(), 2);
    assert!(rounds[0].frames_added > 0);
    assert!(out.frames.0 > rounds[0].frames_added + rounds[1].frames_added);
    assert_eq!((log.kept, log.last_success), (2, None));
    // keep_best: the same rounds (same data, same regressors), one more scoring set for
    // the last one, and the returned regressor is one that drove best.
    let (mut best, blog) = dagger(
        episodes,
        &scales,
        &[Arc::clone(&m)],
        DaggerConfig {
            keep_best: true,
            consequences: None,
            ..dc
        },
        &cfg,
        |_| {},
    )
    .unwrap();
    let best = best.remove(0);
    assert_eq!(blog.rounds, log.rounds);
    let last = blog.last_success.expect("the last regressor is scored");
    let scores: Vec<f64> = blog
        .rounds
        .iter()
        .map(|r| r.success_rate)
        .chain([last])
        .collect();
    let top = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(scores[blog.kept], top, "{scores:?} kept {}", blog.kept);
    if blog.kept == 2 {
        assert_eq!(best.frames, out.frames);
    } else {
        assert!(
            best.frames.0 < out.frames.0,
            "an earlier regressor saw fewer frames"
        );
    }
}

#[test]
fn dagger_members_train_together_on_one_seed_each_and_repeat_exactly() {
    let (m, episodes, scales, cfg, dc) = small_dagger("dagger-members.jsonl", 1, 2);
    let run = |dc: DaggerConfig| {
        dagger(
            episodes.clone(),
            &scales,
            &[Arc::clone(&m)],
            dc,
            &cfg,
            |_| {},
        )
    };
    let (a, log) = run(dc).unwrap();
    let (b, _) = run(dc).unwrap();
    assert_eq!(a.len(), 2);
    let x = vec![0.3f32; a[0].controller.net.input];
    let outputs = |o: &[socnav_goal_learn::SlOutcome]| -> Vec<Vec<f32>> {
        o.iter().map(|o| o.controller.net.forward(&x, 1)).collect()
    };
    assert_eq!(
        outputs(&a),
        outputs(&b),
        "threads must not change the weights"
    );
    assert_ne!(
        outputs(&a)[0],
        outputs(&a)[1],
        "each member has its own seed"
    );
    // Every member trained on the round's frames (the ensemble drove them once).
    let added = log.rounds[0].frames_added;
    assert!(added > 0 && a.iter().all(|o| o.frames.0 > added));
    // Member k is the regressor of seed + k (before any round, on the same data).
    let fit = |seed: u64, members: usize| {
        let cfg = SlConfig {
            seed,
            ..cfg.clone()
        };
        let dc = DaggerConfig {
            rounds: 0,
            members,
            ..dc
        };
        dagger(
            episodes.clone(),
            &scales,
            &[Arc::clone(&m)],
            dc,
            &cfg,
            |_| {},
        )
        .unwrap()
        .0
    };
    let pair = outputs(&fit(cfg.seed, 2));
    assert_eq!(pair[0], outputs(&fit(cfg.seed, 1))[0]);
    assert_eq!(pair[1], outputs(&fit(cfg.seed + 1, 1))[0]);
    for bad in [0, 33] {
        let e = run(DaggerConfig { members: bad, ..dc }).unwrap_err();
        assert!(e.to_string().contains("members"), "{e}");
    }
}

#[test]
fn solo_rounds_train_each_member_as_if_apart_then_the_ensemble_drives_for_all() {
    let (m, episodes, scales, cfg, dc) = small_dagger("dagger-solo.jsonl", 2, 2);
    let run = |cfg: &SlConfig, dc: DaggerConfig| {
        dagger(
            episodes.clone(),
            &scales,
            &[Arc::clone(&m)],
            dc,
            cfg,
            |_| {},
        )
        .unwrap()
    };
    let out = |o: &socnav_goal_learn::SlOutcome| {
        let x = vec![0.3f32; o.controller.net.input];
        o.controller.net.forward(&x, 1)
    };
    // All rounds solo: member k is exactly the regressor trained apart with seed + k.
    let apart = DaggerConfig {
        solo_rounds: 2,
        ..dc
    };
    let (pair, log) = run(&cfg, apart);
    for (k, member) in pair.iter().enumerate() {
        let alone = SlConfig {
            seed: cfg.seed + k as u64,
            ..cfg.clone()
        };
        let (single, _) = run(&alone, DaggerConfig { members: 1, ..dc });
        assert_eq!(out(member), out(&single[0]), "member {k}");
        assert_eq!(member.frames, single[0].frames, "member {k}'s own data");
    }
    // Each round drove every member's episodes once.
    assert!(log.rounds.iter().all(|r| r.frames_added > 0));
    // One solo round, then the ensemble's round: both members gain its frames, so each
    // has what it gathered alone plus the same shared frames.
    let (mixed, mlog) = run(
        &cfg,
        DaggerConfig {
            solo_rounds: 1,
            ..dc
        },
    );
    let shared = mlog.rounds[1].frames_added;
    for (k, member) in mixed.iter().enumerate() {
        assert_eq!(mlog.rounds[0], log.rounds[0], "round 1 is solo in both");
        assert_ne!(out(member), out(&pair[k]));
        assert!(member.frames.0 + member.frames.1 > shared, "member {k}");
    }
    let bad = DaggerConfig {
        solo_rounds: 3,
        ..dc
    };
    let e = dagger(
        episodes.clone(),
        &scales,
        &[Arc::clone(&m)],
        bad,
        &cfg,
        |_| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("dagger_solo_rounds"), "{e}");
}

#[test]
fn driven_run_records_the_regressors_commands_and_the_experts_labels() {
    let m = map("open");
    let demos = expert_demos(&m, 6, &tmp("driven.jsonl"));
    let cfg = SlConfig {
        epochs: 2,
        ..SlConfig::default()
    };
    let mut learner = train_sl(&[demos], &cfg, |_, _| {}).unwrap().controller;
    let mut expert = Expert::new(&m, ExpertParams::default());
    let (frames, outcome) = drive_and_label(&mut learner, &mut expert, &m, 1_000_000);
    assert!(outcome.is_terminal() && !frames.is_empty());
    assert_eq!(frames.last().unwrap().outcome, outcome);
    // Replaying the same scenario: the executed commands are the regressor's, the labels
    // the expert's in the states the regressor visited.
    let mut world = GoalWorld::new(Arc::clone(&m), 1_000_000);
    learner.reset(&world);
    expert.reset(&world);
    for (k, f) in frames.iter().enumerate() {
        assert_eq!(f.step as usize, k);
        let label = expert.act(&world);
        let cmd = learner.act(&world);
        assert_eq!((f.v, f.omega), (label.v, label.omega));
        assert_eq!(f.executed, Some(world.step(cmd).command));
    }
}

#[test]
fn sl_with_classified_v_round_trips_and_refuses_reversing_demonstrations() {
    let m = map("open");
    let demos = expert_demos(&m, 6, &tmp("vbins.jsonl"));
    let cfg = SlConfig {
        epochs: 2,
        v_bins: 11,
        v_quantile: 0.25,
        ..SlConfig::default()
    };
    let out = train_sl(std::slice::from_ref(&demos), &cfg, |_, _| {}).unwrap();
    assert_eq!(out.controller.net.output, 11 + 21);
    let path = tmp("sl-vbins.safetensors");
    out.controller.save(&path).unwrap();
    let back = SlController::load(&path).unwrap();
    assert_eq!(back.head, out.controller.head);
    let f = vec![0.5f32; socnav_goal::Observation::feature_width(6)];
    let (v, _) = back.predict(&f);
    assert_eq!((v, back.predict(&f).1), out.controller.predict(&f));
    assert!((0.0..=m.robot.v_max).contains(&v), "{v}");
    let mut reversing = demos.clone();
    for f in reversing.frames.iter_mut().step_by(5) {
        f.v = -0.2;
    }
    let e = train_sl(&[reversing], &cfg, |_, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("v_bins"), "{e}");
    let e = SlConfig {
        v_quantile: 1.0,
        ..SlConfig::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("v_quantile") && e.contains("[0, 1)"), "{e}");
    // Joint classes: one logit per (v, omega) cell, kept through save and load.
    let joint = SlConfig {
        v_quantile: 0.0,
        joint: true,
        ..cfg.clone()
    };
    let out = train_sl(std::slice::from_ref(&demos), &joint, |_, _| {}).unwrap();
    assert_eq!(out.controller.net.output, 11 * 21);
    out.controller.save(&path).unwrap();
    let back = SlController::load(&path).unwrap();
    assert!(back.head.joint);
    assert_eq!(back.predict(&f), out.controller.predict(&f));
    let e = SlConfig { v_bins: 0, ..joint }
        .validate()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("joint") && e.contains("v_bins and omega_bins > 0"),
        "{e}"
    );
}

#[test]
fn the_expert_keeps_its_default_behaviour_and_refuses_bad_settings() {
    let d = ExpertParams::default();
    assert_eq!((d.margin, d.static_gap, d.dynamic_gap), (0.15, 0.2, 0.4));
    assert!(d.validate().is_ok());
    let bad = ExpertParams { horizon: 0.0, ..d };
    let (field, msg) = bad.validate().unwrap_err();
    assert_eq!(field, "horizon");
    assert!(msg.contains("allowed (0, 10]"), "{msg}");
    // A more careful driver keeps further from moving obstacles and still gets there.
    let m = map("open");
    let careful = ExpertParams {
        dynamic_gap: 0.6,
        ..d
    };
    let mut expert = Expert::new(&m, careful);
    let reached = (0..10)
        .map(|k| run_episode(&m, 1_000_000 + k, &mut expert, None))
        .filter(|r| r.outcome == GoalOutcome::Reached)
        .count();
    assert!(reached >= 9, "{reached}/10");
}

#[test]
fn an_expert_with_a_minimum_speed_never_waits_and_still_reaches_the_goal() {
    let bad = ExpertParams {
        min_speed: 1.5,
        ..ExpertParams::default()
    };
    let (field, msg) = bad.validate().unwrap_err();
    assert_eq!((field, msg.as_str()), ("min_speed", "1.5: allowed [0, 1]"));
    let m = map("cluttered");
    let params = ExpertParams {
        min_speed: 0.2,
        ..ExpertParams::default()
    };
    let expert = Expert::new(&m, params);
    let mut reached = 0;
    for k in 0..10 {
        let mut world = GoalWorld::new(Arc::clone(&m), 1_000_000 + k);
        let mut expert = expert.clone();
        expert.reset(&world);
        while !world.outcome.is_terminal() {
            let cmd = expert.act(&world);
            assert!(cmd.v >= 0.2 - 1e-12, "seed {k}: v = {}", cmd.v);
            world.step(cmd);
        }
        reached += usize::from(world.outcome == GoalOutcome::Reached);
    }
    assert!(reached >= 9, "{reached}/10");
}

fn small_dqn(seed: u64, steps: usize) -> DqnConfig {
    DqnConfig {
        steps,
        warmup: 200,
        batch: 32,
        eval_every: steps / 2,
        eval_episodes: 2,
        target_update: 200,
        seed,
        ..DqnConfig::default()
    }
}

#[test]
fn dqn_smoke_training_is_deterministic_and_writes_learning_curve() {
    let maps = [map("open")];
    let a = train_dqn(&maps, &small_dqn(3, 1200), |_| {}, |_| {}).unwrap();
    let b = train_dqn(&maps, &small_dqn(3, 1200), |_| {}, |_| {}).unwrap();
    assert_eq!(
        a.controller.net.params.values(),
        b.controller.net.params.values()
    );
    assert_eq!(a.curve.len(), 2);
    assert_eq!(a.curve[1].steps, 1200);
    assert!(!a.episodes.is_empty());
    let c = train_dqn(&maps, &small_dqn(4, 1200), |_| {}, |_| {}).unwrap();
    assert_ne!(
        a.controller.net.params.values(),
        c.controller.net.params.values()
    );
    let path = tmp("dqn.safetensors");
    a.controller.save(&path).unwrap();
    let back = DqnController::load(&path).unwrap();
    assert_eq!(back.actions, a.controller.actions);
}

#[test]
fn dqn_config_errors_name_the_field() {
    let e = train_dqn(
        &[map("open")],
        &DqnConfig {
            gamma: 1.5,
            ..DqnConfig::default()
        },
        |_| {},
        |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("`gamma`") && e.contains("[0, 1)"), "{e}");
    let e = SlConfig {
        omega_bins: 2,
        ..SlConfig::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("omega_bins"), "{e}");
}

#[test]
fn expert_controller_runs_through_episode_runner() {
    let m = map("open");
    let mut expert = Expert::new(&m, ExpertParams::default());
    let r = run_episode(&m, 3, &mut expert, None);
    assert_eq!(r.outcome, GoalOutcome::Reached);
    assert!(r.distance >= r.straight_line - 0.1);
}

#[test]
fn summary_reports_rates_with_wilson_intervals_and_distance_of_successes_only() {
    let ep = |outcome, distance| EpisodeResult {
        seed: 0,
        outcome,
        distance,
        collision_free_distance: distance,
        steps: 1,
        straight_line: 1.0,
        end: [0.0; 4],
        collider: None,
    };
    let s = Summary::of(&[
        ep(GoalOutcome::Reached, 2.0),
        ep(GoalOutcome::Reached, 4.0),
        ep(GoalOutcome::Collision, 1.0),
        ep(GoalOutcome::Timeout, 9.0),
    ]);
    assert_eq!(
        (s.success_rate, s.collision_rate, s.timeout_rate),
        (0.5, 0.25, 0.25)
    );
    assert_eq!(s.distance_mean, 3.0);
    assert!((s.distance_std - 2f64.sqrt()).abs() < 1e-12);
    // The intervals are socnav-eval's Wilson intervals, as for the crowd metrics.
    assert_eq!(s.success_rate_ci, socnav_eval::wilson(2, 4));
    assert_eq!(s.collision_rate_ci, socnav_eval::wilson(1, 4));
    assert_eq!(s.timeout_rate_ci, socnav_eval::wilson(1, 4));
    assert!(s.success_rate_ci[0] < 0.5 && s.success_rate_ci[1] > 0.5);
}

#[test]
fn shipped_goal_configs_parse_and_validate() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/goal");
    let sl: SlConfig =
        toml::from_str(&std::fs::read_to_string(dir.join("sl.toml")).unwrap()).unwrap();
    sl.validate().unwrap();
    assert_eq!(sl.hidden, vec![128, 128]);
    assert_eq!(sl.history_frames, 1);
    assert_eq!(sl.v_bins, 11);
    let dqn: DqnConfig =
        toml::from_str(&std::fs::read_to_string(dir.join("dqn.toml")).unwrap()).unwrap();
    dqn.validate().unwrap();
    assert_eq!(
        dqn,
        DqnConfig {
            steps: 400_000,
            history: true,
            ..DqnConfig::default()
        }
    );
}

#[test]
fn committed_models_keep_their_measured_success_on_first_open_cases() {
    // Measured on seeds 1000000..1000020 of maps/open.toml: DQN 19/20, SL 18/20 (the
    // experiment's first cases).
    let m = map("open");
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let mut dqn = DqnController::load(&models.join("goal-dqn.safetensors")).unwrap();
    let mut sl = SlEnsemble::load(&models.join("goal-sl.safetensors")).unwrap();
    let reached = |c: &mut dyn socnav_goal_learn::GoalController| {
        (0..20)
            .filter(|k| run_episode(&m, 1_000_000 + k, c, None).outcome == GoalOutcome::Reached)
            .count()
    };
    // Margins: float kernels differ between CPU families, which can flip a close call.
    let (d, s) = (reached(&mut dqn), reached(&mut sl));
    assert!(d >= 17, "DQN reached {d}/20");
    assert!(s >= 15, "SL reached {s}/20");
}

/// The first member of the shipped supervised model (an ensemble file).
fn shipped_sl_first_member() -> SlController {
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    SlEnsemble::load(&models.join("goal-sl.safetensors"))
        .unwrap()
        .into_members()
        .remove(0)
}

#[test]
fn an_ensemble_of_copies_drives_like_its_model_and_refuses_members_that_differ() {
    let m = map("open");
    let sl = shipped_sl_first_member();
    let f = vec![0.3f32; sl.net.input];
    let pair = SlEnsemble::new(vec![sl.clone(), sl.clone()]).unwrap();
    assert_eq!(pair.len(), 2);
    assert_eq!(pair.predict(&[f.clone(), f.clone()]), sl.predict(&f));
    let (mut single, mut copies) = (sl.clone(), pair.clone());
    for k in 0..5 {
        let a = run_episode(&m, 1_000_000 + k, &mut single, None);
        let b = run_episode(&m, 1_000_000 + k, &mut copies, None);
        assert_eq!((a.outcome, a.distance), (b.outcome, b.distance), "seed {k}");
    }
    let mut other = sl.clone();
    other.head.v_quantile = 0.3;
    let e = SlEnsemble::new(vec![sl, other]).unwrap_err().to_string();
    assert!(
        e.contains("model 2 differs from model 1 in its head"),
        "{e}"
    );
    let e = SlEnsemble::new(Vec::new()).unwrap_err().to_string();
    assert!(e.contains("at least one model"), "{e}");
}

#[test]
fn members_that_sense_differently_each_read_their_own_sensors_and_round_trip() {
    use socnav_goal_learn::SensingController;
    let fan6 = shipped_sl_first_member();
    assert_eq!(fan6.layout, SensorLayout::fan6());
    // A member on twelve sensors, same head (untrained weights: what matters is the plumbing).
    let mut fan12 = fan6.clone();
    fan12.layout = SensorLayout::fan12();
    let width = sl_input_width(12, fan6.history_frames, fan6.odometry);
    assert_eq!(
        fan6.net.input,
        sl_input_width(6, fan6.history_frames, fan6.odometry)
    );
    fan12.net = socnav_goal_learn::Net::new(width, &fan6.net.hidden, fan6.net.output, 3);
    let mixed = SlEnsemble::new(vec![fan6.clone(), fan12.clone(), fan6.clone()]).unwrap();
    assert_eq!(
        mixed.layouts(),
        &[SensorLayout::fan6(), SensorLayout::fan12()],
        "each distinct layout once, in the members' order"
    );
    // Each member gets the inputs of its own sensors: the ensemble's command is the one
    // decoded from the mean of the members' outputs on their own inputs.
    let m = map("cluttered");
    let world = GoalWorld::new(Arc::clone(&m), 1_000_000);
    let (mut a, mut b) = (fan6.clone(), fan12.clone());
    let ia = a.step_inputs(world.observe(&SensorLayout::fan6()));
    let ib = b.step_inputs(world.observe(&SensorLayout::fan12()));
    assert_eq!((ia.len(), ib.len()), (fan6.net.input, width));
    let expected = mixed.predict(&[ia.clone(), ib, ia]);
    let mut driving = mixed.clone();
    let cmd = GoalController::act(&mut driving, &world);
    let limits = m.robot.limits();
    assert_eq!(
        (cmd.v, cmd.omega),
        (
            expected.0.clamp(limits.v_min, limits.v_max),
            expected.1.clamp(-limits.omega_max, limits.omega_max)
        )
    );
    // The file keeps each member's layout and sizes; it drives exactly as before saving.
    let path = tmp("mixed.safetensors");
    mixed.save(&path).unwrap();
    let mut back = SlEnsemble::load(&path).unwrap();
    assert_eq!(back.layouts(), mixed.layouts());
    let mut original = mixed.clone();
    for seed in [1_000_000, 1_000_001] {
        assert_eq!(
            run_episode(&m, seed, &mut original, None),
            run_episode(&m, seed, &mut back, None)
        );
    }
    // Members must still decode alike.
    let mut slow = fan12;
    slow.v_max = 0.5;
    let e = SlEnsemble::new(vec![fan6, slow]).unwrap_err().to_string();
    assert!(
        e.contains("model 2 differs from model 1 in its v_max"),
        "{e}"
    );
}

#[test]
fn an_ensemble_file_round_trips_and_a_one_member_file_is_the_single_model_file() {
    let sl = shipped_sl_first_member();
    let mut other = sl.clone();
    other.net = socnav_goal_learn::Net::new(sl.net.input, &sl.net.hidden, sl.net.output, 7);
    let pair = SlEnsemble::new(vec![sl.clone(), other]).unwrap();
    let path = tmp("pair.safetensors");
    pair.save(&path).unwrap();
    let back = SlEnsemble::load(&path).unwrap();
    assert_eq!(back.len(), 2);
    let f = vec![vec![0.3f32; sl.net.input]; 2];
    assert_eq!(back.predict(&f), pair.predict(&f));
    // A single-model loader refuses the file and says why.
    let e = SlController::load(&path).unwrap_err().to_string();
    assert!(e.contains("an ensemble of 2 networks"), "{e}");
    // One member: byte for byte the file SlController::save writes.
    let (one, single) = (tmp("one.safetensors"), tmp("single.safetensors"));
    SlEnsemble::new(vec![sl.clone()])
        .unwrap()
        .save(&one)
        .unwrap();
    sl.save(&single).unwrap();
    assert_eq!(
        std::fs::read(&one).unwrap(),
        std::fs::read(&single).unwrap()
    );
    // ... and drives exactly as the model alone (DAgger drives through such an ensemble).
    let m = map("cluttered");
    let (mut alone, mut as_one) = (sl.clone(), SlEnsemble::new(vec![sl]).unwrap());
    for seed in [1_000_000, 1_000_001, 1_000_002] {
        assert_eq!(
            run_episode(&m, seed, &mut alone, None),
            run_episode(&m, seed, &mut as_one, None)
        );
    }
}

#[path = "learn/hostile.rs"]
mod hostile;
#[path = "learn/train_run.rs"]
mod train_run;
