//! `socnav demos`, `socnav goal train|eval|check-map`: scripted demonstrations, training
//! the supervised regressor and the DQN, evaluating a controller on a map.
#![allow(clippy::print_stdout)]

use crate::cmd_goal_args::{
    DemosArgs, ExpertArgs, GoalCommand, GoalEvalArgs, GoalPolicy, GoalTrainArgs, LayoutName,
};
use crate::cmd_goal_sl_figs::{
    driven_csv, driven_pairs, test_episode_pairs, write_command_figures,
};
use crate::cmd_goal_svg::{Series, line_chart};
use crate::progress::bar;
use anyhow::{Context, bail};
use socnav_eval::report::{write_atomic, write_json};
use socnav_goal::{
    DemoFrame, DemoHeader, DemoWriter, Demos, Expert, ExpertParams, GoalMap, GoalOutcome,
    GoalWorld, SensorLayout,
};
use socnav_goal_learn::{
    DaggerConfig, DaggerLog, DqnConfig, DqnController, GoalController, SlConfig, SlController,
    Summary, dagger, demo_episodes, drive_and_label, run_episode, train_dqn, train_sl,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Scenarios tried for the run the regressor drives after training: the first evaluation
/// seeds, in order; the figure shows the first one it finishes (or the last tried).
const DRIVEN_RUN_SEEDS: std::ops::Range<u64> = 1_000_000..1_000_010;

/// The layout of a name.
pub fn layout(name: LayoutName) -> SensorLayout {
    match name {
        LayoutName::Front3 => SensorLayout::front3(),
        LayoutName::Around6 => SensorLayout::around6(),
        LayoutName::Fan6 => SensorLayout::fan6(),
        LayoutName::Ring12 => SensorLayout::ring12(),
    }
}

/// Loads and validates a map.
pub fn load_map(path: &Path) -> anyhow::Result<Arc<GoalMap>> {
    Ok(Arc::new(GoalMap::load(path)?))
}

/// The demonstration header for a map and layout.
pub fn demo_header(map: &GoalMap, layout: &SensorLayout, source: &str) -> DemoHeader {
    DemoHeader {
        format: socnav_goal::demos::DEMO_FORMAT.into(),
        version: 1,
        map: map.name.clone(),
        layout: layout.clone(),
        distance_scale: socnav_goal::distance_scale(map),
        v_max: map.robot.v_max,
        omega_max: map.robot.omega_max,
        source: source.into(),
    }
}

/// Records expert episodes; returns (episodes written, episodes reached).
pub fn record_expert(
    map: &Arc<GoalMap>,
    episodes: u32,
    seed: u64,
    layout: &SensorLayout,
    keep_failures: bool,
    params: ExpertParams,
    output: &Path,
) -> anyhow::Result<(u32, u32)> {
    let kind = if params.sensed {
        "expert-sensed"
    } else if params.local {
        "expert-local"
    } else {
        "expert"
    };
    let d = ExpertParams::default();
    let mut source = if (params.margin, params.static_gap, params.dynamic_gap)
        == (d.margin, d.static_gap, d.dynamic_gap)
    {
        kind.to_string()
    } else {
        format!(
            "{kind} (margin {} m, static gap {} m, dynamic gap {} m)",
            params.margin, params.static_gap, params.dynamic_gap
        )
    };
    if params.min_speed != d.min_speed {
        source.push_str(&format!(", never slower than {} m/s", params.min_speed));
    }
    let mut w = DemoWriter::create(output, &demo_header(map, layout, &source))?;
    let mut expert = Expert::new(map, params);
    let pb = bar(episodes as u64, "episodes");
    let (mut written, mut reached) = (0, 0);
    for k in 0..episodes {
        let mut world = GoalWorld::new(Arc::clone(map), seed + k as u64);
        expert.reset(&world);
        let mut frames = Vec::new();
        while !world.outcome.is_terminal() {
            let observation = world.observe(layout);
            let cmd = expert.act(&world);
            let info = world.step(cmd);
            frames.push(DemoFrame {
                episode: written,
                step: frames.len() as u32,
                observation,
                v: info.command.v,
                omega: info.command.omega,
                outcome: info.outcome,
                executed: None,
            });
        }
        let ok = world.outcome == GoalOutcome::Reached;
        reached += u32::from(ok);
        if ok || keep_failures {
            for f in &frames {
                w.frame(f)?;
            }
            written += 1;
        }
        pb.inc(1);
    }
    w.flush()?;
    pb.finish_and_clear();
    Ok((written, reached))
}

/// The expert settings of the command line, checked.
fn expert_params(a: &ExpertArgs) -> anyhow::Result<ExpertParams> {
    let p = ExpertParams {
        local: a.local_expert,
        sensed: a.sensed_expert,
        margin: a.expert_margin,
        static_gap: a.expert_static_gap,
        dynamic_gap: a.expert_dynamic_gap,
        min_speed: a.expert_min_speed,
        ..ExpertParams::default()
    };
    p.validate()
        .map_err(|(field, e)| anyhow::anyhow!("--expert-{} {e}", field.replace('_', "-")))?;
    Ok(p)
}

/// `socnav demos`.
pub fn demos(args: DemosArgs) -> anyhow::Result<()> {
    let map = load_map(&args.map)?;
    let l = layout(args.layout);
    let params = expert_params(&args.expert)?;
    let (written, reached) = record_expert(
        &map,
        args.episodes,
        args.seed,
        &l,
        args.keep_failures,
        params,
        &args.output,
    )?;
    println!(
        "expert on `{}`: reached the goal in {reached}/{} episodes; wrote {written} episodes to {}",
        map.name,
        args.episodes,
        args.output.display()
    );
    Ok(())
}

/// `socnav goal ...`.
pub fn goal(cmd: GoalCommand) -> anyhow::Result<std::process::ExitCode> {
    match cmd {
        GoalCommand::Train(a) => train(a)?,
        GoalCommand::Eval(a) => eval(a)?,
        GoalCommand::Bridge(a) => crate::cmd_goal_bridge::bridge(a)?,
        GoalCommand::CheckMap { files } => {
            let mut bad = 0;
            for f in &files {
                match GoalMap::load(f) {
                    Ok(m) => println!(
                        "ok    {} ({}: {} polygons, {} dynamic obstacles)",
                        f.display(),
                        m.name,
                        m.polygons.len(),
                        m.dynamic_count()
                    ),
                    Err(e) => {
                        bad += 1;
                        println!("error {e}");
                    }
                }
            }
            if bad > 0 {
                return Ok(std::process::ExitCode::from(1));
            }
        }
    }
    Ok(std::process::ExitCode::SUCCESS)
}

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

pub(crate) fn write_text(path: &Path, text: &str) -> anyhow::Result<()> {
    write_atomic(path, |o| o.write_all(text.as_bytes()))
        .with_context(|| format!("writing {}", path.display()))
}

fn train(a: GoalTrainArgs) -> anyhow::Result<()> {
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
    let out = if a.dagger_rounds == 0 {
        let pb = bar(cfg.epochs as u64, "epochs");
        let out = train_sl(&demos, &cfg, |_, loss| {
            pb.set_message(format!("loss {loss:.4}"));
            pb.inc(1);
        })?;
        pb.finish_and_clear();
        out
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
        let (out, log) = dagger(
            episodes,
            &scales,
            &maps,
            DaggerConfig {
                rounds: a.dagger_rounds,
                episodes: a.dagger_episodes,
                expert: params,
                keep_best: a.dagger_keep_best,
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
        out
    };
    out.controller.save(&a.output.join("model.safetensors"))?;
    if let Some(m) = &a.save_model {
        out.controller.save(m)?;
    }
    // The regressor drives evaluation scenarios on the first map, the expert labels;
    // the first run it finishes is drawn (every run tried is listed in metrics.json).
    let mut driven = None;
    let mut tried = Vec::new();
    if let Some(path) = a.map.first() {
        let map = load_map(path)?;
        let mut learner = out.controller.clone();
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
        "dagger_rounds": rounds.rounds,
        "dagger_last_success": rounds.last_success,
        "dagger_kept": rounds.kept,
        "seconds": t0.elapsed().as_secs_f64(),
    });
    write_json(&a.output.join("metrics.json"), &metrics)?;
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
    out.best.1.save(&a.output.join("model.safetensors"))?;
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
    write_text(&a.output.join("episodes.csv"), &eps)?;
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
        &a.output.join("metrics.json"),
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

/// A controller by policy name (the expert with its default settings).
pub fn controller(
    policy: GoalPolicy,
    model: Option<&Path>,
    map: &GoalMap,
) -> anyhow::Result<Box<dyn GoalController>> {
    controller_with(policy, model, map, ExpertParams::default())
}

/// A controller by policy name; `expert` sets how `GoalPolicy::Expert` drives.
fn controller_with(
    policy: GoalPolicy,
    model: Option<&Path>,
    map: &GoalMap,
    expert: ExpertParams,
) -> anyhow::Result<Box<dyn GoalController>> {
    Ok(match policy {
        GoalPolicy::Expert => Box::new(Expert::new(map, expert)),
        GoalPolicy::Sl => Box::new(SlController::load(
            model.context("--policy sl needs --model FILE")?,
        )?),
        GoalPolicy::Dqn => Box::new(DqnController::load(
            model.context("--policy dqn needs --model FILE")?,
        )?),
    })
}

fn eval(a: GoalEvalArgs) -> anyhow::Result<()> {
    let map = load_map(&a.map)?;
    let mut c = controller_with(
        a.policy,
        a.model.as_deref(),
        &map,
        expert_params(&a.expert)?,
    )?;
    let pb = bar(a.episodes, "episodes");
    let results: Vec<_> = (0..a.episodes)
        .map(|k| {
            pb.inc(1);
            run_episode(&map, a.seed + k, c.as_mut(), None)
        })
        .collect();
    pb.finish_and_clear();
    let s = Summary::of(&results);
    for r in results
        .iter()
        .filter(|r| r.outcome != GoalOutcome::Reached)
        .take(a.show_failures)
    {
        println!(
            "seed {}: {:?} {:?} at ({:.2}, {:.2}), goal ({:.2}, {:.2}), {:.1} m travelled",
            r.seed, r.outcome, r.collider, r.end[0], r.end[1], r.end[2], r.end[3], r.distance
        );
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        println!(
            "{:?} on `{}`, {} episodes: success {:.1}%, collision {:.1}%, timeout {:.1}%, distance {:.2} +/- {:.2} m",
            a.policy,
            map.name,
            s.episodes,
            100.0 * s.success_rate,
            100.0 * s.collision_rate,
            100.0 * s.timeout_rate,
            s.distance_mean,
            s.distance_std
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cmd_goal_args::GoalExperimentArgs;

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    #[test]
    fn demos_train_sl_and_dqn_then_experiment_writes_report() {
        let dir = std::env::temp_dir().join(format!("socnav-cli-goal-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let map = root().join("maps/open.toml");
        let demo = dir.join("demos.jsonl");
        demos(DemosArgs {
            map: map.clone(),
            episodes: 4,
            output: demo.clone(),
            seed: 0,
            layout: LayoutName::Fan6,
            keep_failures: false,
            expert: ExpertArgs::default(),
        })
        .unwrap();
        let train_args = |policy, output: &str| GoalTrainArgs {
            policy,
            demos: vec![demo.clone()],
            map: vec![map.clone()],
            dagger_rounds: 0,
            dagger_episodes: 1,
            dagger_keep_best: false,
            expert: ExpertArgs::default(),
            output: dir.join(output),
            config: None,
            seed: Some(1),
            epochs: Some(2),
            steps: Some(600),
            save_model: None,
            force: false,
        };
        train(train_args(GoalPolicy::Sl, "sl")).unwrap();
        train(train_args(GoalPolicy::Dqn, "dqn")).unwrap();
        for f in [
            "sl/model.safetensors",
            "sl/metrics.json",
            "sl/test_predictions.csv",
            "sl/fig_v.svg",
            "dqn/curve.csv",
            "dqn/fig5a_distance_to_goal.svg",
            "dqn/metrics.json",
            "dqn/model.safetensors",
            "dqn/final.safetensors",
        ] {
            assert!(dir.join(f).is_file(), "{f} missing");
        }
        // A second run into the same directory is refused without --force.
        let e = train(train_args(GoalPolicy::Sl, "sl"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not empty"), "{e}");
        crate::cmd_goal_experiment::goal_seeking(GoalExperimentArgs {
            sl: dir.join("sl/model.safetensors"),
            dqn: dir.join("dqn/model.safetensors"),
            map: vec![map],
            episodes: 3,
            seed: 1_000_000,
            with_expert: true,
            output: dir.join("exp"),
        })
        .unwrap();
        let report = std::fs::read_to_string(dir.join("exp/report.md")).unwrap();
        assert!(
            report.contains("| open | SL |") && report.contains("The paper's finding"),
            "{report}"
        );
        assert!(
            dir.join("exp/fig6_distance.svg").is_file()
                && dir.join("exp/render_open.svg").is_file()
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn check_map_reports_bad_file_with_exit_code_one() {
        let bad =
            std::env::temp_dir().join(format!("socnav-cli-badmap-{}.toml", std::process::id()));
        std::fs::write(&bad, "name = \"x\"\n").unwrap();
        let code = goal(GoalCommand::CheckMap {
            files: vec![root().join("maps/open.toml"), bad.clone()],
        })
        .unwrap();
        assert_eq!(code, std::process::ExitCode::from(1));
        let _ = std::fs::remove_file(&bad);
    }

    #[test]
    fn expert_settings_out_of_range_name_the_flag_and_careful_ones_are_recorded() {
        let bad = ExpertArgs {
            expert_margin: 2.0,
            ..ExpertArgs::default()
        };
        let err = expert_params(&bad).unwrap_err().to_string();
        assert!(err.contains("--expert-margin 2: allowed [0, 1]"), "{err}");
        let bad = ExpertArgs {
            expert_dynamic_gap: f64::NAN,
            ..ExpertArgs::default()
        };
        let err = expert_params(&bad).unwrap_err().to_string();
        assert!(err.contains("--expert-dynamic-gap"), "{err}");
        let bad = ExpertArgs {
            expert_min_speed: -0.1,
            ..ExpertArgs::default()
        };
        let err = expert_params(&bad).unwrap_err().to_string();
        assert!(
            err.contains("--expert-min-speed -0.1: allowed [0, 1]"),
            "{err}"
        );
        let out =
            std::env::temp_dir().join(format!("socnav-cli-careful-{}.jsonl", std::process::id()));
        demos(DemosArgs {
            map: root().join("maps/open.toml"),
            episodes: 1,
            output: out.clone(),
            seed: 0,
            layout: LayoutName::Ring12,
            keep_failures: true,
            expert: ExpertArgs {
                expert_dynamic_gap: 0.6,
                ..ExpertArgs::default()
            },
        })
        .unwrap();
        let d = Demos::load(&out).unwrap();
        assert_eq!(
            d.header.source,
            "expert (margin 0.15 m, static gap 0.2 m, dynamic gap 0.6 m)"
        );
        assert_eq!(d.header.layout, SensorLayout::ring12());
        assert_eq!(d.frames[0].observation.readings.len(), 12);
        let _ = std::fs::remove_file(&out);
    }
}
