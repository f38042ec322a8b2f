//! `socnav goal train --policy sl|dqn`: the supervised regressor (demonstrations, DAgger
//! rounds, RMSE, the paper's figs. 3-4 on a held-out demonstration and on a run it drives)
//! and the DQN (learning curves, the paper's fig. 5); both write a run directory and
//! optionally the model to `--save-model`. The recipes (SlConfig, DaggerSettings,
//! DqnConfig), training and the outputs' text are `socnav_goal_learn`'s, the charts
//! `socnav_render::goal_charts`'; this module merges flags into settings, shows progress
//! and writes the files.
#![allow(clippy::print_stdout)]

use crate::cmd_goal_args::{GoalPolicy, GoalTrainArgs};
use crate::cmd_goal_sl_figs::write_command_figures;
use crate::goal_common::{expert_params, load_map, write_text};
use crate::progress::bar;
use anyhow::{Context, bail};
use socnav_eval::report::write_json;
use socnav_goal::{Demos, GoalMap};
use socnav_goal_learn::train_outputs as to;
use socnav_goal_learn::{
    DaggerLog, DaggerSettings, DqnConfig, LearnError, SlConfig, SlEnsemble, Summary, dagger,
    demo_episodes, train_dqn, train_sl,
};
use socnav_render::goal_charts::{Series, line_chart};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn prepare_output(dir: &Path, force: bool) -> anyhow::Result<()> {
    if dir.exists() {
        let non_empty = std::fs::read_dir(dir)
            .with_context(|| format!("reading {}", dir.display()))?
            .next()
            .is_some();
        if non_empty && !force {
            bail!(
                "output directory {} is not empty (use --force to overwrite it)",
                dir.display()
            );
        }
        if non_empty {
            std::fs::remove_dir_all(dir).with_context(|| format!("clearing {}", dir.display()))?;
        }
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))
}

fn read_config<T: serde::de::DeserializeOwned + Default>(
    path: Option<&PathBuf>,
) -> anyhow::Result<T> {
    let Some(p) = path else {
        return Ok(T::default());
    };
    let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    if p.extension().is_some_and(|e| e == "json") {
        serde_json::from_str(&text).with_context(|| format!("{}: settings", p.display()))
    } else {
        toml::from_str(&text).with_context(|| format!("{}: settings", p.display()))
    }
}

pub(crate) fn train(a: GoalTrainArgs) -> anyhow::Result<()> {
    match a.policy {
        GoalPolicy::Sl => train_supervised(a),
        GoalPolicy::Dqn => train_q(a),
        GoalPolicy::Expert => {
            bail!("the expert is scripted: nothing to train (use it with `socnav demos`)")
        }
    }
}

/// The DAgger settings: `--dagger-config` (or the defaults) with the `--dagger-*` flags
/// over it, checked; the errors name the flags.
fn dagger_settings(a: &GoalTrainArgs) -> anyhow::Result<DaggerSettings> {
    let mut d: DaggerSettings = read_config(a.dagger_config.as_ref())?;
    let set = |field: &mut usize, v: Option<usize>| *field = v.unwrap_or(*field);
    set(&mut d.dagger_rounds, a.dagger_rounds);
    set(&mut d.dagger_episodes, a.dagger_episodes);
    set(&mut d.dagger_members, a.dagger_members);
    set(&mut d.dagger_solo_rounds, a.dagger_solo_rounds);
    let setf = |field: &mut f64, v: Option<f64>| *field = v.unwrap_or(*field);
    setf(
        &mut d.dagger_consequence_weight,
        a.dagger_consequence_weight,
    );
    setf(&mut d.dagger_consequence_hold, a.dagger_consequence_hold);
    setf(
        &mut d.dagger_consequence_horizon,
        a.dagger_consequence_horizon,
    );
    d.dagger_keep_best |= a.dagger_keep_best;
    d.dagger_consequence_relabel |= a.dagger_consequence_relabel;
    d.dagger_consequence_learner |= a.dagger_consequence_learner;
    d.validate().map_err(|e| match e {
        LearnError::Config { field: "dagger_episodes", .. } => {
            anyhow::anyhow!("--dagger-episodes must be at least 1 with --dagger-rounds")
        }
        LearnError::Config { field: "dagger_members", .. } if d.dagger_rounds == 0 => {
            anyhow::anyhow!(
                "--dagger-members {} needs --dagger-rounds > 0 (to combine models trained apart, use `socnav goal ensemble`)",
                d.dagger_members
            )
        }
        LearnError::Config { field: "dagger_solo_rounds", .. } if d.dagger_members == 1 => {
            anyhow::anyhow!(
                "--dagger-solo-rounds {} needs --dagger-members > 1 (a single regressor always drives alone)",
                d.dagger_solo_rounds
            )
        }
        e => e.into(),
    })?;
    Ok(d)
}

fn train_supervised(a: GoalTrainArgs) -> anyhow::Result<()> {
    if a.demos.is_empty() {
        bail!(
            "--policy sl needs --demos FILE... (record them with `socnav demos` or `socnav play`)"
        );
    }
    let d = dagger_settings(&a)?;
    let mut cfg: SlConfig = read_config(a.config.as_ref())?;
    if let Some(s) = a.seed {
        cfg.seed = s;
    }
    if let Some(e) = a.epochs {
        cfg.epochs = e;
    }
    cfg.validate()?;
    let demos: Vec<Demos> = a
        .demos
        .iter()
        .map(|p| Demos::load(p))
        .collect::<Result<_, _>>()?;
    prepare_output(&a.output, a.force)?;
    write_json(&a.output.join("config.json"), &cfg)?;
    let t0 = std::time::Instant::now();
    let mut rounds = DaggerLog {
        rounds: Vec::new(),
        last_success: None,
        kept: 0,
    };
    let outs = if d.dagger_rounds == 0 {
        let pb = bar(cfg.epochs as u64, "epochs");
        let out = train_sl(&demos, &cfg, |_, loss| {
            pb.set_message(format!("loss {loss:.4}"));
            pb.inc(1);
        })?;
        pb.finish_and_clear();
        vec![out]
    } else {
        if a.map.is_empty() {
            bail!("--dagger-rounds needs --map FILE... (the maps the expert labels states on)");
        }
        let maps: Vec<Arc<GoalMap>> = a
            .map
            .iter()
            .map(|p| load_map(p))
            .collect::<Result<_, _>>()?;
        let (episodes, scales) = demo_episodes(&demos)?;
        let pb = bar(d.dagger_rounds as u64, "DAgger rounds");
        let (outs, log) = dagger(
            episodes,
            &scales,
            &maps,
            d.to_config(expert_params(&a.expert)?),
            &cfg,
            |r| {
                pb.set_message(format!(
                    "regressor reached the goal in {:.0}% of round {}",
                    100.0 * r.success_rate,
                    r.round
                ));
                pb.inc(1);
            },
        )?;
        pb.finish_and_clear();
        rounds = log;
        outs
    };
    // One model file whatever the member count (one member: the single model's file).
    let model = SlEnsemble::new(outs.iter().map(|o| o.controller.clone()).collect())?;
    model.save(&a.output.join(socnav_records::names::run::MODEL))?;
    if let Some(m) = &a.save_model {
        model.save(m)?;
    }
    // RMSE, losses and the held-out figures are the first member's (each member has its
    // own train/test split, drawn from its seed); every member's RMSE is in metrics.json.
    let out = &outs[0];
    // The regressor drives evaluation scenarios on the first map, the expert labels;
    // the first run it finishes is drawn (every run tried is listed in metrics.json).
    let driven = match a.map.first() {
        Some(path) => Some(to::driven_run(
            &model,
            &load_map(path)?,
            expert_params(&a.expert)?,
        )),
        None => None,
    };
    let metrics = serde_json::json!({
        "driven_run": driven.as_ref().map(|r| serde_json::json!({
            "map": a.map[0].display().to_string(), "seed": r.seed,
            "outcome": format!("{:?}", r.outcome), "steps": r.pairs.len(),
            "tried": r.tried.iter().map(|(seed, outcome)| serde_json::json!({"seed": seed, "outcome": format!("{outcome:?}")})).collect::<Vec<_>>(),
        })),
        "policy": "sl",
        "rmse_v": out.rmse_v, "rmse_omega": out.rmse_omega,
        "train_rmse_v": out.train_rmse.0, "train_rmse_omega": out.train_rmse.1,
        "train_frames": out.frames.0, "test_frames": out.frames.1,
        "demo_files": a.demos.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "dagger_maps": a.map.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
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
    write_json(
        &a.output.join(socnav_records::names::eval::METRICS_JSON),
        &metrics,
    )?;
    write_text(
        &a.output.join("test_predictions.csv"),
        &to::test_predictions_csv(&out.test_predictions),
    )?;
    write_text(&a.output.join("losses.csv"), &to::losses_csv(&out.losses))?;
    // Paper figs. 3-4: a held-out demonstration (the expert drove) and a run the
    // regressor drives itself (the expert labels the states it visits).
    let test_pairs = to::test_episode_pairs(&out.test_predictions);
    if !test_pairs.is_empty() {
        write_command_figures(
            &a.output,
            "fig",
            "on a held-out demonstration",
            ("demonstrated", "predicted"),
            &test_pairs,
        )?;
    }
    if let Some(r) = &driven {
        write_command_figures(
            &a.output,
            "fig_driven",
            &format!(
                "on a run the regressor drives (seed {}, {:?})",
                r.seed, r.outcome
            ),
            ("expert (label)", "regressor (executed)"),
            &r.pairs,
        )?;
        write_text(&a.output.join("driven_run.csv"), &to::driven_csv(&r.pairs))?;
    }
    println!(
        "supervised regressor: {} train / {} test frames, test RMSE v {:.3} m/s, omega {:.3} rad/s (train {:.3} / {:.3}); {:.1} s; wrote {}",
        out.frames.0,
        out.frames.1,
        out.rmse_v,
        out.rmse_omega,
        out.train_rmse.0,
        out.train_rmse.1,
        t0.elapsed().as_secs_f64(),
        a.output.display()
    );
    Ok(())
}

fn train_q(a: GoalTrainArgs) -> anyhow::Result<()> {
    if a.map.is_empty() {
        bail!("--policy dqn needs --map FILE... (e.g. --map maps/open.toml maps/cluttered.toml)");
    }
    let mut cfg: DqnConfig = read_config(a.config.as_ref())?;
    if let Some(s) = a.seed {
        cfg.seed = s;
    }
    if let Some(s) = a.steps {
        cfg.steps = s;
    }
    cfg.validate()?;
    let maps: Vec<Arc<GoalMap>> = a
        .map
        .iter()
        .map(|p| load_map(p))
        .collect::<Result<_, _>>()?;
    prepare_output(&a.output, a.force)?;
    write_json(&a.output.join("config.json"), &cfg)?;
    let pb = bar(cfg.steps as u64, "steps");
    let t0 = std::time::Instant::now();
    let out = train_dqn(
        &maps,
        &cfg,
        |s| pb.set_position(s as u64),
        |p| {
            pb.set_message(format!(
                "eval success {:.0}%, distance {:.2} m",
                100.0 * p.summary.success_rate,
                p.summary.distance_mean
            ));
        },
    )?;
    pb.finish_and_clear();
    let secs = t0.elapsed().as_secs_f64();
    // model.safetensors: the best evaluation point; final.safetensors: the last weights.
    out.best
        .1
        .save(&a.output.join(socnav_records::names::run::MODEL))?;
    out.controller.save(&a.output.join("final.safetensors"))?;
    if let Some(m) = &a.save_model {
        out.best.1.save(m)?;
    }
    write_text(&a.output.join("curve.csv"), &to::curve_csv(&out.curve))?;
    write_text(
        &a.output.join(socnav_records::names::eval::EPISODES_CSV),
        &to::train_episodes_csv(&out.episodes),
    )?;
    let pts = |f: fn(&Summary) -> f64| {
        out.curve
            .iter()
            .map(|p| (p.steps as f64, f(&p.summary)))
            .collect::<Vec<_>>()
    };
    write_text(
        &a.output.join("fig5a_distance_to_goal.svg"),
        &line_chart(
            "Distance travelled to reach the goal (greedy evaluation, successful runs)",
            "training steps",
            "distance (m)",
            &[Series {
                label: "DQN",
                color: "blue",
                points: pts(|s| s.distance_mean),
            }],
        ),
    )?;
    // Collision-free distance smoothed over the last 5 points (the paper's "smoothened").
    let raw = pts(|s| s.collision_free_distance_mean);
    let smooth = to::trailing_mean(&raw, 5);
    write_text(
        &a.output.join("fig5b_collision_free_distance.svg"),
        &line_chart(
            "Distance travelled without collision",
            "training steps",
            "distance (m)",
            &[
                Series {
                    label: "raw",
                    color: "#aac",
                    points: raw,
                },
                Series {
                    label: "smoothed (5)",
                    color: "blue",
                    points: smooth,
                },
            ],
        ),
    )?;
    let last = out.curve.last().map(|p| p.summary.clone());
    write_json(
        &a.output.join(socnav_records::names::eval::METRICS_JSON),
        &serde_json::json!({
            "policy": "dqn", "steps": cfg.steps, "episodes": out.episodes.len(), "seconds": secs,
            "best_steps": out.best.0,
            "steps_per_second": cfg.steps as f64 / secs.max(1e-9),
            "maps": a.map.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "final_eval": last,
        }),
    )?;
    if let Some(s) = last {
        println!(
            "DQN: {} steps, {} episodes in {secs:.0} s ({:.0} steps/s); last greedy evaluation: success {:.0}%, distance {:.2} m; wrote {}",
            cfg.steps,
            out.episodes.len(),
            cfg.steps as f64 / secs.max(1e-9),
            100.0 * s.success_rate,
            s.distance_mean,
            a.output.display()
        );
    }
    Ok(())
}
