//! Training runs from request to run directory (`train_goal`) and the comparison with its
//! files (`run_goal_experiment`): the files each writes, the events it reports, members
//! trained together, and the refusals (missing inputs, inconsistent DAgger settings, the
//! expert's ranges, a settings file named only for its own values, a full directory)
//! before the output directory is touched. Smallest runs that show it: 4 demonstrations,
//! 2 epochs, 600 DQN steps, 3 comparison episodes.

use socnav_goal::{ExpertParams, ExpertRecording, GoalMap, SensorLayout, record_expert};
use socnav_goal_learn::{
    DaggerOverrides, DqnRecipe, ExperimentRequest, GoalTrainError, GoalTrainRequest,
    GoalTrainSummary, LearnError, RunFileError, SettingsSource, SlEnsemble, SlRecipe, TrainEvent,
    TrainRecipe, TrainStage, run_goal_experiment, train_goal,
};
use std::path::{Path, PathBuf};

fn open_map() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "socnav-goal-learn-run-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sl(demos: &Path, output: PathBuf) -> GoalTrainRequest {
    GoalTrainRequest {
        recipe: TrainRecipe::Sl(Box::new(SlRecipe {
            demos: vec![demos.to_path_buf()],
            maps: vec![open_map()],
            config: SettingsSource::Defaults,
            seed: Some(1),
            epochs: Some(2),
            dagger_config: SettingsSource::Defaults,
            dagger: DaggerOverrides::default(),
            expert: ExpertParams::default(),
        })),
        output,
        save_model: None,
        force: false,
    }
}

/// `request` with its supervised recipe changed by `f`.
fn with_sl(mut request: GoalTrainRequest, f: impl FnOnce(&mut SlRecipe)) -> GoalTrainRequest {
    if let TrainRecipe::Sl(r) = &mut request.recipe {
        f(r);
    }
    request
}

fn metrics(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap()
}

#[test]
fn train_goal_writes_sl_and_dqn_run_directories_that_the_comparison_loads() {
    let d = dir("files");
    let map = std::sync::Arc::new(GoalMap::load(&open_map()).unwrap());
    let demos = d.join("demos.jsonl");
    let recording = ExpertRecording {
        map: &map,
        episodes: 4,
        seed: 0,
        layout: &SensorLayout::fan6(),
        keep_failures: false,
        params: ExpertParams::default(),
    };
    record_expert(&recording, &demos, || {}).unwrap();

    let mut events = Vec::new();
    let s = train_goal(&sl(&demos, d.join("sl")), |e| {
        events.push(match e {
            TrainEvent::Epoch { .. } => "epoch".to_string(),
            e => format!("{e:?}"),
        })
    })
    .unwrap();
    assert_eq!(
        events,
        [
            format!(
                "{:?}",
                TrainEvent::Started {
                    stage: TrainStage::Epochs,
                    total: 2
                }
            ),
            "epoch".into(),
            "epoch".into(),
            "Trained".into()
        ]
    );
    let GoalTrainSummary::Sl(s) = s else {
        panic!("{s:?}")
    };
    assert!(
        s.train_frames > 0 && s.test_frames > 0 && s.members == 1,
        "{s:?}"
    );
    let dqn = GoalTrainRequest {
        recipe: TrainRecipe::Dqn(DqnRecipe {
            maps: vec![open_map()],
            config: SettingsSource::Defaults,
            seed: Some(1),
            steps: Some(600),
        }),
        output: d.join("dqn"),
        save_model: Some(d.join("dqn-copy.safetensors")),
        force: false,
    };
    // 600 steps: no step report (one every 1000), the final greedy evaluation.
    let mut events = Vec::new();
    let s = train_goal(&dqn, |e| {
        events.push(match e {
            TrainEvent::Evaluation(p) => format!("evaluation at {}", p.steps),
            e => format!("{e:?}"),
        })
    })
    .unwrap();
    assert!(
        matches!(s, GoalTrainSummary::Dqn(ref s) if s.steps == 600),
        "{s:?}"
    );
    let started = TrainEvent::Started {
        stage: TrainStage::Steps,
        total: 600,
    };
    assert_eq!(
        events,
        [
            format!("{started:?}"),
            "evaluation at 600".into(),
            "Trained".into()
        ]
    );
    for f in [
        "sl/model.safetensors",
        "sl/config.json",
        "sl/metrics.json",
        "sl/test_predictions.csv",
        "sl/losses.csv",
        "sl/fig_v.svg",
        "sl/fig_omega.svg",
        "sl/fig_driven_v.svg",
        "sl/driven_run.csv",
        "dqn/config.json",
        "dqn/curve.csv",
        "dqn/episodes.csv",
        "dqn/fig5a_distance_to_goal.svg",
        "dqn/fig5b_collision_free_distance.svg",
        "dqn/metrics.json",
        "dqn/model.safetensors",
        "dqn/final.safetensors",
    ] {
        assert!(d.join(f).is_file(), "{f} missing");
    }
    assert_eq!(
        std::fs::read(d.join("dqn/model.safetensors")).unwrap(),
        std::fs::read(d.join("dqn-copy.safetensors")).unwrap()
    );
    assert_eq!(
        metrics(&d.join("sl"))["driven_run"]["map"],
        open_map().display().to_string()
    );
    assert_eq!(metrics(&d.join("dqn"))["steps"], 600);

    // A second run into the same directory is refused; forced, it trains again.
    let e = train_goal(&sl(&demos, d.join("sl")), |_| {}).unwrap_err();
    assert!(
        matches!(e, GoalTrainError::File(RunFileError::NotEmpty { .. })),
        "{e}"
    );
    assert!(e.to_string().contains("not empty"), "{e}");

    // Members trained together: one model file with both, each member's RMSE recorded.
    let pair = with_sl(sl(&demos, d.join("sl2")), |r| {
        r.dagger = DaggerOverrides {
            rounds: Some(1),
            episodes: Some(1),
            members: Some(2),
            consequence_weight: Some(20.0),
            consequence_learner: true,
            ..DaggerOverrides::default()
        }
    });
    let mut rounds = 0;
    let s = train_goal(&pair, |e| {
        rounds += usize::from(matches!(e, TrainEvent::Round(_)))
    })
    .unwrap();
    assert!(
        matches!(s, GoalTrainSummary::Sl(ref s) if s.members == 2),
        "{s:?}"
    );
    assert_eq!(rounds, 1);
    assert_eq!(
        SlEnsemble::load(&d.join("sl2/model.safetensors"))
            .unwrap()
            .len(),
        2
    );
    let m = metrics(&d.join("sl2"));
    assert_eq!(m["members"].as_array().map(Vec::len), Some(2));
    assert_eq!(m["dagger_consequences"]["learner_continues"], true);

    // The comparison loads both models and writes its files.
    let request = ExperimentRequest {
        sl: d.join("sl/model.safetensors"),
        dqn: d.join("dqn/model.safetensors"),
        maps: vec![open_map()],
        episodes: 3,
        seed: 1_000_000,
        with_expert: true,
        output: d.join("exp"),
    };
    assert_eq!(request.total_episodes(), 9);
    let mut episodes = 0;
    let (r, report) = run_goal_experiment(&request, || episodes += 1).unwrap();
    assert_eq!((episodes, r.rows.len()), (9, 3));
    assert!(report.contains("| open | SL |"), "{report}");
    assert_eq!(
        std::fs::read_to_string(d.join("exp/report.md")).unwrap(),
        report
    );
    for f in [
        "episodes.csv",
        "results.json",
        "fig6_distance.svg",
        "render_open.svg",
    ] {
        assert!(d.join("exp").join(f).is_file(), "{f} missing");
    }
    let e = run_goal_experiment(
        &ExperimentRequest {
            episodes: 0,
            ..request
        },
        || {},
    )
    .unwrap_err();
    assert_eq!(e.to_string(), "episodes must be at least 1");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn train_goal_refuses_before_it_touches_the_output_directory() {
    let d = dir("refusals");
    let out = d.join("never");
    let demos = d.join("not-read.jsonl");
    let refusal = |r: GoalTrainRequest| train_goal(&r, |_| {}).unwrap_err();
    let e = refusal(with_sl(sl(&demos, out.clone()), |r| r.demos.clear()));
    assert!(matches!(e, GoalTrainError::NoDemos), "{e}");
    let e = refusal(GoalTrainRequest {
        recipe: TrainRecipe::Dqn(DqnRecipe {
            maps: Vec::new(),
            config: SettingsSource::Defaults,
            seed: None,
            steps: None,
        }),
        ..sl(&demos, out.clone())
    });
    assert!(matches!(e, GoalTrainError::NoMaps), "{e}");
    let e = refusal(with_sl(sl(&demos, out.clone()), |r| {
        r.maps.clear();
        r.dagger.rounds = Some(1);
    }));
    assert!(matches!(e, GoalTrainError::DaggerWithoutMaps), "{e}");
    // Members without rounds, solo rounds of one member: the merged settings come along.
    let e = refusal(with_sl(sl(&demos, out.clone()), |r| {
        r.dagger.members = Some(2)
    }));
    match &e {
        GoalTrainError::Dagger {
            file: None,
            settings,
            error: LearnError::Config { field, .. },
        } => assert_eq!((*field, settings.dagger_rounds), ("dagger_members", 0)),
        e => panic!("{e}"),
    }
    let e = refusal(with_sl(sl(&demos, out.clone()), |r| {
        r.dagger.rounds = Some(1);
        r.dagger.solo_rounds = Some(1);
    }));
    assert!(
        matches!(&e, GoalTrainError::Dagger { settings, error: LearnError::Config { field: "dagger_solo_rounds", .. }, .. } if settings.dagger_members == 1),
        "{e}"
    );
    // The expert is checked where it labels (rounds or a driven run).
    let e = refusal(with_sl(sl(&demos, out.clone()), |r| r.expert.margin = 2.0));
    assert_eq!(e.to_string(), "expert `margin` = 2: allowed [0, 1]");
    // A settings file is named for its own values, not for an override's.
    let cfg = d.join("sl.toml");
    std::fs::write(&cfg, "epochs = 0\nbatch = 0\n").unwrap();
    let e = refusal(with_sl(sl(&demos, out.clone()), |r| {
        r.config = SettingsSource::File(cfg.clone());
        r.epochs = Some(0);
    }));
    assert_eq!(e.to_string(), "`epochs` = 0: allowed 1..=100000");
    let e = refusal(with_sl(sl(&demos, out.clone()), |r| {
        r.config = SettingsSource::File(cfg.clone());
        r.epochs = None;
    }));
    assert_eq!(
        e.to_string(),
        format!("{}: `epochs` = 0: allowed 1..=100000", cfg.display())
    );
    std::fs::write(&cfg, "epoch = 3\n").unwrap();
    let e = refusal(with_sl(sl(&demos, out.clone()), |r| {
        r.config = SettingsSource::File(cfg.clone())
    }));
    assert!(
        e.to_string()
            .starts_with(&format!("{}: settings: ", cfg.display()))
            && e.to_string().contains("unknown field `epoch`"),
        "{e}"
    );
    // Missing demonstrations: named, and still nothing written.
    let e = refusal(sl(&demos, out.clone()));
    assert!(e.to_string().contains("not-read.jsonl"), "{e}");
    assert!(!out.exists(), "a refused run created its output directory");
    let _ = std::fs::remove_dir_all(&d);
}
