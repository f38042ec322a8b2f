//! `socnav goal train --policy sl|dqn`: the supervised regressor (demonstrations, DAgger
//! rounds, RMSE, the paper's figs. 3-4 on a held-out demonstration and on a run it drives)
//! and the DQN (learning curves, the paper's fig. 5); both write a run directory and
//! optionally the model to `--save-model`.
#![allow(clippy::print_stdout)]

use crate::cmd_goal::{expert_params, load_map, write_text};
use crate::cmd_goal_args::{GoalPolicy, GoalTrainArgs};
use crate::cmd_goal_sl_figs::{
    driven_csv, driven_pairs, test_episode_pairs, write_command_figures,
};
use crate::cmd_goal_svg::{Series, line_chart};
use crate::progress::bar;
use anyhow::{Context, bail};
use socnav_eval::report::write_json;
use socnav_goal::{Demos, Expert, GoalMap, GoalOutcome};
use socnav_goal_learn::{
    Consequences, DaggerConfig, DaggerLog, DqnConfig, SlConfig, SlEnsemble, Summary, dagger,
    demo_episodes, drive_and_label, train_dqn, train_sl,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Scenarios tried for the run the regressor drives after training: the first evaluation
/// seeds, in order; the figure shows the first one it finishes (or the last tried).
const DRIVEN_RUN_SEEDS: std::ops::Range<u64> = 1_000_000..1_000_010;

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

fn train_supervised(a: GoalTrainArgs) -> anyhow::Result<()> {
    if a.demos.is_empty() {
        bail!(
            "--policy sl needs --demos FILE... (record them with `socnav demos` or `socnav play`)"
        );
    }
    if a.dagger_rounds > 0 && a.dagger_episodes == 0 {
        bail!("--dagger-episodes must be at least 1 with --dagger-rounds");
    }
    if a.dagger_members != 1 && a.dagger_rounds == 0 {
        bail!(
            "--dagger-members {} needs --dagger-rounds > 0 (to combine models trained apart, use `socnav goal ensemble`)",
            a.dagger_members
        );
    }
    if a.dagger_solo_rounds > 0 && a.dagger_members == 1 {
        bail!(
            "--dagger-solo-rounds {} needs --dagger-members > 1 (a single regressor always drives alone)",
            a.dagger_solo_rounds
        );
    }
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
    let outs = if a.dagger_rounds == 0 {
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
        let pb = bar(a.dagger_rounds as u64, "DAgger rounds");
        let params = expert_params(&a.expert)?;
        let (outs, log) = dagger(
            episodes,
            &scales,
            &maps,
            DaggerConfig {
                rounds: a.dagger_rounds,
                episodes: a.dagger_episodes,
                expert: params,
                keep_best: a.dagger_keep_best,
                consequences: (a.dagger_consequence_weight != 0.0).then_some(Consequences {
                    weight: a.dagger_consequence_weight,
                    hold: a.dagger_consequence_hold,
                    horizon: a.dagger_consequence_horizon,
                    relabel: a.dagger_consequence_relabel,
                    learner_continues: a.dagger_consequence_learner,
                }),
                members: a.dagger_members,
                solo_rounds: a.dagger_solo_rounds,
            },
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
    let mut driven = None;
    let mut tried = Vec::new();
    if let Some(path) = a.map.first() {
        let map = load_map(path)?;
        let mut learner = model.clone();
        let mut expert = Expert::new(&map, expert_params(&a.expert)?);
        for seed in DRIVEN_RUN_SEEDS {
            let (frames, outcome) = drive_and_label(&mut learner, &mut expert, &map, seed);
            tried.push(serde_json::json!({"seed": seed, "outcome": format!("{outcome:?}")}));
            driven = Some((seed, outcome, driven_pairs(&frames)));
            if outcome == GoalOutcome::Reached {
                break;
            }
        }
    }
    let metrics = serde_json::json!({
        "driven_run": driven.as_ref().map(|(seed, outcome, pairs)| serde_json::json!({
            "map": a.map[0].display().to_string(), "seed": seed,
            "outcome": format!("{outcome:?}"), "steps": pairs.len(), "tried": tried,
        })),
        "policy": "sl",
        "rmse_v": out.rmse_v, "rmse_omega": out.rmse_omega,
        "train_rmse_v": out.train_rmse.0, "train_rmse_omega": out.train_rmse.1,
        "train_frames": out.frames.0, "test_frames": out.frames.1,
        "demo_files": a.demos.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "dagger_maps": a.map.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "dagger_episodes_per_map": a.dagger_episodes,
        "dagger_consequences": (a.dagger_consequence_weight != 0.0).then(|| serde_json::json!({
            "weight": a.dagger_consequence_weight,
            "hold_seconds": a.dagger_consequence_hold,
            "horizon_seconds": a.dagger_consequence_horizon,
            "relabel": a.dagger_consequence_relabel,
            "learner_continues": a.dagger_consequence_learner,
        })),
        "dagger_rounds": rounds.rounds,
        "dagger_last_success": rounds.last_success,
        "dagger_kept": rounds.kept,
        "dagger_members": a.dagger_members,
        "dagger_solo_rounds": a.dagger_solo_rounds,
        "members": outs.iter().enumerate().map(|(k, o)| serde_json::json!({
            "seed": cfg.seed.wrapping_add(k as u64), "rmse_v": o.rmse_v, "rmse_omega": o.rmse_omega,
        })).collect::<Vec<_>>(),
        "seconds": t0.elapsed().as_secs_f64(),
    });
    write_json(
        &a.output.join(socnav_records::names::eval::METRICS_JSON),
        &metrics,
    )?;
    let mut csv = String::from("episode,step,v,v_pred,omega,omega_pred\n");
    for r in &out.test_predictions {
        csv.push_str(&format!(
            "{},{},{},{},{},{}\n",
            r.episode, r.step, r.v, r.v_pred, r.omega, r.omega_pred
        ));
    }
    write_text(&a.output.join("test_predictions.csv"), &csv)?;
    let losses: String = std::iter::once("epoch,loss\n".to_string())
        .chain(
            out.losses
                .iter()
                .enumerate()
                .map(|(i, l)| format!("{i},{l}\n")),
        )
        .collect();
    write_text(&a.output.join("losses.csv"), &losses)?;
    // Paper figs. 3-4: a held-out demonstration (the expert drove) and a run the
    // regressor drives itself (the expert labels the states it visits).
    let test_pairs = test_episode_pairs(&out.test_predictions);
    if !test_pairs.is_empty() {
        write_command_figures(
            &a.output,
            "fig",
            "on a held-out demonstration",
            ("demonstrated", "predicted"),
            &test_pairs,
        )?;
    }
    if let Some((seed, outcome, pairs)) = &driven {
        write_command_figures(
            &a.output,
            "fig_driven",
            &format!("on a run the regressor drives (seed {seed}, {outcome:?})"),
            ("expert (label)", "regressor (executed)"),
            pairs,
        )?;
        write_text(&a.output.join("driven_run.csv"), &driven_csv(pairs))?;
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
    let mut csv = String::from(
        "steps,episodes,epsilon,success_rate,collision_rate,timeout_rate,distance_mean,distance_std,collision_free_distance_mean\n",
    );
    for p in &out.curve {
        let s = &p.summary;
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}\n",
            p.steps,
            p.episodes,
            p.epsilon,
            s.success_rate,
            s.collision_rate,
            s.timeout_rate,
            s.distance_mean,
            s.distance_std,
            s.collision_free_distance_mean
        ));
    }
    write_text(&a.output.join("curve.csv"), &csv)?;
    let mut eps = String::from("episode,steps,map,outcome,distance,return\n");
    for e in &out.episodes {
        eps.push_str(&format!(
            "{},{},{},{:?},{},{}\n",
            e.episode, e.steps, e.map, e.outcome, e.distance, e.return_
        ));
    }
    write_text(
        &a.output.join(socnav_records::names::eval::EPISODES_CSV),
        &eps,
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
    let smooth: Vec<(f64, f64)> = raw
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (
                p.0,
                raw[i.saturating_sub(4)..=i]
                    .iter()
                    .map(|q| q.1)
                    .sum::<f64>()
                    / (i - i.saturating_sub(4) + 1) as f64,
            )
        })
        .collect();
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
