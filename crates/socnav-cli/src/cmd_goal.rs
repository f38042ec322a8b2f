//! `socnav demos`, `socnav goal eval|check-map|ensemble` and the `socnav goal` dispatch:
//! flags to library calls (`socnav_goal::record_expert`, `socnav_goal_learn::policy`,
//! `socnav_goal_learn::evaluate`), progress bars and printing. Training (`socnav goal
//! train`) is in [`crate::cmd_goal_train`].
#![allow(clippy::print_stdout)]

use crate::cmd_goal_args::{DemosArgs, GoalCommand, GoalEvalArgs};
use crate::goal_common::{expert_params, layout, load_map, policy_error};
use crate::progress::bar;
use anyhow::{Context, bail};
use socnav_goal::{ExpertParams, ExpertRecording, GoalMap, GoalOutcome};
use socnav_goal_learn::evaluate;

/// `socnav demos`.
pub fn demos(args: DemosArgs) -> anyhow::Result<()> {
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let map = load_map(&args.map)?;
    let recording = ExpertRecording {
        map: &map,
        episodes: args.episodes,
        seed: args.seed,
        layout: &layout(args.layout),
        keep_failures: args.keep_failures,
        params: expert_params(&args.expert)?,
    };
    let pb = bar(u64::from(args.episodes), "episodes");
    let r = socnav_goal::record_expert(&recording, &args.output, || pb.inc(1))?;
    pb.finish_and_clear();
    println!(
        "expert on `{}`: reached the goal in {}/{} episodes; wrote {} episodes to {}",
        map.name,
        r.reached,
        args.episodes,
        r.written,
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
            let e = socnav_goal_learn::load_ensemble(&models).map_err(policy_error)?;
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

fn eval(a: GoalEvalArgs) -> anyhow::Result<()> {
    if a.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let map = load_map(&a.map)?;
    // Several models make an ensemble (or are refused) before the expert flags are read.
    let expert = if a.model.len() > 1 {
        ExpertParams::default()
    } else {
        expert_params(&a.expert)?
    };
    let mut c = socnav_goal_learn::controller_of_models(a.policy.into(), &a.model, &map, expert)
        .map_err(policy_error)?;
    let pb = bar(a.episodes, "episodes");
    let (results, s) = evaluate(&map, a.seed, a.episodes, c.as_mut(), |_| pb.inc(1));
    pb.finish_and_clear();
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
        return Ok(());
    }
    let pct = |r: f64, ci: [f64; 2]| {
        format!(
            "{:.1}% [{:.1}, {:.1}]",
            100.0 * r,
            100.0 * ci[0],
            100.0 * ci[1]
        )
    };
    println!(
        "{:?} on `{}`, {} episodes: success {}, collision {}, timeout {} (95 % Wilson intervals), distance {:.2} +/- {:.2} m",
        a.policy,
        map.name,
        s.episodes,
        pct(s.success_rate, s.success_rate_ci),
        pct(s.collision_rate, s.collision_rate_ci),
        pct(s.timeout_rate, s.timeout_rate_ci),
        s.distance_mean,
        s.distance_std
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cmd_goal_args::{
        ExpertArgs, GoalExperimentArgs, GoalPolicy, GoalTrainArgs, LayoutName, PredictionName,
    };
    use crate::cmd_goal_train::train;
    use socnav_goal::Demos;
    use socnav_goal::SensorLayout;
    use std::path::Path;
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
            dagger_config: None,
            dagger_rounds: Some(0),
            dagger_episodes: Some(1),
            dagger_keep_best: false,
            dagger_consequence_weight: None,
            dagger_consequence_hold: None,
            dagger_consequence_horizon: None,
            dagger_consequence_relabel: false,
            dagger_consequence_learner: false,
            dagger_members: None,
            dagger_solo_rounds: None,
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
            dagger_members: Some(2),
            ..train_args(GoalPolicy::Sl, "sl2")
        });
        assert!(
            e.contains("--dagger-members 2 needs --dagger-rounds"),
            "{e}"
        );
        let e = refusal(GoalTrainArgs {
            dagger_solo_rounds: Some(1),
            dagger_rounds: Some(1),
            ..train_args(GoalPolicy::Sl, "sl2")
        });
        assert!(
            e.contains("--dagger-solo-rounds 1 needs --dagger-members > 1"),
            "{e}"
        );
        train(GoalTrainArgs {
            dagger_members: Some(2),
            dagger_rounds: Some(1),
            dagger_consequence_weight: Some(20.0),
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
