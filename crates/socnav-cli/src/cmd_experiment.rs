//! `socnav experiment sarl-f` and `socnav experiment orders`.
//!
//! `sarl-f`: the slides' experiment end to end (`spec/sarl-f.md` 6). For
//! every human count, train SARL (CrowdNav's reward) and SARL_f (the reward predictor),
//! evaluate each at its own density and at every other one (the generalisation matrix) on
//! CrowdNav's test cases, and write the tables (with 95 % intervals), plots, renders of a
//! case where the two differ, and a Markdown report.
//!
//! `orders` (the slides' future work) lives in [`crate::cmd_experiment_orders`] and reuses
//! the training and evaluation stages here; the tables, plots and renders are in
//! [`crate::cmd_experiment_report`].
//!
//! Every stage is resumable: a finished training (its `model.safetensors` and, for SARL_f,
//! `reward_model.safetensors`) or evaluation (`metrics.json`) is reused, an interrupted
//! training continues from its checkpoint, so the command can be re-run until it is done;
//! a directory trained with other settings is refused ([`crate::run_reuse`]). While some
//! trainings are missing, a call evaluates the models trained so far.

use crate::cmd_train;
use anyhow::{Context, Result, bail};
use socnav_eval::report::{write_episodes_csv, write_episodes_jsonl, write_json};
use socnav_eval::{EpisodeStats, Metrics, Suite, aggregate, run_suite};
use socnav_learn::reward_config::RewardKind;
use socnav_learn::{NetKind, TrainConfig, TrainRun};
use socnav_policy::RobotPolicy;
use socnav_sim::{EnvConfig, Phase};
use std::path::{Path, PathBuf};

/// What `socnav experiment sarl-f` was asked to do (validated CLI values).
pub struct SarlFPlan {
    /// Human counts, each trained and tested.
    pub humans: Vec<u32>,
    /// The training schedule both methods share (RL episodes, imitation, predictor
    /// settings, `batch_parts`); policy, seed and reward source are set per training.
    pub base: TrainConfig,
    /// Where `base` came from, for the report ("CrowdNav's", "quick preset", a file).
    pub base_name: String,
    /// Test cases per evaluation.
    pub test_episodes: usize,
    /// Objective order of SARL_f.
    pub order: Option<String>,
    /// Methods to train in this call (`sarl`, `sarl_f`); the evaluations and the report
    /// run once both are trained at every density.
    pub methods: Vec<String>,
    /// Output directory.
    pub output: PathBuf,
    /// Seed of both trainings.
    pub seed: u64,
}

impl SarlFPlan {
    /// The config of one training: the shared schedule with SARL as the network, the
    /// plan's seed, the reward source `kind` and the plan's order; no final test (the
    /// experiment evaluates every model itself).
    pub(crate) fn training_config(&self, kind: RewardKind) -> TrainConfig {
        let mut config = self.base.clone();
        config.policy = NetKind::Sarl;
        config.seed = self.seed;
        config.test_episodes = 0;
        config.reward.source = kind;
        if let Some(order) = &self.order {
            config.reward.order = order.split(',').map(|s| s.trim().to_string()).collect();
        }
        config
    }
}

pub(crate) const METHODS: [(&str, RewardKind); 2] = [
    ("sarl", RewardKind::Crowdnav),
    ("sarl_f", RewardKind::Predictor),
];

pub(crate) fn env_for(humans: u32) -> Result<EnvConfig> {
    let mut env = EnvConfig::default();
    env.sim.human_num = humans;
    env.validate().context("environment for the experiment")?;
    Ok(env)
}

/// Checks `--test-episodes` and the human counts before any training starts, so a bad
/// value fails in a second rather than after hours of training (or, for 0 test cases,
/// instead of a table of zeros).
pub(crate) fn check_plan_inputs(test_episodes: usize, humans: &[u32]) -> Result<()> {
    let cases = EnvConfig::default().env.test_size as usize;
    if test_episodes == 0 || test_episodes > cases {
        bail!(
            "--test-episodes must be in 1..={cases} (the CrowdNav test cases), got {test_episodes}"
        );
    }
    for &h in humans {
        env_for(h).with_context(|| format!("--humans {h}"))?;
    }
    Ok(())
}

pub(crate) fn train_dir(plan: &SarlFPlan, humans: u32, method: &str) -> PathBuf {
    plan.output
        .join("train")
        .join(format!("h{humans}-{method}"))
}

pub(crate) fn eval_dir(plan: &SarlFPlan, train: u32, method: &str, test: u32) -> PathBuf {
    plan.output
        .join("eval")
        .join(format!("{method}-train{train}-test{test}"))
}

fn trained(dir: &Path, kind: RewardKind) -> bool {
    dir.join(socnav_records::names::run::MODEL).exists()
        && dir.join("done").exists()
        && (kind != RewardKind::Predictor
            || dir.join(socnav_records::names::run::REWARD_MODEL).exists())
}

/// Trains `config` at `humans` into `dir` unless it is already trained there: continues
/// from its checkpoint if there is one, else starts afresh (clearing an unfinished
/// directory), and marks it `done`. A finished or interrupted run trained with other
/// settings is an error, never silently reused.
pub(crate) fn train_into(
    dir: &Path,
    config: TrainConfig,
    humans: u32,
    kind: RewardKind,
) -> Result<()> {
    config.validate()?;
    let env = env_for(humans)?;
    crate::run_reuse::check_same_settings(dir, &config, &env)?;
    if trained(dir, kind) {
        return Ok(());
    }
    let resume = dir.join(socnav_records::names::run::CHECKPOINT).exists();
    if !resume && dir.exists() {
        std::fs::remove_dir_all(dir)
            .with_context(|| format!("clearing the unfinished {}", dir.display()))?;
    }
    let run = TrainRun {
        dir: dir.to_path_buf(),
        config,
        env,
    };
    cmd_train::train(run, resume)?;
    std::fs::write(dir.join("done"), b"").with_context(|| format!("marking {} done", dir.display()))
}

/// Runs the experiment (resuming whatever a previous call finished).
pub fn sarl_f(plan: &SarlFPlan, command: &str) -> Result<()> {
    if plan.humans.is_empty() {
        bail!("--humans needs at least one human count, e.g. 5,10,15,20");
    }
    check_plan_inputs(plan.test_episodes, &plan.humans)?;
    std::fs::create_dir_all(&plan.output)
        .with_context(|| format!("creating {}", plan.output.display()))?;
    // 1. Trainings.
    for &h in &plan.humans {
        for (method, kind) in METHODS {
            let dir = train_dir(plan, h, method);
            let config = plan.training_config(kind);
            if trained(&dir, kind) {
                crate::run_reuse::check_same_settings(&dir, &config, &env_for(h)?)?;
                eprintln!("{method} at {h} humans: trained ({})", dir.display());
                continue;
            }
            if !plan.methods.iter().any(|m| m == method) {
                continue;
            }
            train_into(&dir, config, h, kind)?;
        }
    }
    let missing: Vec<String> = plan
        .humans
        .iter()
        .flat_map(|&h| {
            METHODS
                .iter()
                .filter(move |(m, k)| !trained(&train_dir(plan, h, m), *k))
                .map(move |(m, _)| format!("{m} at {h} humans"))
        })
        .collect();
    // 2. Evaluations: every trained model at every density (while some trainings are
    // missing, the models trained so far, so the cores are not idle at the end).
    let mut results: Vec<(u32, &str, u32, Metrics)> = Vec::new();
    for &h in &plan.humans {
        for (method, kind) in METHODS {
            if !trained(&train_dir(plan, h, method), kind) {
                continue;
            }
            for &t in &plan.humans {
                let dir = eval_dir(plan, h, method, t);
                let m = evaluate(plan, h, method, kind, t, &dir)?;
                results.push((h, method, t, m));
            }
        }
    }
    if !missing.is_empty() {
        eprintln!(
            "not trained yet: {}; evaluated the {} model(s) trained so far; run again with \
             --methods sarl,sarl_f for the rest and the report",
            missing.join(", "),
            results.len() / plan.humans.len()
        );
        return Ok(());
    }
    // 3. Tables, plots, renders, report.
    write_json(
        &plan.output.join("results.json"),
        &crate::cmd_experiment_report::results_json(&results),
    )
    .context("writing results.json")?;
    let report = crate::cmd_experiment_report::report(plan, &results, command)?;
    let path = plan.output.join("report.md");
    socnav_eval::report::write_atomic(&path, |out| {
        std::io::Write::write_all(out, report.as_bytes())
    })
    .with_context(|| format!("writing {}", path.display()))?;
    println!("{report}");
    eprintln!("wrote {}", path.display());
    Ok(())
}

pub(crate) fn evaluate(
    plan: &SarlFPlan,
    train: u32,
    method: &str,
    kind: RewardKind,
    test: u32,
    dir: &Path,
) -> Result<Metrics> {
    let metrics_path = dir.join(socnav_records::names::eval::METRICS_JSON);
    if let Ok(text) = std::fs::read_to_string(&metrics_path)
        && let Ok(m) = serde_json::from_str::<Metrics>(&text)
        && m.episodes == plan.test_episodes
    {
        return Ok(m);
    }
    let tdir = train_dir(plan, train, method);
    let env = env_for(test)?;
    let reward_model = tdir.join(socnav_records::names::run::REWARD_MODEL);
    // The schedule's own discount (the saved model's must agree), for the look-ahead and
    // the discounted-return metric alike.
    let (policy, gamma) = socnav_learn::policy_loader::load_policy(
        &tdir.join(socnav_records::names::run::MODEL),
        (kind == RewardKind::Predictor).then_some(reward_model.as_path()),
        Some(NetKind::Sarl),
        &env,
        Some(plan.base.gamma),
    )?;
    let suite = Suite {
        config: env.clone(),
        phase: Phase::Test,
        episodes: plan.test_episodes,
    };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    eprintln!(
        "evaluating {method} (trained at {train}) at {test} humans on {} test cases",
        plan.test_episodes
    );
    let logs = run_suite(
        &suite,
        &|| Box::new(policy.clone()) as Box<dyn RobotPolicy>,
        threads,
        &|_| {},
    )?;
    let stats: Vec<EpisodeStats> = logs.iter().map(|l| EpisodeStats::of(l, gamma)).collect();
    let m = aggregate(&stats, env.env.time_limit, env.env.time_step);
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_episodes_csv(&dir.join(socnav_records::names::eval::EPISODES_CSV), &stats)
        .context("writing episodes.csv")?;
    if train == test {
        // Trajectories only at the training density (renders), to keep the output small.
        write_episodes_jsonl(
            &dir.join(socnav_records::names::eval::EPISODES_JSONL),
            &logs,
        )
        .context("writing episodes.jsonl")?;
    }
    write_json(&metrics_path, &m).context("writing metrics.json")?;
    Ok(m)
}

/// The schedule an experiment starts from: `--config FILE`, the quick preset, or
/// CrowdNav's with `default_episodes` RL episodes; `--episodes` overrides the RL length.
pub fn base_schedule(
    quick: bool,
    config: Option<&Path>,
    episodes: Option<usize>,
    default_episodes: usize,
) -> Result<(TrainConfig, String)> {
    let (mut base, name) = match config {
        Some(path) => (
            TrainConfig::load(path).context("loading the experiment's base config (--config)")?,
            format!("`{}`", path.display()),
        ),
        None if quick => (TrainConfig::quick(), "quick preset".to_string()),
        None => {
            let mut c = TrainConfig::default();
            c.rl.episodes = default_episodes;
            (c, "CrowdNav's".to_string())
        }
    };
    if let Some(n) = episodes {
        base.rl.episodes = n;
    }
    if base.rl.episodes == 0 {
        anyhow::bail!(
            "--episodes 0: the experiment compares what RL training makes of each method, so it \
             needs at least 1 RL episode (rl.episodes of {name})"
        );
    }
    base.validate().context("the experiment's schedule")?;
    Ok((base, name))
}

/// One line naming everything that sets a training's length and exploration.
pub fn schedule_summary(c: &TrainConfig) -> String {
    format!(
        "{} imitation demonstrations x {} epochs, {} RL episodes x {} batches of {}, \
         epsilon {} -> {} over {} episodes, target update every {} episodes, \
         gradient in {} part(s); SARL_f: predictor warm-up {} steps, refit every {} episodes",
        c.imitation.episodes,
        c.imitation.epochs,
        c.rl.episodes,
        c.rl.batches_per_episode,
        c.batch_size,
        c.rl.epsilon_start,
        c.rl.epsilon_end,
        c.rl.epsilon_decay,
        c.rl.target_update_interval,
        c.batch_parts,
        c.reward.predictor.warmup_steps,
        c.reward.predictor.refit_interval,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_inputs_are_checked_against_the_test_cases_and_the_human_range() {
        assert!(check_plan_inputs(500, &[5, 10, 15, 20]).is_ok());
        assert!(check_plan_inputs(1, &[0]).is_ok());
        for n in [0, 501] {
            let e = check_plan_inputs(n, &[5]).unwrap_err().to_string();
            assert!(e.contains("--test-episodes must be in 1..=500"), "{e}");
        }
        let e = format!("{:#}", check_plan_inputs(100, &[5, 5000]).unwrap_err());
        assert!(
            e.contains("--humans 5000") && e.contains("sim.human_num"),
            "{e}"
        );
    }
}
