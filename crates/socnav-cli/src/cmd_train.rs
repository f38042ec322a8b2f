//! `socnav train`: resolve the configs, guard the output directory, run the trainer with a
//! progress bar.

use crate::cli::{RewardArg, TrainArgs};
use crate::env_args;
use crate::learned;
use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use socnav_learn::reward_config::RewardKind;
use socnav_learn::train_log::Stage as RowStage;
use socnav_learn::{TrainConfig, TrainObserver, TrainRow, TrainRun};
use socnav_sim::Phase;
use std::collections::VecDeque;
use std::path::Path;

struct Bar {
    pb: ProgressBar,
    recent: VecDeque<&'static str>,
}

impl TrainObserver for Bar {
    fn stage(&mut self, name: &str, total: usize, done: usize) {
        self.pb.set_length(total as u64);
        self.pb.set_position(done as u64);
        self.pb.set_prefix(name.to_string());
        self.recent.clear();
    }

    fn row(&mut self, row: &TrainRow) {
        match row.stage {
            RowStage::Il | RowStage::Rl => {
                if let Some(o) = row.outcome {
                    self.recent.push_back(o);
                    if self.recent.len() > 100 {
                        self.recent.pop_front();
                    }
                }
                let n = self.recent.len().max(1) as f64;
                let rate = |o: &str| self.recent.iter().filter(|x| **x == o).count() as f64 / n;
                let eps = row
                    .epsilon
                    .map(|e| format!("eps {e:.3} "))
                    .unwrap_or_default();
                self.pb.set_message(format!(
                    "{eps}success {:.2} collision {:.2} (last {}) | {:.0} steps/s",
                    rate("reach_goal"),
                    rate("collision"),
                    self.recent.len(),
                    row.steps_per_second.unwrap_or(0.0)
                ));
                self.pb.set_position(row.episode as u64 + 1);
            }
            RowStage::IlEpoch => {
                self.pb
                    .set_message(format!("loss {:.5}", row.loss.unwrap_or(0.0)));
                self.pb.set_position(row.episode as u64 + 1);
            }
            _ => {}
        }
    }

    fn log(&mut self, line: &str) {
        self.pb.println(line);
    }
}

/// The flags `--resume` would ignore: a resumed run trains on its own `config.toml` and
/// `env.toml`, so any of these given with it is refused rather than silently dropped.
fn flags_ignored_by_resume(args: &TrainArgs) -> Vec<&'static str> {
    let set = [
        ("--config", args.config.is_some()),
        ("--quick", args.quick),
        ("--policy", args.policy.is_some()),
        ("--seed", args.seed.is_some()),
        ("--reward", args.reward.is_some()),
        ("--order", args.order.is_some()),
        ("--weights", args.weights.is_some()),
        ("--env-config", args.env.env_config.is_some()),
        ("--humans", args.env.humans.is_some()),
        ("--scenario", args.env.scenario.is_some()),
        ("--visible-robot", args.env.visible_robot),
        ("--randomize-attributes", args.env.randomize_attributes),
    ];
    set.into_iter()
        .filter_map(|(flag, given)| given.then_some(flag))
        .collect()
}

/// `--weights` and `--order` only configure their own reward source; given with another
/// (the flag's or the config's) they would change nothing, so that is refused.
fn check_reward_flags(args: &TrainArgs, source: RewardKind) -> Result<()> {
    if args.weights.is_some() && source != RewardKind::Weighted {
        bail!(
            "--weights is used by the weighted reward only, and this run trains on {}: \
             add --reward weighted (or set [reward] source = \"weighted\"), or drop --weights",
            source.name()
        );
    }
    if args.order.is_some() && source != RewardKind::Predictor {
        bail!(
            "--order is used by the reward predictor only, and this run trains on {}: \
             add --reward predictor (or set [reward] source = \"predictor\"), or drop --order",
            source.name()
        );
    }
    Ok(())
}

/// Runs `socnav train`.
pub fn run(args: TrainArgs) -> Result<()> {
    if args.resume {
        let ignored = flags_ignored_by_resume(&args);
        if !ignored.is_empty() {
            bail!(
                "--resume continues the run with its own config.toml and env.toml, so {} would \
                 be ignored: drop {}, or start a new run in another --output (only --extend-to \
                 changes a resumed run)",
                ignored.join(", "),
                if ignored.len() == 1 { "it" } else { "them" }
            );
        }
    }
    let mut config = match (&args.config, args.quick) {
        (Some(path), _) => TrainConfig::load(path).context("loading --config")?,
        (None, true) => TrainConfig::quick(),
        (None, false) => TrainConfig::default(),
    };
    if let Some(p) = args.policy {
        config.policy = learned::kind(p);
    }
    if let Some(s) = args.seed {
        config.seed = s;
    }
    if let Some(r) = args.reward {
        config.reward.source = match r {
            RewardArg::Crowdnav => RewardKind::Crowdnav,
            RewardArg::Weighted => RewardKind::Weighted,
            RewardArg::Predictor => RewardKind::Predictor,
        };
    }
    if let Some(order) = &args.order {
        config.reward.order = order
            .split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect();
        config.reward.tolerances.clear();
    }
    if let Some(w) = &args.weights {
        config.reward.weights = w.clone();
    }
    check_reward_flags(&args, config.reward.source)?;
    config.validate()?;
    let env = env_args::resolve(&args.env, Phase::Train)?;
    let dir = &args.output;
    let non_empty = dir.is_dir()
        && std::fs::read_dir(dir)
            .map(|mut d| d.next().is_some())
            .unwrap_or(false);
    if args.resume {
        if args.from_model {
            return resume_from_model(&args);
        }
        if !dir.join(socnav_records::names::run::CHECKPOINT).exists() {
            bail!(
                "--resume: {} has no checkpoint.safetensors to continue from",
                dir.display()
            );
        }
        config = resumed_config(dir, args.extend_to)?;
        return train(resumed_run(dir, config)?, true);
    }
    if non_empty {
        if !args.force {
            bail!(
                "{} exists and is not empty: use --resume to continue its run or --force to start over",
                dir.display()
            );
        }
        // Never clear a directory another run is writing into.
        let lock = socnav_learn::run_guard::RunLock::acquire(dir)?;
        std::fs::remove_dir_all(dir).with_context(|| format!("clearing {}", dir.display()))?;
        drop(lock);
    }
    train(
        TrainRun {
            dir: dir.clone(),
            config,
            env,
        },
        false,
    )
}

/// The run's own config.toml (authoritative when resuming), raised to `extend_to` RL
/// episodes if given; the trainer saves the extended file once the checkpoint has loaded.
fn resumed_config(dir: &Path, extend_to: Option<usize>) -> Result<TrainConfig> {
    let mut config = TrainConfig::load(&dir.join(socnav_records::names::run::CONFIG_TOML))
        .context("reading the run's config.toml")?;
    if let Some(n) = extend_to {
        if n <= config.rl.episodes {
            bail!(
                "--extend-to {n}: must be above the run's rl.episodes ({}) in {}",
                config.rl.episodes,
                dir.join(socnav_records::names::run::CONFIG_TOML).display()
            );
        }
        config.rl.episodes = n;
        config.validate()?;
    }
    Ok(config)
}

/// The run in `dir` with `config` and its own env.toml.
fn resumed_run(dir: &Path, config: TrainConfig) -> Result<TrainRun> {
    let env = socnav_sim::EnvConfig::load(&dir.join(socnav_records::names::run::ENV_TOML))
        .context("reading the run's env.toml")?;
    Ok(TrainRun {
        dir: dir.to_path_buf(),
        config,
        env,
    })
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
    let run = resumed_run(dir, resumed_config(dir, args.extend_to)?)?;
    let mut bar = Bar::new();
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

impl Bar {
    fn new() -> Self {
        let pb = ProgressBar::new(1);
        if let Ok(style) = ProgressStyle::with_template(
            "{prefix:>18} [{bar:30}] {pos}/{len} {elapsed_precise} eta {eta} {msg}",
        ) {
            pb.set_style(style.progress_chars("=> "));
        }
        Self {
            pb,
            recent: VecDeque::new(),
        }
    }
}

/// Trains `run` with a progress bar and prints the summary.
pub fn train(run: TrainRun, resume: bool) -> Result<()> {
    let mut bar = Bar::new();
    eprintln!(
        "training {} into {} ({} IL episodes, {} RL episodes, seed {})",
        run.config.policy.name(),
        run.dir.display(),
        run.config.imitation.episodes,
        run.config.rl.episodes,
        run.config.seed
    );
    let summary = run.run(resume, &mut bar)?;
    bar.pb.finish_and_clear();
    if let Some(m) = &summary.test {
        println!(
            "{}",
            socnav_eval::report::table(&format!("{} | TEST", run.config.policy.name()), m)
        );
    }
    println!(
        "wrote {}/model.safetensors ({:.1} min, {} env steps)",
        run.dir.display(),
        summary.wall_seconds / 60.0,
        summary.env_steps
    );
    Ok(())
}
