//! `socnav goal bridge`: a learned goal-seeking controller on a real robot (paper IV).
//!
//! rosbridge v2 JSON lines come in on stdin, `Twist` commands go out on stdout. The
//! runtime — message handling (`socnav_goal::bridge`), the checked driver
//! (`socnav_goal::bridge_driver`), the loop with its safety rule, the loopback
//! and the loopback run (`socnav_goal::bridge_run`) — is the library's; this module turns
//! the flags into settings, plugs in stdin/stdout and prints every stop's reason on stderr
//! and every loopback episode's outcome.
#![allow(clippy::print_stdout)]

use crate::cmd_goal_args::GoalBridgeArgs;
use crate::goal_common::{load_map, policy_error};
use socnav_goal::{BridgeDriver, DriverError, DriverSettings, SensorProfile};
use socnav_goal::{BridgeRunError, run_bridge, run_bridge_loopback};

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
        BridgeRunError::NoEpisodes => anyhow::anyhow!("--episodes must be at least 1"),
        BridgeRunError::LoopbackRangeTopics => {
            anyhow::anyhow!("--loopback publishes a LaserScan; leave out --range-topics")
        }
        e => e.into(),
    }
}

/// `socnav goal bridge`.
pub fn bridge(a: GoalBridgeArgs) -> anyhow::Result<()> {
    let settings = DriverSettings {
        profile: a.amigobot_ranges.then_some(SensorProfile::AMIGOBOT),
        ..a.driver.clone()
    };
    let controller =
        socnav_goal_learn::sensing_controller(a.policy, &a.model).map_err(policy_error)?;
    let mut d = BridgeDriver::new(controller, &settings).map_err(driver_error)?;
    let Some(path) = &a.loopback else {
        let (input, output) = (std::io::stdin().lock(), std::io::stdout().lock());
        let sent =
            run_bridge(&mut d, input, output, |why| eprintln!("{why}")).map_err(run_error)?;
        eprintln!("input ended after {sent} commands");
        return Ok(());
    };
    let map = load_map(path)?;
    let reached = run_bridge_loopback(&mut d, &map, a.seed, a.episodes, |seed, outcome, steps| {
        println!("seed {seed}: {outcome:?} after {steps} commands")
    })
    .map_err(run_error)?;
    println!(
        "{:?} through the bridge on `{}`: {reached}/{} episodes reached the goal",
        a.policy, map.name, a.episodes
    );
    Ok(())
}
