//! A goal-seeking training run from request to run directory ([`train_goal`]): the
//! settings files read and overridden and checked, the inputs loaded, the controller
//! trained (the supervised regressor with its DAgger rounds, or the DQN), and the run
//! directory written — the model, `config.json`, `metrics.json`, the CSVs of
//! [`crate::train_outputs`] and the figures of [`crate::train_charts`] (file names in
//! [`crate::run_files::names`]). What every front end calls; it only reports progress
//! through [`TrainEvent`]s and returns a [`GoalTrainSummary`] to print.

use crate::dagger::{DaggerLog, dagger};
use crate::dagger_settings::DaggerSettings;
use crate::dqn::{DqnConfig, train_dqn};
use crate::run_files::{names, prepare_output, write_json, write_text};
use crate::sl::{SlConfig, demo_episodes, train_sl};
use crate::sl_ensemble::SlEnsemble;
use crate::train_charts::{write_command_figures, write_dqn_curves};
use crate::train_error::{GoalTrainError, blamed_file};
use crate::train_outputs as to;
use crate::train_request::{
    DqnRecipe, DqnRunSummary, GoalTrainRequest, GoalTrainSummary, SlRecipe, SlRunSummary,
    TrainEvent, TrainRecipe, TrainStage,
};
use socnav_goal::{Demos, ExpertParams, GoalMap};
use socnav_records::names::{eval::EPISODES_CSV, eval::METRICS_JSON, run::MODEL};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Runs `request`: checks everything it can before the output directory is touched,
/// then trains (reporting to `on_event`) and writes the run directory.
pub fn train_goal(
    request: &GoalTrainRequest,
    mut on_event: impl FnMut(TrainEvent<'_>),
) -> Result<GoalTrainSummary, GoalTrainError> {
    match &request.recipe {
        TrainRecipe::Sl(r) => train_supervised(r, request, &mut on_event).map(GoalTrainSummary::Sl),
        TrainRecipe::Dqn(r) => train_q(r, request, &mut on_event).map(GoalTrainSummary::Dqn),
    }
}

fn load_maps(paths: &[PathBuf]) -> Result<Vec<Arc<GoalMap>>, GoalTrainError> {
    paths
        .iter()
        .map(|p| Ok(Arc::new(GoalMap::load(p)?)))
        .collect()
}

fn display_all(paths: &[PathBuf]) -> Vec<String> {
    paths.iter().map(|p| p.display().to_string()).collect()
}

/// The DAgger settings: the file (or the defaults) with the overrides, checked.
fn dagger_settings(r: &SlRecipe) -> Result<DaggerSettings, GoalTrainError> {
    let (mut d, file) = r.dagger_config.resolve()?;
    r.dagger.apply(&mut d);
    d.validate().map_err(|error| GoalTrainError::Dagger {
        file: blamed_file(file, &r.dagger.fields(), &error),
        settings: Box::new(d.clone()),
        error,
    })?;
    Ok(d)
}

/// The supervised settings: the file (or the defaults) with seed and epochs, checked.
fn sl_config(r: &SlRecipe) -> Result<SlConfig, GoalTrainError> {
    let (mut cfg, file): (SlConfig, _) = r.config.resolve()?;
    let mut overridden = Vec::new();
    if let Some(s) = r.seed {
        cfg.seed = s;
        overridden.push("seed");
    }
    if let Some(e) = r.epochs {
        cfg.epochs = e;
        overridden.push("epochs");
    }
    cfg.validate().map_err(|error| GoalTrainError::Invalid {
        file: blamed_file(file, &overridden, &error),
        error,
    })?;
    Ok(cfg)
}

fn check_expert(p: &ExpertParams) -> Result<(), GoalTrainError> {
    p.validate()
        .map_err(|(field, problem)| GoalTrainError::Expert { field, problem })
}

fn train_supervised(
    r: &SlRecipe,
    request: &GoalTrainRequest,
    on_event: &mut dyn FnMut(TrainEvent<'_>),
) -> Result<SlRunSummary, GoalTrainError> {
    if r.demos.is_empty() {
        return Err(GoalTrainError::NoDemos);
    }
    let d = dagger_settings(r)?;
    let cfg = sl_config(r)?;
    if d.dagger_rounds > 0 && r.maps.is_empty() {
        return Err(GoalTrainError::DaggerWithoutMaps);
    }
    if d.dagger_rounds > 0 || !r.maps.is_empty() {
        check_expert(&r.expert)?;
    }
    let demos: Vec<Demos> = r
        .demos
        .iter()
        .map(|p| Demos::load(p))
        .collect::<Result<_, _>>()?;
    // DAgger labels on every map; the driven run needs only the first.
    let maps = if d.dagger_rounds > 0 {
        load_maps(&r.maps)?
    } else {
        load_maps(&r.maps[..r.maps.len().min(1)])?
    };
    let dir = &request.output;
    prepare_output(dir, request.force)?;
    write_json(&dir.join(names::CONFIG_JSON), &cfg)?;
    let t0 = std::time::Instant::now();
    let mut rounds = DaggerLog {
        rounds: Vec::new(),
        last_success: None,
        kept: 0,
    };
    let outs = if d.dagger_rounds == 0 {
        on_event(TrainEvent::Started {
            stage: TrainStage::Epochs,
            total: cfg.epochs as u64,
        });
        let out = train_sl(&demos, &cfg, |_, loss| on_event(TrainEvent::Epoch { loss }))?;
        vec![out]
    } else {
        let (episodes, scales) = demo_episodes(&demos)?;
        on_event(TrainEvent::Started {
            stage: TrainStage::DaggerRounds,
            total: d.dagger_rounds as u64,
        });
        let dc = d.to_config(r.expert);
        let (outs, log) = dagger(episodes, &scales, &maps, dc, &cfg, |round| {
            on_event(TrainEvent::Round(round))
        })?;
        rounds = log;
        outs
    };
    on_event(TrainEvent::Trained);
    // One model file whatever the member count (one member: the single model's file).
    let model = SlEnsemble::new(outs.iter().map(|o| o.controller.clone()).collect())?;
    model.save(&dir.join(MODEL))?;
    if let Some(m) = &request.save_model {
        model.save(m)?;
    }
    // RMSE, losses and the held-out figures are the first member's (each member has its
    // own train/test split, drawn from its seed); every member's RMSE is in metrics.json.
    let out = &outs[0];
    // The regressor drives evaluation scenarios on the first map, the expert labels;
    // the first run it finishes is drawn (every run tried is listed in metrics.json).
    let driven = maps
        .first()
        .map(|map| to::driven_run(&model, map, r.expert));
    let metrics = serde_json::json!({
        "driven_run": driven.as_ref().map(|run| serde_json::json!({
            "map": r.maps[0].display().to_string(), "seed": run.seed,
            "outcome": format!("{:?}", run.outcome), "steps": run.pairs.len(),
            "tried": run.tried.iter().map(|(seed, outcome)| serde_json::json!({"seed": seed, "outcome": format!("{outcome:?}")})).collect::<Vec<_>>(),
        })),
        "policy": "sl",
        "rmse_v": out.rmse_v, "rmse_omega": out.rmse_omega,
        "train_rmse_v": out.train_rmse.0, "train_rmse_omega": out.train_rmse.1,
        "train_frames": out.frames.0, "test_frames": out.frames.1,
        "demo_files": display_all(&r.demos),
        "dagger_maps": display_all(&r.maps),
        "dagger_episodes_per_map": d.dagger_episodes,
        "dagger_consequences": d.consequences().map(|c| serde_json::json!({
            "weight": c.weight,
            "hold_seconds": c.hold,
            "horizon_seconds": c.horizon,
            "relabel": c.relabel,
            "learner_continues": c.learner_continues,
        })),
        "dagger_rounds": rounds.rounds,
        "dagger_last_success": rounds.last_success,
        "dagger_kept": rounds.kept,
        "dagger_members": d.dagger_members,
        "dagger_solo_rounds": d.dagger_solo_rounds,
        "members": outs.iter().enumerate().map(|(k, o)| serde_json::json!({
            "seed": cfg.seed.wrapping_add(k as u64), "rmse_v": o.rmse_v, "rmse_omega": o.rmse_omega,
        })).collect::<Vec<_>>(),
        "seconds": t0.elapsed().as_secs_f64(),
    });
    write_json(&dir.join(METRICS_JSON), &metrics)?;
    write_text(
        &dir.join(names::TEST_PREDICTIONS_CSV),
        &to::test_predictions_csv(&out.test_predictions),
    )?;
    write_text(&dir.join(names::LOSSES_CSV), &to::losses_csv(&out.losses))?;
    write_sl_figures(dir, out, driven.as_ref())?;
    Ok(SlRunSummary {
        train_frames: out.frames.0,
        test_frames: out.frames.1,
        rmse_v: out.rmse_v,
        rmse_omega: out.rmse_omega,
        train_rmse: out.train_rmse,
        members: outs.len(),
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Paper figs. 3-4: a held-out demonstration (the expert drove) and a run the
/// regressor drives itself (the expert labels the states it visits), with its CSV.
fn write_sl_figures(
    dir: &Path,
    out: &crate::sl::SlOutcome,
    driven: Option<&to::DrivenRun>,
) -> Result<(), GoalTrainError> {
    let test_pairs = to::test_episode_pairs(&out.test_predictions);
    if !test_pairs.is_empty() {
        write_command_figures(
            dir,
            names::FIG_HELD_OUT,
            "on a held-out demonstration",
            ("demonstrated", "predicted"),
            &test_pairs,
        )?;
    }
    if let Some(r) = driven {
        write_command_figures(
            dir,
            names::FIG_DRIVEN,
            &format!(
                "on a run the regressor drives (seed {}, {:?})",
                r.seed, r.outcome
            ),
            ("expert (label)", "regressor (executed)"),
            &r.pairs,
        )?;
        write_text(&dir.join(names::DRIVEN_RUN_CSV), &to::driven_csv(&r.pairs))?;
    }
    Ok(())
}

/// The DQN settings: the file (or the defaults) with seed and steps, checked.
fn dqn_config(r: &DqnRecipe) -> Result<DqnConfig, GoalTrainError> {
    let (mut cfg, file): (DqnConfig, _) = r.config.resolve()?;
    let mut overridden = Vec::new();
    if let Some(s) = r.seed {
        cfg.seed = s;
        overridden.push("seed");
    }
    if let Some(s) = r.steps {
        cfg.steps = s;
        overridden.push("steps");
    }
    cfg.validate().map_err(|error| GoalTrainError::Invalid {
        file: blamed_file(file, &overridden, &error),
        error,
    })?;
    Ok(cfg)
}

fn train_q(
    r: &DqnRecipe,
    request: &GoalTrainRequest,
    on_event: &mut dyn FnMut(TrainEvent<'_>),
) -> Result<DqnRunSummary, GoalTrainError> {
    if r.maps.is_empty() {
        return Err(GoalTrainError::NoMaps);
    }
    let cfg = dqn_config(r)?;
    let maps = load_maps(&r.maps)?;
    let dir = &request.output;
    prepare_output(dir, request.force)?;
    write_json(&dir.join(names::CONFIG_JSON), &cfg)?;
    on_event(TrainEvent::Started {
        stage: TrainStage::Steps,
        total: cfg.steps as u64,
    });
    let t0 = std::time::Instant::now();
    // Both callbacks report to the one observer.
    let events = std::cell::RefCell::new(on_event);
    let out = train_dqn(
        &maps,
        &cfg,
        |s| (*events.borrow_mut())(TrainEvent::Steps(s)),
        |p| (*events.borrow_mut())(TrainEvent::Evaluation(p)),
    )?;
    (events.into_inner())(TrainEvent::Trained);
    let summary = DqnRunSummary {
        steps: cfg.steps,
        episodes: out.episodes.len(),
        seconds: t0.elapsed().as_secs_f64(),
        final_eval: out.curve.last().map(|p| p.summary.clone()),
    };
    // model.safetensors: the best evaluation point; final.safetensors: the last weights.
    out.best.1.save(&dir.join(MODEL))?;
    out.controller.save(&dir.join(names::FINAL_MODEL))?;
    if let Some(m) = &request.save_model {
        out.best.1.save(m)?;
    }
    write_text(&dir.join(names::CURVE_CSV), &to::curve_csv(&out.curve))?;
    write_text(
        &dir.join(EPISODES_CSV),
        &to::train_episodes_csv(&out.episodes),
    )?;
    write_dqn_curves(dir, &out.curve)?;
    write_json(
        &dir.join(METRICS_JSON),
        &serde_json::json!({
            "policy": "dqn", "steps": cfg.steps, "episodes": out.episodes.len(),
            "seconds": summary.seconds,
            "best_steps": out.best.0,
            "steps_per_second": summary.steps_per_second(),
            "maps": display_all(&r.maps),
            "final_eval": summary.final_eval,
        }),
    )?;
    Ok(summary)
}
