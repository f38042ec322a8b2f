//! `socnav demos`, `socnav goal eval|check-map` and the `socnav goal` dispatch: scripted
//! demonstrations, controllers by name, evaluating a controller on a map. Training
//! (`socnav goal train`) is in [`crate::cmd_goal_train`].
#![allow(clippy::print_stdout)]

use crate::cmd_goal_args::{
    DemosArgs, ExpertArgs, GoalCommand, GoalEvalArgs, GoalPolicy, LayoutName,
};
use crate::progress::bar;
use anyhow::{Context, bail};
use socnav_eval::report::write_atomic;
use socnav_goal::{
    DemoFrame, DemoHeader, DemoWriter, Expert, ExpertParams, GoalMap, GoalOutcome, GoalWorld,
    MotionPrediction, SensorLayout,
};
use socnav_goal_learn::{DqnController, GoalController, SlEnsemble, Summary, run_episode};
use std::path::Path;
use std::sync::Arc;

/// The layout of a name.
pub fn layout(name: LayoutName) -> SensorLayout {
    match name {
        LayoutName::Front3 => SensorLayout::front3(),
        LayoutName::Around6 => SensorLayout::around6(),
        LayoutName::Fan6 => SensorLayout::fan6(),
        LayoutName::Fan12 => SensorLayout::fan12(),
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
    match params.prediction {
        MotionPrediction::Full => {}
        MotionPrediction::RangeRate => source.push_str(", predicts only the range rate"),
        MotionPrediction::Still => source.push_str(", holds moving obstacles still"),
        MotionPrediction::Simulated => source.push_str(", simulates moving obstacles forward"),
    }
    if params.dynamic_horizon != d.dynamic_horizon {
        source.push_str(&format!(
            ", keeps its gap to moving obstacles for {} s",
            params.dynamic_horizon
        ));
    }
    if params.min_speed != d.min_speed {
        source.push_str(&format!(", never slower than {} m/s", params.min_speed));
    }
    let mut w = DemoWriter::create(output, &demo_header(map, layout, &source))?;
    let mut expert = Expert::new(map, params);
    let pb = bar(episodes as u64, "episodes");
    let (mut written, mut reached) = (0, 0);
    for k in 0..episodes {
        let mut world = GoalWorld::new(Arc::clone(map), seed.wrapping_add(k as u64));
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
                weight: None,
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
pub(crate) fn expert_params(a: &ExpertArgs) -> anyhow::Result<ExpertParams> {
    let p = ExpertParams {
        local: a.local_expert,
        sensed: a.sensed_expert,
        margin: a.expert_margin,
        static_gap: a.expert_static_gap,
        dynamic_gap: a.expert_dynamic_gap,
        min_speed: a.expert_min_speed,
        prediction: a.expert_prediction.into(),
        horizon: a.expert_horizon,
        dynamic_horizon: a.expert_dynamic_horizon,
        v_samples: a.expert_samples.0,
        omega_samples: a.expert_samples.1,
    };
    p.validate().map_err(|(field, e)| match field {
        "v_samples" => anyhow::anyhow!("--expert-samples: v samples {e}"),
        "omega_samples" => anyhow::anyhow!("--expert-samples: omega samples {e}"),
        _ => anyhow::anyhow!("--expert-{} {e}", field.replace('_', "-")),
    })?;
    Ok(p)
}

/// `socnav demos`.
pub fn demos(args: DemosArgs) -> anyhow::Result<()> {
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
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
        GoalCommand::Train(a) => crate::cmd_goal_train::train(a)?,
        GoalCommand::Eval(a) => eval(a)?,
        GoalCommand::Bridge(a) => crate::cmd_goal_bridge::bridge(a)?,
        GoalCommand::Ensemble { models, output } => {
            let e = load_ensemble(&models)?;
            e.save(&output)
                .with_context(|| format!("writing {}", output.display()))?;
            println!("wrote {} ({} members)", output.display(), e.len());
        }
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

/// Writes `text` to `path` atomically.
pub(crate) fn write_text(path: &Path, text: &str) -> anyhow::Result<()> {
    write_atomic(path, |o| o.write_all(text.as_bytes()))
        .with_context(|| format!("writing {}", path.display()))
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
        // A single model or an ensemble file (`socnav goal ensemble`).
        GoalPolicy::Sl => Box::new(SlEnsemble::load(
            model.context("--policy sl needs --model FILE")?,
        )?),
        GoalPolicy::Dqn => Box::new(DqnController::load(
            model.context("--policy dqn needs --model FILE")?,
        )?),
    })
}

/// One ensemble of every member of the model files `models` (each a single model or an
/// ensemble file).
pub(crate) fn load_ensemble(models: &[std::path::PathBuf]) -> anyhow::Result<SlEnsemble> {
    let mut members = Vec::new();
    for m in models {
        let e = SlEnsemble::load(m).with_context(|| format!("--model {}", m.display()))?;
        members.extend(e.into_members());
    }
    SlEnsemble::new(members).context("--model (ensemble)")
}

fn eval(a: GoalEvalArgs) -> anyhow::Result<()> {
    if a.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let map = load_map(&a.map)?;
    let mut c: Box<dyn GoalController> = match (a.policy, a.model.as_slice()) {
        (GoalPolicy::Sl, models) if models.len() > 1 => Box::new(load_ensemble(models)?),
        (GoalPolicy::Dqn | GoalPolicy::Expert, models) if models.len() > 1 => {
            bail!("several --model files make an ensemble of sl models only")
        }
        (policy, models) => controller_with(
            policy,
            models.first().map(|m| m.as_path()),
            &map,
            expert_params(&a.expert)?,
        )?,
    };
    let pb = bar(a.episodes, "episodes");
    let results: Vec<_> = (0..a.episodes)
        .map(|k| {
            pb.inc(1);
            run_episode(&map, a.seed.wrapping_add(k), c.as_mut(), None)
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
            "{:?} on `{}`, {} episodes: success {:.1}% [{:.1}, {:.1}], collision {:.1}% [{:.1}, {:.1}], timeout {:.1}% [{:.1}, {:.1}] (95 % Wilson intervals), distance {:.2} +/- {:.2} m",
            a.policy,
            map.name,
            s.episodes,
            100.0 * s.success_rate,
            100.0 * s.success_rate_ci[0],
            100.0 * s.success_rate_ci[1],
            100.0 * s.collision_rate,
            100.0 * s.collision_rate_ci[0],
            100.0 * s.collision_rate_ci[1],
            100.0 * s.timeout_rate,
            100.0 * s.timeout_rate_ci[0],
            100.0 * s.timeout_rate_ci[1],
            s.distance_mean,
            s.distance_std
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cmd_goal_args::{GoalExperimentArgs, GoalTrainArgs, PredictionName};
    use crate::cmd_goal_train::train;
    use socnav_goal::Demos;
    use std::path::PathBuf;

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
            dagger_consequence_weight: 0.0,
            dagger_consequence_hold: 0.6,
            dagger_consequence_horizon: 1.6,
            dagger_consequence_relabel: false,
            dagger_consequence_learner: false,
            dagger_members: 1,
            dagger_solo_rounds: 0,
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
        // Members trained together: one model file with both, each member's RMSE recorded;
        // without DAgger rounds the flag is refused.
        let refusal = |a: GoalTrainArgs| train(a).unwrap_err().to_string();
        let e = refusal(GoalTrainArgs {
            dagger_members: 2,
            ..train_args(GoalPolicy::Sl, "sl2")
        });
        assert!(
            e.contains("--dagger-members 2 needs --dagger-rounds"),
            "{e}"
        );
        let e = refusal(GoalTrainArgs {
            dagger_solo_rounds: 1,
            dagger_rounds: 1,
            ..train_args(GoalPolicy::Sl, "sl2")
        });
        assert!(
            e.contains("--dagger-solo-rounds 1 needs --dagger-members > 1"),
            "{e}"
        );
        train(GoalTrainArgs {
            dagger_members: 2,
            dagger_rounds: 1,
            dagger_consequence_weight: 20.0,
            dagger_consequence_learner: true,
            force: true,
            ..train_args(GoalPolicy::Sl, "sl2")
        })
        .unwrap();
        let pair = socnav_goal_learn::SlEnsemble::load(&dir.join("sl2/model.safetensors")).unwrap();
        assert_eq!(pair.len(), 2);
        let metrics: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("sl2/metrics.json")).unwrap())
                .unwrap();
        assert_eq!(metrics["members"].as_array().map(Vec::len), Some(2));
        assert_eq!(metrics["dagger_consequences"]["learner_continues"], true);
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
    fn episode_seeds_wrap_past_the_largest_seed_instead_of_overflowing() {
        let out =
            std::env::temp_dir().join(format!("socnav-cli-wrap-{}.jsonl", std::process::id()));
        demos(DemosArgs {
            map: root().join("maps/open.toml"),
            episodes: 2,
            output: out.clone(),
            seed: u64::MAX,
            layout: LayoutName::Fan6,
            keep_failures: true,
            expert: ExpertArgs::default(),
        })
        .unwrap();
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.lines().count() > 2, "{text}");
        let _ = std::fs::remove_file(&out);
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
                expert_prediction: PredictionName::RangeRate,
                ..ExpertArgs::default()
            },
        })
        .unwrap();
        let d = Demos::load(&out).unwrap();
        assert_eq!(
            d.header.source,
            "expert (margin 0.15 m, static gap 0.2 m, dynamic gap 0.6 m), \
             predicts only the range rate"
        );
        assert_eq!(d.header.layout, SensorLayout::ring12());
        assert_eq!(d.frames[0].observation.readings.len(), 12);
        let _ = std::fs::remove_file(&out);
    }
}
