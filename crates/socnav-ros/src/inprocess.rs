//! The in-process reference of a closed-loop run: the very frames the DDS simulator
//! publishes, through the CDR encoding and back, handed straight to the node's decision
//! code ([`GoalCore`], [`CrowdCore`]) in the order the lock-step node handles them
//! (odometry, goal, sensor frame). A DDS run must give the same outcomes and the same
//! commands, bit for bit.
//!
//! Beside it, [`plain_goal_success`] and [`plain_crowd_success`] are socnav's own
//! evaluations on the same seeds (the simulator's readings; the humans' ORCA plan for
//! the look-ahead), for comparison.

use crate::cdr::round_trip;
use crate::crowd_node::CrowdCore;
use crate::episodes::{EpisodeError, EpisodeRecord, run_episodes};
use crate::goal_node::{GoalCore, GoalInput};
use crate::msgs::Twist;
use crate::sim_worlds::{Sensor, SimWorld, StepFrame};
use socnav_goal::{GoalController, GoalMap, GoalOutcome};
use socnav_policy::RobotPolicy;
use socnav_sim::{CrowdEnv, EnvConfig, Outcome, Phase, ResetOptions};
use std::sync::Arc;

fn wire<T: serde::Serialize + serde::de::DeserializeOwned>(m: &T) -> Result<T, String> {
    round_trip(m).map_err(|e| e.to_string())
}

/// The goal node's answer to one frame, called directly.
pub fn goal_answer(core: &mut GoalCore, f: &StepFrame) -> Result<Twist, String> {
    let mut cmd = None;
    let odom = wire(&f.odom)?;
    let goal = wire(&f.goal)?;
    for a in [
        core.handle(GoalInput::Odom(&odom)),
        core.handle(GoalInput::Goal(&goal)),
    ] {
        cmd = a.command.or(cmd);
    }
    let Sensor::Scan(s) = &f.sensor else {
        return Err("the goal node needs a scan".into());
    };
    let scan = wire(s)?;
    let a = core.handle(GoalInput::Scan(&scan));
    if let Some(r) = a.report {
        return Err(format!("the node stopped: {r}"));
    }
    cmd = a.command.or(cmd);
    cmd.map(|c| Twist::planar(c.v, 0.0, c.omega))
        .ok_or_else(|| "the node answered nothing".into())
}

/// The crowd node's answer to one frame, called directly.
pub fn crowd_answer(core: &mut CrowdCore, f: &StepFrame) -> Result<Twist, String> {
    let odom = wire(&f.odom)?;
    let goal = wire(&f.goal)?;
    for a in [core.odom(&odom), core.goal(&goal)] {
        if let Some(r) = a.report {
            return Err(format!("the node stopped: {r}"));
        }
    }
    let a = match &f.sensor {
        Sensor::People(p) => core.people(&wire(p)?),
        Sensor::Agents(a) => core.agents(&wire(a)?),
        Sensor::Scan(_) => return Err("the crowd node needs people".into()),
    };
    if let Some(r) = a.report {
        return Err(format!("the node stopped: {r}"));
    }
    a.command.ok_or_else(|| "the node answered nothing".into())
}

/// The goal node driving `sim` in process.
pub fn goal_reference(
    sim: &mut dyn SimWorld,
    core: &mut GoalCore,
    keep_commands: bool,
    on_episode: impl FnMut(&EpisodeRecord),
) -> Result<Vec<EpisodeRecord>, EpisodeError> {
    run_episodes(sim, |f| goal_answer(core, f), keep_commands, on_episode)
}

/// The crowd node driving `sim` in process.
pub fn crowd_reference(
    sim: &mut dyn SimWorld,
    core: &mut CrowdCore,
    keep_commands: bool,
    on_episode: impl FnMut(&EpisodeRecord),
) -> Result<Vec<EpisodeRecord>, EpisodeError> {
    run_episodes(sim, |f| crowd_answer(core, f), keep_commands, on_episode)
}

/// Successes of socnav's own goal-seeking evaluation (`socnav goal eval`: the
/// simulator's readings) of `controller` on `episodes` seeds from `first_seed`.
pub fn plain_goal_success(
    map: &Arc<GoalMap>,
    controller: &mut dyn GoalController,
    first_seed: u64,
    episodes: u64,
) -> u64 {
    (0..episodes)
        .filter(|&k| {
            let seed = socnav_goal::episode_seed(first_seed, k);
            let r = socnav_goal::run_episode(map, seed, controller, None);
            r.outcome == GoalOutcome::Reached
        })
        .count() as u64
}

/// Successes of socnav's own crowd evaluation (`socnav eval`: the humans' ORCA plan for
/// the look-ahead) of `policy` on test cases `first_case..first_case + episodes`.
pub fn plain_crowd_success(
    config: &EnvConfig,
    policy: &mut dyn RobotPolicy,
    first_case: u64,
    episodes: u64,
) -> Result<u64, String> {
    let mut env = CrowdEnv::new(config.clone()).map_err(|e| e.to_string())?;
    let mut n = 0;
    for case in first_case..first_case + episodes {
        let s = socnav_policy::run_episode_summary(
            &mut env,
            policy,
            ResetOptions {
                phase: Phase::Test,
                case: Some(case),
                multiagent: true,
            },
        )
        .map_err(|e| e.to_string())?;
        n += u64::from(s.outcome == Outcome::ReachGoal);
    }
    Ok(n)
}
