//! `socnav train`: resolve the configs, guard the output directory, run the trainer with a
//! progress bar.

use crate::cli::TrainArgs;
use crate::train_bar::TrainBar;
use anyhow::{Context, Result, bail};
use socnav_learn::TrainConfigError;
use socnav_learn::{NewRunError, NewRunSettings, TrainRun};
use socnav_sim::Phase;

/// The library's refusal of an unused `--weights` / `--order` in the words of the flags.
fn reward_flag_error(e: TrainConfigError) -> anyhow::Error {
    match e {
        TrainConfigError::UnusedOverride {
            field,
            trains_on: source,
            needs,
        } => {
            let flag = if field == "reward.weights" {
                "--weights"
            } else {
                "--order"
            };
            anyhow::anyhow!(
                "{flag} is used by the {needs} reward only, and this run trains on {source}: \
                 add --reward {needs} (or set [reward] source = \"{needs}\"), or drop {flag}"
            )
        }
        other => other.into(),
    }
}

/// Runs `socnav train`.
pub fn run(args: TrainArgs) -> Result<()> {
    let settings = NewRunSettings {
        config: args.config.clone(),
        quick: args.quick,
        overrides: args.overrides.clone(),
        env_config: args.env.env_config.is_some(),
        env_overrides: args.env.overrides_given(),
        force: args.force,
    };
    let dir = &args.output;
    if args.resume {
        if let Err(e) = settings.check_resume() {
            let flags: Vec<String> = e.ignored.iter().map(|s| flag(s.name())).collect();
            bail!(
                "--resume continues the run with its own config.toml and env.toml, so {} would \
                 be ignored: drop {}, or start a new run in another --output (only --extend-to \
                 changes a resumed run)",
                flags.join(", "),
                if flags.len() == 1 { "it" } else { "them" }
            );
        }
        if args.from_model {
            return resume_from_model(&args);
        }
        let run =
            TrainRun::resumable(dir, args.extend_to).with_context(|| match args.extend_to {
                Some(n) => format!("--resume --extend-to {n}"),
                None => "--resume".to_string(),
            })?;
        return train(run, true);
    }
    let config = settings.train_config().map_err(|e| match e {
        NewRunError::Load(e) => anyhow::Error::new(e).context("loading --config"),
        NewRunError::Overrides(e) => reward_flag_error(e),
        e => e.into(),
    })?;
    let env = args.env.resolve(Phase::Train)?;
    train(TrainRun::start(dir, config, env, args.force)?, false)
}

/// The flag of a setting's snake_case name (`env_config` -> `--env-config`).
fn flag(name: &str) -> String {
    format!("--{}", name.replace('_', "-"))
}

/// `--resume --from-model`: rebuild the lost checkpoint, then resume as usual.
fn resume_from_model(args: &TrainArgs) -> Result<()> {
    let dir = &args.output;
    if dir.join(socnav_records::names::run::CHECKPOINT).exists() {
        bail!(
            "--from-model: {} still has its checkpoint.safetensors, which continues the run \
             exactly: drop --from-model",
            dir.display()
        );
    }
    // The run from its own configs, `--extend-to` named in its errors.
    let run = TrainRun::existing(dir, args.extend_to).with_context(|| match args.extend_to {
        Some(n) => format!("--extend-to {n}"),
        None => format!(
            "reading the run's config.toml and env.toml in {}",
            dir.display()
        ),
    })?;
    let mut bar = TrainBar::new();
    let summary = run
        .rebuild_checkpoint(args.refill_episodes, &mut bar)
        .with_context(|| format!("rebuilding the checkpoint of {}", dir.display()))?;
    bar.pb.finish_and_clear();
    eprintln!(
        "rebuilt {}/checkpoint.safetensors at RL episode {} ({} samples in memory)",
        dir.display(),
        summary.episode,
        summary.memory
    );
    train(run, true)
}

/// Trains `run` with a progress bar and prints the summary.
pub fn train(run: TrainRun, resume: bool) -> Result<()> {
    let mut bar = TrainBar::new();
    TrainBar::started(&run);
    let summary = run.run(resume, &mut bar)?;
    bar.finished(&run, &summary);
    Ok(())
}
