//! `socnav-ros`: the goal-seeking and crowd nodes on ROS 2 (DDS, no ROS installation),
//! socnav's worlds published over DDS (`sim`), the in-process reference of a closed-loop
//! run (`eval`) and the default `node.toml` (`config`). See `docs/ros2.md`.

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use socnav_goal::GoalMap;
use socnav_goal_learn::PolicyKind;
use socnav_learn::{RobotPolicyKind, RobotPolicySpec};
use socnav_ros::config::PeopleSource;
use socnav_ros::crowd_node::CrowdCore;
use socnav_ros::episodes::{EpisodeRecord, RunSummary};
use socnav_ros::goal_node::GoalCore;
use socnav_ros::node_loop::Shutdown;
use socnav_ros::sim_run::{SimTiming, run_sim};
use socnav_ros::sim_worlds::{CrowdSim, GoalSim, SimWorld};
use socnav_ros::{NodeConfig, inprocess};
use socnav_sim::EnvConfig;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

#[derive(Parser)]
#[command(
    name = "socnav-ros",
    version,
    about = "socnav's policies as native ROS 2 nodes (pure-Rust DDS)"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// The goal-seeking node: scan (or Range topics), odometry and goal in, Twist out.
    Goal(GoalArgs),
    /// The crowd node: tracked people, odometry and goal in, Twist out.
    Crowd(CrowdArgs),
    /// socnav's world over DDS, lock-step with a node: a map (goal seeking) or a crowd.
    Sim(SimArgs),
    /// The in-process reference of `sim` + a node on the same episodes, and socnav's own
    /// evaluation of them.
    Eval(EvalArgs),
    /// Prints the default node.toml, every setting with its default.
    Config,
}

#[derive(Args)]
struct GoalArgs {
    /// The model file (`socnav goal train`), e.g. models/goal-dqn.safetensors.
    #[arg(long)]
    model: PathBuf,
    /// Its kind: dqn or sl.
    #[arg(long, default_value = "dqn")]
    policy: String,
    /// node.toml (default: the built-in settings).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Drive the simulated robot of this map (its limits, sensors on its rim) instead of
    /// the [goal] settings, as `socnav goal bridge --loopback` does.
    #[arg(long)]
    map: Option<PathBuf>,
}

#[derive(Args)]
struct CrowdArgs {
    /// The model file, e.g. models/sarl.safetensors (none for orca and linear).
    #[arg(long)]
    model: Option<PathBuf>,
    /// cadrl, lstm_rl, sarl, lm_sarl, orca or linear.
    #[arg(long, default_value = "sarl")]
    policy: String,
    /// A SARL_f model's reward model.
    #[arg(long)]
    reward_model: Option<PathBuf>,
    /// The env config the policy decides for (time step, kinematics, robot radius and
    /// preferred speed, human radius); default CrowdNav's.
    #[arg(long)]
    env_config: Option<PathBuf>,
    /// node.toml.
    #[arg(long)]
    config: Option<PathBuf>,
}

#[derive(Args, Clone)]
struct WorldArgs {
    /// A goal-seeking map (maps/*.toml): publish a scan.
    #[arg(long, conflicts_with = "humans")]
    map: Option<PathBuf>,
    /// A crowd of N humans (CrowdNav's test cases): publish people.
    #[arg(long)]
    humans: Option<u32>,
    /// The crowd's env config (default CrowdNav's).
    #[arg(long)]
    env_config: Option<PathBuf>,
    /// Episodes.
    #[arg(long, default_value_t = 100)]
    episodes: u64,
    /// First seed (goal: world seed; crowd: test case).
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Args)]
struct SimArgs {
    #[command(flatten)]
    world: WorldArgs,
    /// node.toml (use lock-step and reliable sensor QoS with a node: configs/sim.toml).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Episode records (JSON lines) with every command received.
    #[arg(long)]
    output: Option<PathBuf>,
    /// Longest wait for one command, seconds.
    #[arg(long, default_value_t = 20.0)]
    command_timeout: f64,
}

#[derive(Args)]
struct EvalArgs {
    #[command(flatten)]
    world: WorldArgs,
    /// The model file.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Goal: dqn or sl; crowd: cadrl, lstm_rl, sarl, lm_sarl, orca, linear.
    #[arg(long)]
    policy: String,
    /// A SARL_f model's reward model.
    #[arg(long)]
    reward_model: Option<PathBuf>,
    /// node.toml.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Episode records (JSON lines) with every command.
    #[arg(long)]
    output: Option<PathBuf>,
}

fn node_config(path: Option<&Path>) -> Result<NodeConfig> {
    Ok(match path {
        Some(p) => NodeConfig::load(p)?,
        None => NodeConfig::default(),
    })
}

fn goal_kind(name: &str) -> Result<PolicyKind> {
    match name {
        "dqn" => Ok(PolicyKind::Dqn),
        "sl" => Ok(PolicyKind::Sl),
        other => bail!("--policy {other}: allowed dqn or sl (the sensing controllers)"),
    }
}

fn load_map(path: &Path) -> Result<Arc<GoalMap>> {
    Ok(Arc::new(
        GoalMap::load(path).with_context(|| format!("map {}", path.display()))?,
    ))
}

fn env_config(path: Option<&Path>, humans: Option<u32>) -> Result<EnvConfig> {
    let mut c = match path {
        Some(p) => EnvConfig::load(p).with_context(|| format!("env config {}", p.display()))?,
        None => EnvConfig::default(),
    };
    if let Some(n) = humans {
        c.sim.human_num = n;
    }
    Ok(c)
}

fn crowd_policy(
    name: &str,
    model: Option<&Path>,
    reward_model: Option<&Path>,
    env: &EnvConfig,
) -> Result<socnav_eval::Policies<'static>> {
    let kind: RobotPolicyKind = name.parse().map_err(|e| anyhow::anyhow!("--policy: {e}"))?;
    let spec = RobotPolicySpec {
        model: model.map(Path::to_path_buf),
        reward_model: reward_model.map(Path::to_path_buf),
        ..RobotPolicySpec::new(kind)
    };
    spec.policies(env)
        .with_context(|| format!("crowd policy {name}"))
}

fn shutdown() -> Result<Shutdown> {
    Shutdown::on_signals().context("installing the SIGINT/SIGTERM handler")
}

fn records_writer(path: Option<&Path>) -> Result<Option<std::io::BufWriter<std::fs::File>>> {
    path.map(|p| {
        std::fs::File::create(p)
            .map(std::io::BufWriter::new)
            .with_context(|| format!("creating {}", p.display()))
    })
    .transpose()
}

/// One record as a JSON line.
fn write_record(w: &mut impl Write, r: &EpisodeRecord) -> std::io::Result<()> {
    serde_json::to_writer(&mut *w, r)?;
    writeln!(w)
}

fn world(w: &WorldArgs, config: &NodeConfig) -> Result<(Box<dyn SimWorld>, bool)> {
    if w.episodes == 0 {
        bail!("--episodes 0: allowed at least 1");
    }
    match (&w.map, w.humans) {
        (Some(m), _) => Ok((
            Box::new(GoalSim::new(load_map(m)?, w.seed, w.episodes)),
            false,
        )),
        (None, Some(_)) => {
            let env = env_config(w.env_config.as_deref(), w.humans)?;
            let cases = u64::from(env.env.test_size);
            if w.seed + w.episodes > cases {
                bail!(
                    "test cases {}..{}: the env config has {cases}",
                    w.seed,
                    w.seed + w.episodes
                );
            }
            let hunav = config.crowd.people_source == PeopleSource::Hunav;
            Ok((
                Box::new(CrowdSim::new(env, w.seed, w.episodes, hunav)?),
                true,
            ))
        }
        (None, None) => bail!("give --map MAP (goal seeking) or --humans N (crowd)"),
    }
}

fn print_summary(label: &str, records: &[EpisodeRecord], extra: serde_json::Value) -> Result<()> {
    let s = RunSummary::of(records);
    let mut v = serde_json::to_value(&s)?;
    v["run"] = serde_json::json!(label);
    if let (Some(o), serde_json::Value::Object(e)) = (v.as_object_mut(), extra) {
        o.extend(e);
    }
    let mut out = std::io::stdout().lock();
    writeln!(out, "{v}")?;
    Ok(())
}

fn main() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Config => {
            print!("{}", NodeConfig::default().to_toml());
            Ok(())
        }
        Cmd::Goal(a) => {
            let config = node_config(a.config.as_deref())?;
            let kind = goal_kind(&a.policy)?;
            let controller = socnav_goal_learn::sensing_controller(kind, &a.model)
                .with_context(|| format!("goal model {}", a.model.display()))?;
            let map = a.map.as_deref().map(load_map).transpose()?;
            let core = GoalCore::new(controller, &config, map.as_deref())?;
            let stats = socnav_ros::goal_run::run_goal_node(&config, core, &shutdown()?)?;
            eprintln!("socnav-ros goal: {} commands", stats.commands);
            Ok(())
        }
        Cmd::Crowd(a) => {
            let config = node_config(a.config.as_deref())?;
            let env = env_config(a.env_config.as_deref(), None)?;
            let policies = crowd_policy(
                &a.policy,
                a.model.as_deref(),
                a.reward_model.as_deref(),
                &env,
            )?;
            let core = CrowdCore::new(policies.make(), &env, &config)?;
            let stats = socnav_ros::crowd_run::run_crowd_node(&config, core, &shutdown()?)?;
            eprintln!("socnav-ros crowd: {} commands", stats.commands);
            Ok(())
        }
        Cmd::Sim(a) => {
            let config = node_config(a.config.as_deref())?;
            let (mut sim, crowd) = world(&a.world, &config)?;
            let mut out = records_writer(a.output.as_deref())?;
            let timing = SimTiming {
                command: Duration::from_secs_f64(a.command_timeout.clamp(0.1, 3600.0)),
                ..SimTiming::default()
            };
            let mut write_err = None;
            let records = run_sim(&config, sim.as_mut(), crowd, timing, out.is_some(), |r| {
                if let Some(w) = out.as_mut()
                    && let Err(e) = write_record(w, r)
                {
                    write_err = Some(e);
                }
            })?;
            if let Some(e) = write_err {
                bail!("writing the records: {e}");
            }
            if let Some(mut w) = out {
                w.flush()?;
            }
            print_summary("dds", &records, serde_json::json!({}))
        }
        Cmd::Eval(a) => eval(a),
    }
}

fn eval(a: EvalArgs) -> Result<()> {
    let config = node_config(a.config.as_deref())?;
    let (mut sim, crowd) = world(&a.world, &config)?;
    let mut out = records_writer(a.output.as_deref())?;
    let keep = out.is_some();
    let mut write_err = None;
    let mut write = |r: &EpisodeRecord| {
        if let Some(w) = out.as_mut()
            && let Err(e) = write_record(w, r)
        {
            write_err = Some(e);
        }
    };
    let w = &a.world;
    if !crowd {
        let map_path = w.map.as_deref().context("--map")?;
        let map = load_map(map_path)?;
        let model = a
            .model
            .as_deref()
            .context("--model: the goal-seeking model")?;
        let kind = goal_kind(&a.policy)?;
        let controller = socnav_goal_learn::sensing_controller(kind, model)?;
        let mut core = GoalCore::new(controller, &config, Some(&map))?;
        let records = inprocess::goal_reference(sim.as_mut(), &mut core, keep, &mut write)?;
        let mut plain = socnav_goal_learn::controller(
            kind,
            Some(model),
            &map,
            socnav_goal::ExpertParams::default(),
        )?;
        let plain = inprocess::plain_goal_success(&map, plain.as_mut(), w.seed, w.episodes);
        let mut driver = socnav_goal::BridgeDriver::new(
            socnav_goal_learn::sensing_controller(kind, model)?,
            &socnav_goal::DriverSettings::default(),
        )?;
        let loopback =
            socnav_goal::run_bridge_loopback(&mut driver, &map, w.seed, w.episodes, |_, _, _| {})?;
        if let Some(e) = write_err {
            bail!("writing the records: {e}");
        }
        if let Some(mut o) = out {
            o.flush()?;
        }
        print_summary(
            "in_process",
            &records,
            serde_json::json!({
                "rosbridge_loopback_successes": loopback,
                "socnav_goal_eval_successes": plain,
            }),
        )
    } else {
        let env = env_config(w.env_config.as_deref(), w.humans)?;
        let policies = crowd_policy(
            &a.policy,
            a.model.as_deref(),
            a.reward_model.as_deref(),
            &env,
        )?;
        let mut core = CrowdCore::new(policies.make(), &env, &config)?;
        let records = inprocess::crowd_reference(sim.as_mut(), &mut core, keep, &mut write)?;
        let plain =
            inprocess::plain_crowd_success(&env, policies.make().as_mut(), w.seed, w.episodes)
                .map_err(anyhow::Error::msg)?;
        if let Some(e) = write_err {
            bail!("writing the records: {e}");
        }
        if let Some(mut o) = out {
            o.flush()?;
        }
        print_summary(
            "in_process",
            &records,
            serde_json::json!({"socnav_eval_successes": plain}),
        )
    }
}
