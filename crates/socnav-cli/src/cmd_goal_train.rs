//! `socnav goal train --policy sl|dqn` / `--recipe FILE`: the flags over the recipe as a
//! `socnav_goal_learn::GoalTrainRequest` (merged by `socnav_goal_learn::train_recipe`),
//! one call of `socnav_goal_learn::train_goal` (settings files, training, the run
//! directory with its files and figures are the library's), a progress bar fed by its
//! events, its errors in the words of the flags, and the summary printed.
#![allow(clippy::print_stdout)]

use crate::cmd_goal_args::GoalTrainArgs;
use crate::goal_common::expert_error;
use crate::progress::bar;
use anyhow::{Context, bail};
use indicatif::ProgressBar;
use socnav_goal_learn::{
    GoalRecipe, GoalTrainError, GoalTrainRequest, LearnError, PolicyKind, RecipeError,
    RecipePolicy, RunFileError, TrainEvent, TrainInputs, TrainStage, train_goal, train_recipe,
};

/// `socnav goal train`.
pub(crate) fn train(a: GoalTrainArgs) -> anyhow::Result<()> {
    let request = request(&a)?;
    let mut pb: Option<ProgressBar> = None;
    let result = train_goal(&request, |e| progress(&mut pb, e));
    if let Some(b) = pb {
        b.finish_and_clear();
    }
    if let Some(line) = result.map_err(train_error)?.line() {
        println!("{line}; wrote {}", a.output.display());
    }
    Ok(())
}

/// The flags as a request over the recipe, if one is given (merged by
/// `socnav_goal_learn::train_recipe`; the values are checked by `train_goal`).
fn request(a: &GoalTrainArgs) -> anyhow::Result<GoalTrainRequest> {
    let policy = match a.policy {
        Some(PolicyKind::Expert) => {
            bail!("the expert is scripted: nothing to train (use it with `socnav demos`)")
        }
        Some(PolicyKind::Sl) => Some(RecipePolicy::Sl),
        Some(PolicyKind::Dqn) => Some(RecipePolicy::Dqn),
        None => None,
    };
    let inputs = TrainInputs {
        policy,
        demos: a.demos.clone(),
        maps: a.map.clone(),
        config: a.config.clone(),
        seed: a.seed,
        epochs: a.epochs,
        steps: a.steps,
        dagger_config: a.dagger_config.clone(),
        dagger: a.dagger,
        expert: a.expert.settings(),
    };
    let recipe = match &a.recipe {
        Some(path) => Some((path.as_path(), GoalRecipe::load(path).context("--recipe")?)),
        None => None,
    };
    let recipe =
        train_recipe(recipe.as_ref().map(|(p, r)| (*p, r)), inputs).map_err(|e| match e {
            RecipeError::PolicyMismatch {
                path,
                recipe,
                given,
            } => {
                anyhow::anyhow!("--policy {given}: the --recipe {path} trains {recipe}")
            }
            e => anyhow::Error::new(e).context("--recipe"),
        })?;
    Ok(GoalTrainRequest {
        recipe,
        output: a.output.clone(),
        save_model: a.save_model.clone(),
        force: a.force,
    })
}

/// One bar per run: epochs, DAgger rounds or steps.
fn progress(pb: &mut Option<ProgressBar>, e: TrainEvent<'_>) {
    match (e, pb.as_ref()) {
        (TrainEvent::Started { stage, total }, _) => {
            let unit = match stage {
                TrainStage::Epochs => "epochs",
                TrainStage::DaggerRounds => "DAgger rounds",
                TrainStage::Steps => "steps",
            };
            *pb = Some(bar(total, unit));
        }
        (TrainEvent::Epoch { loss }, Some(b)) => {
            b.set_message(format!("loss {loss:.4}"));
            b.inc(1);
        }
        (TrainEvent::Round(r), Some(b)) => {
            b.set_message(format!(
                "regressor reached the goal in {:.0}% of round {}",
                100.0 * r.success_rate,
                r.round
            ));
            b.inc(1);
        }
        (TrainEvent::Steps(s), Some(b)) => b.set_position(s as u64),
        (TrainEvent::Evaluation(p), Some(b)) => b.set_message(format!(
            "eval success {:.0}%, distance {:.2} m",
            100.0 * p.summary.success_rate,
            p.summary.distance_mean
        )),
        (TrainEvent::Trained, Some(b)) => b.finish_and_clear(),
        _ => {}
    }
}

/// A training error in the words of the command line (naming the flags).
fn train_error(e: GoalTrainError) -> anyhow::Error {
    match e {
        GoalTrainError::NoDemos => anyhow::anyhow!(
            "--policy sl needs --demos FILE... (record them with `socnav demos` or `socnav play`)"
        ),
        GoalTrainError::NoMaps => anyhow::anyhow!(
            "--policy dqn needs --map FILE... (e.g. --map maps/open.toml maps/cluttered.toml)"
        ),
        GoalTrainError::DaggerWithoutMaps => anyhow::anyhow!(
            "--dagger-rounds needs --map FILE... (the maps the expert labels states on)"
        ),
        e @ GoalTrainError::Dagger { .. } => dagger_error(e),
        GoalTrainError::Expert { field, problem } => expert_error(field, &problem),
        GoalTrainError::File(RunFileError::NotEmpty { path }) => {
            anyhow::anyhow!("output directory {path} is not empty (use --force to overwrite it)")
        }
        e => e.into(),
    }
}

/// A DAgger settings error naming the flags where a flag combination is wrong.
fn dagger_error(e: GoalTrainError) -> anyhow::Error {
    if let GoalTrainError::Dagger {
        error: LearnError::Config { field, .. },
        settings: d,
        ..
    } = &e
    {
        match *field {
            "dagger_episodes" => {
                return anyhow::anyhow!(
                    "--dagger-episodes must be at least 1 with --dagger-rounds"
                );
            }
            "dagger_members" if d.dagger_rounds == 0 => {
                return anyhow::anyhow!(
                    "--dagger-members {} needs --dagger-rounds > 0 (to combine models trained apart, use `socnav goal ensemble`)",
                    d.dagger_members
                );
            }
            "dagger_solo_rounds" if d.dagger_members == 1 => {
                return anyhow::anyhow!(
                    "--dagger-solo-rounds {} needs --dagger-members > 1 (a single regressor always drives alone)",
                    d.dagger_solo_rounds
                );
            }
            _ => {}
        }
    }
    e.into()
}
