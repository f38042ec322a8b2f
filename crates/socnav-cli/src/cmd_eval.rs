//! `socnav eval`: run a suite with a policy, print the table, write the result files.

use crate::cli::{EvalArgs, PolicyName};
use crate::env_args;
use crate::learned;
use crate::progress::bar;
use anyhow::{Context, Result, bail};
use serde::Serialize;
use socnav_eval::report::{table, write_episodes_csv, write_episodes_jsonl, write_json};
use socnav_eval::{EpisodeStats, Suite, aggregate, run_suite};
use socnav_policy::{LinearRobot, OrcaRobot, RobotPolicy};
use socnav_sim::EnvConfig;
use std::time::Instant;

/// The record of how a result directory was made.
#[derive(Serialize)]
struct RunInfo<'a> {
    socnav_version: &'a str,
    command: Vec<String>,
    policy: &'a str,
    phase: &'a str,
    episodes: usize,
    /// The discount of the discounted-reward metric and of a learned policy's look-ahead.
    gamma: f64,
    threads: usize,
    wall_seconds: f64,
}

/// Makes one policy per worker thread, with the discount of the discounted-reward metric
/// (a learned model's training gamma, see [`socnav_learn::policy_loader::load_policy`]).
type PolicyFactory = Box<dyn Fn() -> Box<dyn RobotPolicy> + Sync>;

fn policy_factory(args: &EvalArgs, config: &EnvConfig) -> Result<(PolicyFactory, f64)> {
    if !(args.safety_space.is_finite() && args.safety_space >= 0.0) {
        bail!(
            "--safety-space must be a finite number >= 0 metres, got {}",
            args.safety_space
        );
    }
    if let Some(kind) = learned::eval_kind(args.policy) {
        let Some(path) = &args.model else {
            bail!(
                "--policy {} needs --model FILE (weights from `socnav train`, e.g. models/{}.safetensors)",
                kind.name(),
                kind.name()
            );
        };
        let (policy, gamma) = socnav_learn::policy_loader::load_policy(
            path,
            args.reward_model.as_deref(),
            Some(kind),
            config,
            args.gamma,
        )?;
        let make: PolicyFactory =
            Box::new(move || Box::new(policy.clone()) as Box<dyn RobotPolicy>);
        return Ok((make, gamma));
    }
    if args.model.is_some() {
        bail!("--model is only used by learned policies (cadrl, lstm_rl, sarl, lm_sarl)");
    }
    let gamma = args
        .gamma
        .unwrap_or(socnav_learn::policy_loader::CROWDNAV_GAMMA);
    let make: PolicyFactory = match args.policy {
        PolicyName::Orca => {
            let (ss, orca, dt) = (args.safety_space, config.orca.clone(), config.env.time_step);
            Box::new(move || Box::new(OrcaRobot::new(ss, orca.clone(), dt)) as Box<dyn RobotPolicy>)
        }
        PolicyName::Linear => Box::new(|| Box::new(LinearRobot) as Box<dyn RobotPolicy>),
        _ => unreachable!("learned policies handled above"),
    };
    Ok((make, gamma))
}

/// `--render N` / `--render-failures`: GIFs of the first N episodes and of every episode
/// that did not reach the goal, in `DIR/renders/case-K.gif`.
fn render_episodes(args: &EvalArgs, logs: &[socnav_sim::EpisodeLog]) -> Result<()> {
    let chosen: Vec<&socnav_sim::EpisodeLog> = logs
        .iter()
        .enumerate()
        .filter(|(i, l)| {
            *i < args.render
                || (args.render_failures && !matches!(l.outcome, socnav_sim::Outcome::ReachGoal))
        })
        .map(|(_, l)| l)
        .collect();
    if chosen.is_empty() {
        return Ok(());
    }
    let dir = args.output.join("renders");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let opts = socnav_render::ReplayOptions::default();
    let start = Instant::now();
    for log in &chosen {
        let path = dir.join(format!("case-{}.gif", log.case.case));
        socnav_render::render_episode(log, &path, &opts)
            .with_context(|| format!("rendering case {}", log.case.case))?;
    }
    eprintln!(
        "rendered {} episode(s) to {} in {:.2} s",
        chosen.len(),
        dir.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Runs `socnav eval`.
pub fn run(args: EvalArgs) -> Result<()> {
    if let Some(g) = args.gamma
        && !(g > 0.0 && g <= 1.0)
    {
        bail!("--gamma must be in (0, 1], got {g}");
    }
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    if !(args.safety_space.is_finite() && (0.0..=10.0).contains(&args.safety_space)) {
        bail!(
            "--safety-space {}: allowed a number in [0, 10] m",
            args.safety_space
        );
    }
    let phase = env_args::phase(args.phase);
    let config = env_args::resolve(&args.env, phase)?;
    let (make, gamma) = policy_factory(&args, &config)?;
    if phase != socnav_sim::Phase::Test && !make().multiagent() {
        eprintln!(
            "note: as in CrowdNav, the single-agent policy `{}` gets 1 human and circle crossing in {} episodes",
            make().name(),
            phase.name()
        );
    }
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if !(1..=1024).contains(&threads) {
        bail!("--threads {threads}: allowed 1..=1024");
    }
    // One worker per episode at most: what is reported is what ran.
    let threads = threads.min(args.episodes);
    crate::output_dir::prepare(&args.output, args.force)?;

    let suite = Suite {
        config: config.clone(),
        phase,
        episodes: args.episodes,
    };
    let pb = bar(args.episodes as u64, "episodes");
    let start = Instant::now();
    let logs = run_suite(&suite, &*make, threads, &|done| {
        pb.set_position(done as u64)
    })?;
    pb.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();

    let stats: Vec<EpisodeStats> = logs.iter().map(|l| EpisodeStats::of(l, gamma)).collect();
    let metrics = aggregate(&stats, config.env.time_limit, config.env.time_step);
    let name = make().name().to_string();
    let title = format!(
        "{} | {} | {} humans | {} | robot {}",
        name,
        phase.name().to_uppercase(),
        config.sim.human_num,
        match phase {
            socnav_sim::Phase::Test => config.sim.test_sim.name(),
            _ => config.sim.train_val_sim.name(),
        },
        if config.robot.visible {
            "visible"
        } else {
            "invisible"
        }
    );
    print!("{}", table(&title, &metrics));

    let out = &args.output;
    let io = |what: &str| format!("writing {}", out.join(what).display());
    write_json(
        &out.join(socnav_records::names::eval::METRICS_JSON),
        &metrics,
    )
    .with_context(|| io("metrics.json"))?;
    write_episodes_csv(&out.join(socnav_records::names::eval::EPISODES_CSV), &stats)
        .with_context(|| io("episodes.csv"))?;
    write_episodes_jsonl(
        &out.join(socnav_records::names::eval::EPISODES_JSONL),
        &logs,
    )
    .with_context(|| io("episodes.jsonl"))?;
    socnav_eval::report::write_atomic(&out.join(socnav_records::names::eval::CONFIG_TOML), |w| {
        w.write_all(config.to_toml_string().as_bytes())
    })
    .with_context(|| io("config.toml"))?;
    let info = RunInfo {
        socnav_version: env!("CARGO_PKG_VERSION"),
        command: std::env::args().collect(),
        policy: &name,
        phase: phase.name(),
        episodes: args.episodes,
        gamma,
        threads,
        wall_seconds: wall,
    };
    write_json(&out.join(socnav_records::names::eval::RUN_JSON), &info)
        .with_context(|| io("run.json"))?;
    render_episodes(&args, &logs)?;
    eprintln!(
        "wrote {} ({} episodes in {:.2} s on {} threads)",
        out.display(),
        args.episodes,
        wall,
        threads
    );
    Ok(())
}
