//! `socnav eval`: run a suite with a policy, print the table, write the result files.

use crate::cli::{EvalArgs, PolicyName};
use crate::env_args;
use crate::learned;
use crate::progress::bar;
use anyhow::{Context, Result, bail};
use serde::Serialize;
use socnav_eval::report::{table, write_json};
use socnav_eval::{Policies, Suite};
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

/// The evaluated policy (one per worker thread) with the discount of the discounted-reward
/// metric (a learned model's training gamma, see
/// [`socnav_learn::policy_loader::load_policy`]).
fn policies(args: &EvalArgs, config: &EnvConfig) -> Result<Policies<'static>> {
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
        let (mut policy, gamma) = socnav_learn::policy_loader::load_policy(
            path,
            args.reward_model.as_deref(),
            Some(kind),
            config,
            args.gamma,
        )?;
        policy.lookahead_order = args.lookahead_order.unwrap_or_default();
        return Ok(Policies::cloned(policy, gamma));
    }
    if args.model.is_some() {
        bail!("--model is only used by learned policies (cadrl, lstm_rl, sarl, lm_sarl)");
    }
    if args.lookahead_order.is_some() {
        bail!("--lookahead-order is only used by learned policies (cadrl, lstm_rl, sarl, lm_sarl)");
    }
    let gamma = args
        .gamma
        .unwrap_or(socnav_learn::policy_loader::CROWDNAV_GAMMA);
    Ok(match args.policy {
        PolicyName::Orca => {
            let (ss, orca, dt) = (args.safety_space, config.orca.clone(), config.env.time_step);
            Policies::new(gamma, move || {
                Box::new(OrcaRobot::new(ss, orca.clone(), dt)) as Box<dyn RobotPolicy>
            })
        }
        PolicyName::Linear => Policies::cloned(LinearRobot, gamma),
        _ => unreachable!("learned policies handled above"),
    })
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
    let policies = policies(&args, &config)?;
    if phase != socnav_sim::Phase::Test && !policies.make().multiagent() {
        eprintln!(
            "note: as in CrowdNav, the single-agent policy `{}` gets 1 human and circle crossing in {} episodes",
            policies.name(),
            phase.name()
        );
    }
    if let Some(threads) = args.threads
        && !(1..=1024).contains(&threads)
    {
        bail!("--threads {threads}: allowed 1..=1024");
    }
    crate::output_dir::prepare(&args.output, args.force)?;

    let suite = Suite {
        config,
        phase,
        episodes: args.episodes,
    };
    let pb = bar(args.episodes as u64, "episodes");
    let ev = socnav_eval::evaluate(&suite, &policies, args.threads, &|done| {
        pb.set_position(done as u64)
    })?;
    pb.finish_and_clear();
    print!("{}", table(&ev.title(), &ev.metrics));

    let out = &args.output;
    ev.write(out)?;
    let info = RunInfo {
        socnav_version: env!("CARGO_PKG_VERSION"),
        command: std::env::args().collect(),
        policy: &ev.policy,
        phase: phase.name(),
        episodes: args.episodes,
        gamma: ev.gamma,
        threads: ev.threads,
        wall_seconds: ev.wall_seconds,
    };
    let run_json = out.join(socnav_records::names::eval::RUN_JSON);
    write_json(&run_json, &info).with_context(|| format!("writing {}", run_json.display()))?;
    render_episodes(&args, &ev.logs)?;
    eprintln!(
        "wrote {} ({} episodes in {:.2} s on {} threads)",
        out.display(),
        args.episodes,
        ev.wall_seconds,
        ev.threads
    );
    Ok(())
}
