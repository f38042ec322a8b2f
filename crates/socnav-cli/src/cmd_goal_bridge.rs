//! `socnav goal bridge`: a learned goal-seeking controller on a real robot (paper IV).
//!
//! rosbridge v2 JSON lines come in on stdin, `Twist` commands go out on stdout. The
//! runtime — message handling (`socnav_goal::bridge`), the checked driver
//! (`socnav_goal::bridge_driver`) and the loop with its safety rule and the loopback
//! (`socnav_goal::bridge_run`) — is the library's; this module turns the flags into
//! settings, plugs in stdin/stdout and prints every stop's reason on stderr.
#![allow(clippy::print_stdout)]

use crate::cmd_goal_args::GoalBridgeArgs;
use crate::goal_common::{load_map, policy_error};
use anyhow::bail;
use socnav_goal::bridge_run::{BridgeRunError, loopback_episode, run};
use socnav_goal::episode_seed;
use socnav_goal::{BridgeDriver, DriverError, DriverSettings, GoalOutcome, SensorProfile};

/// The flags as driver settings.
fn settings(a: &GoalBridgeArgs) -> DriverSettings {
    DriverSettings {
        goal: a.goal,
        goal_tolerance: a.goal_tolerance,
        scan_topic: a.scan_topic.clone(),
        range_topics: a.range_topics.clone(),
        odom_topic: a.odom_topic.clone(),
        goal_topic: a.goal_topic.clone(),
        cmd_topic: a.cmd_topic.clone(),
        sensor_offset: a.sensor_offset,
        profile: a.amigobot_ranges.then_some(SensorProfile::AMIGOBOT),
        v_max: a.v_max,
        omega_max: a.omega_max,
    }
}

/// A driver error in the words of the command line (naming the flags).
fn driver_error(e: DriverError) -> anyhow::Error {
    match &e {
        DriverError::Range {
            field,
            value,
            allowed,
        } => anyhow::anyhow!("--{} {value}: allowed {allowed}", field.replace('_', "-")),
        DriverError::MixedLayouts { .. } | DriverError::RangeTopicCount { .. } => {
            anyhow::anyhow!("--range-topics: {e}")
        }
        DriverError::Goal { .. } => anyhow::anyhow!("--{e}"),
    }
}

fn run_error(e: BridgeRunError) -> anyhow::Error {
    match e {
        BridgeRunError::Read(e) => anyhow::Error::new(e).context("reading stdin"),
        e => e.into(),
    }
}

fn driver(a: &GoalBridgeArgs) -> anyhow::Result<BridgeDriver> {
    let controller =
        socnav_goal_learn::sensing_controller(a.policy.into(), &a.model).map_err(policy_error)?;
    let d = BridgeDriver::new(controller, &settings(a)).map_err(driver_error)?;
    if a.loopback.is_some() && a.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    Ok(d)
}

/// `socnav goal bridge`.
pub fn bridge(a: GoalBridgeArgs) -> anyhow::Result<()> {
    let mut d = driver(&a)?;
    let Some(path) = &a.loopback else {
        let (input, output) = (std::io::stdin().lock(), std::io::stdout().lock());
        let sent = run(&mut d, input, output, |why| eprintln!("{why}")).map_err(run_error)?;
        eprintln!("input ended after {sent} commands");
        return Ok(());
    };
    if !d.config.range_topics.is_empty() {
        bail!("--loopback publishes a LaserScan; leave out --range-topics");
    }
    let map = load_map(path)?;
    d.for_map(&map);
    let mut reached = 0;
    for k in 0..a.episodes {
        let seed = episode_seed(a.seed, k);
        let (outcome, steps) = loopback_episode(&mut d, &map, seed).map_err(run_error)?;
        reached += u64::from(outcome == GoalOutcome::Reached);
        println!("seed {seed}: {outcome:?} after {steps} commands");
    }
    println!(
        "{:?} through the bridge on `{}`: {reached}/{} episodes reached the goal",
        a.policy, map.name, a.episodes
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cmd_goal_args::GoalPolicy;

    fn args(policy: GoalPolicy, model: &str) -> GoalBridgeArgs {
        GoalBridgeArgs {
            policy,
            model: std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../..")
                .join(model),
            goal: None,
            goal_tolerance: 0.1,
            scan_topic: "/scan".into(),
            range_topics: Vec::new(),
            amigobot_ranges: false,
            odom_topic: "/odom".into(),
            goal_topic: "/goal_pose".into(),
            cmd_topic: "/cmd_vel".into(),
            sensor_offset: 0.2,
            v_max: 1.0,
            omega_max: 2.0,
            loopback: None,
            episodes: 1,
            seed: 1_000_000,
        }
    }

    #[test]
    fn bad_bridge_arguments_name_the_flag() {
        let mut a = args(GoalPolicy::Dqn, "models/goal-dqn.safetensors");
        a.v_max = 0.0;
        let e = driver(&a).err().unwrap().to_string();
        assert_eq!(e, "--v-max 0: allowed (0, 10]");
        let mut a = args(GoalPolicy::Dqn, "models/goal-dqn.safetensors");
        a.range_topics = vec!["/s0".into()];
        let e = driver(&a).err().unwrap().to_string();
        assert!(
            e.starts_with("--range-topics: 1 topics for a model with 3 sensors"),
            "{e}"
        );
        let mut a = args(GoalPolicy::Sl, "models/goal-sl.safetensors");
        a.range_topics = (0..6).map(|k| format!("/s{k}")).collect();
        let e = driver(&a).err().unwrap().to_string();
        assert!(
            e.contains("--range-topics: the model's members read 2 different sensor layouts"),
            "{e}"
        );
        let e = driver(&args(GoalPolicy::Expert, "x"))
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.starts_with("--policy expert plans on the map and cannot drive from sensors"),
            "{e}"
        );
        let mut a = args(GoalPolicy::Dqn, "models/goal-dqn.safetensors");
        (a.loopback, a.episodes) = (Some("maps/open.toml".into()), 0);
        let e = driver(&a).err().unwrap().to_string();
        assert_eq!(e, "--episodes must be at least 1");
    }
}
