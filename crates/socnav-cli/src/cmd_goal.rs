//! `socnav demos`, `socnav goal eval|check-map|ensemble` and the `socnav goal` dispatch:
//! flags to library calls (`socnav_goal::record_expert`, `socnav_goal_learn::policy`,
//! `socnav_goal_learn::evaluate`), progress bars and printing; and `socnav experiment
//! goal-seeking`, the paper's comparison (III.C): the flags are a
//! `socnav_goal_learn::ExperimentRequest`, one call of
//! `socnav_goal_learn::run_goal_experiment` writes its files and report. Training
//! (`socnav goal train`) is in [`crate::cmd_goal_train`].
#![allow(clippy::print_stdout)]

use crate::cmd_goal_args::{DemosArgs, GoalCommand, GoalEvalArgs};
use crate::goal_common::{expert_params, load_map, policy_error};
use crate::progress::bar;
use anyhow::{Context, bail};
use socnav_goal::{ExpertParams, ExpertRecording, GoalMap, GoalOutcome};
use socnav_goal_learn::{
    ExperimentRequest, ExperimentRunError, evaluate, failure_line, run_goal_experiment,
};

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
        layout: &args.layout.layout(),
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
    let mut c = socnav_goal_learn::controller_of_models(a.policy, &a.model, &map, expert)
        .map_err(policy_error)?;
    let pb = bar(a.episodes, "episodes");
    let (results, s) = match &a.log_episodes {
        Some(log) => {
            let policy = a.policy.name();
            let run = socnav_goal_learn::evaluate_logged(
                &map,
                a.seed,
                a.episodes,
                c.as_mut(),
                policy,
                log,
                |_| pb.inc(1),
            )?;
            eprintln!(
                "wrote {} ({} episodes; socnav view shows them)",
                log.display(),
                a.episodes
            );
            run
        }
        None => evaluate(&map, a.seed, a.episodes, c.as_mut(), |_| pb.inc(1)),
    };
    pb.finish_and_clear();
    let failures = results.iter().filter(|r| r.outcome != GoalOutcome::Reached);
    for r in failures.take(a.show_failures) {
        println!("{}", failure_line(r));
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        let (policy, map, n) = (a.policy, &map.name, s.episodes);
        println!("{policy:?} on `{map}`, {n} episodes: {}", s.line());
    }
    Ok(())
}

/// `socnav experiment goal-seeking`.
pub fn goal_seeking(request: ExperimentRequest) -> anyhow::Result<()> {
    let pb = bar(request.total_episodes(), "episodes");
    let result = run_goal_experiment(&request, || pb.inc(1));
    pb.finish_and_clear();
    let (_, report) = result.map_err(|e| match e {
        ExperimentRunError::NoEpisodes => anyhow::anyhow!("--episodes must be at least 1"),
        ExperimentRunError::Policy(e) => policy_error(e),
        e => e.into(),
    })?;
    println!("{report}");
    Ok(())
}
