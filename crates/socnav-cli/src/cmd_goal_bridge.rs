//! `socnav goal bridge`: a learned goal-seeking controller on a real robot (paper IV).
//!
//! rosbridge v2 JSON lines come in on stdin (`LaserScan` or one `Range` per sensor,
//! `Odometry`, the goal as `PoseStamped`), `Twist` commands go out on stdout, one per
//! completed sensor frame; the subscriptions are sent first. Message handling lives in
//! `socnav_goal::bridge`; this module adds the controller, the goal tolerance and the
//! loopback mode, which drives a simulated robot through the very same messages.
#![allow(clippy::print_stdout)]

use crate::cmd_goal::load_map;
use crate::cmd_goal_args::{GoalBridgeArgs, GoalPolicy};
use anyhow::{Context, bail};
use socnav_goal::bridge::{loopback, twist_line};
use socnav_goal::{
    Bridge, BridgeConfig, BridgeError, Command, DriveLimits, GoalOutcome, GoalWorld, Observation,
    SensorLayout, SensorProfile,
};
use socnav_goal_learn::{DqnController, SensingController, SlEnsemble};
use socnav_sim::Vec2;
use std::io::{BufRead, Write};
use std::sync::Arc;

/// What the bridge drives with, checked once.
struct Driver {
    controller: Box<dyn SensingController>,
    /// Topics and conversion, with the controller's first sensor layout.
    config: BridgeConfig,
    /// Every sensor layout the controller reads (an ensemble may mix them): one bridge
    /// each, all fed the same messages.
    layouts: Vec<SensorLayout>,
    goal: Option<Vec2>,
    tolerance: f64,
    limits: DriveLimits,
}

fn driver(a: &GoalBridgeArgs) -> anyhow::Result<Driver> {
    let controller: Box<dyn SensingController> = match a.policy {
        GoalPolicy::Sl => Box::new(SlEnsemble::load(&a.model)?),
        GoalPolicy::Dqn => Box::new(DqnController::load(&a.model)?),
        GoalPolicy::Expert => {
            bail!("--policy expert plans on the map and cannot drive from sensors; use sl or dqn")
        }
    };
    let check = |name: &str, v: f64, lo: f64, hi: f64, open: bool| {
        let ok = v.is_finite() && v <= hi && if open { v > lo } else { v >= lo };
        if ok {
            Ok(())
        } else {
            let l = if open { "(" } else { "[" };
            Err(anyhow::anyhow!("--{name} {v}: allowed {l}{lo}, {hi}]"))
        }
    };
    check("goal-tolerance", a.goal_tolerance, 0.0, 10.0, true)?;
    check("sensor-offset", a.sensor_offset, 0.0, 5.0, false)?;
    check("v-max", a.v_max, 0.0, 10.0, true)?;
    check("omega-max", a.omega_max, 0.0, 20.0, true)?;
    let layouts = controller.layouts().to_vec();
    let layout = layouts[0].clone();
    if !a.range_topics.is_empty() && layouts.len() > 1 {
        bail!(
            "--range-topics: the model's members read {} different sensor layouts; one Range topic per sensor needs a model with one (use a LaserScan)",
            layouts.len()
        );
    }
    if !a.range_topics.is_empty() && a.range_topics.len() != layout.angles.len() {
        bail!(
            "--range-topics: {} topics for a model with {} sensors (one topic per sensor, in the layout's order)",
            a.range_topics.len(),
            layout.angles.len()
        );
    }
    let goal = match a.goal.as_deref() {
        None => None,
        Some([x, y]) if x.is_finite() && y.is_finite() => Some(Vec2::new(*x, *y)),
        Some(g) => bail!("--goal {g:?}: needs two finite numbers X,Y"),
    };
    Ok(Driver {
        controller,
        config: BridgeConfig {
            layout,
            scan_topic: a.scan_topic.clone(),
            range_topics: a.range_topics.clone(),
            odom_topic: a.odom_topic.clone(),
            goal_topic: a.goal_topic.clone(),
            cmd_topic: a.cmd_topic.clone(),
            sensor_offset: a.sensor_offset,
            profile: a.amigobot_ranges.then_some(SensorProfile::AMIGOBOT),
        },
        layouts,
        goal,
        tolerance: a.goal_tolerance,
        limits: DriveLimits {
            v_min: 0.0,
            v_max: a.v_max,
            omega_max: a.omega_max,
        },
    })
}

/// One [`Bridge`] per sensor layout of the controller, fed the same messages: a frame is
/// complete when all of them complete it (they do on the same scan).
struct Bridges(Vec<Bridge>);

impl Bridges {
    fn new(d: &Driver, goal: Option<Vec2>) -> anyhow::Result<Self> {
        let one = |layout: &SensorLayout| {
            Bridge::new(
                BridgeConfig {
                    layout: layout.clone(),
                    ..d.config.clone()
                },
                goal,
            )
        };
        Ok(Self(d.layouts.iter().map(one).collect::<Result<_, _>>()?))
    }

    fn opening_lines(&self) -> Vec<String> {
        self.0[0].opening_lines()
    }

    fn goal(&self) -> Option<Vec2> {
        self.0[0].goal()
    }

    /// Every bridge handles `line`; the observations (one per layout) when a frame is done.
    fn handle(&mut self, line: &str) -> Result<Option<Vec<Observation>>, BridgeError> {
        let results: Vec<_> = self.0.iter_mut().map(|b| b.handle(line)).collect();
        let mut obs = Vec::with_capacity(results.len());
        for r in results {
            match r? {
                Some(o) => obs.push(o),
                None => return Ok(None),
            }
        }
        Ok(Some(obs))
    }
}

/// Runs the bridge over `input` until it ends; returns the commands sent.
fn run<R: BufRead, W: Write>(d: &mut Driver, input: R, mut out: W) -> anyhow::Result<u64> {
    let mut bridge = Bridges::new(d, d.goal)?;
    for l in bridge.opening_lines() {
        writeln!(out, "{l}")?;
    }
    out.flush()?;
    d.controller.start();
    let mut goal = bridge.goal();
    let mut sent = 0;
    for (n, line) in input.lines().enumerate() {
        let line = line.context("reading stdin")?;
        if line.trim().is_empty() {
            continue;
        }
        let handled = bridge.handle(&line);
        if bridge.goal() != goal {
            // A new goal starts a new run: forget the previous frame (reading changes,
            // last command), as at the start of an episode.
            goal = bridge.goal();
            d.controller.start();
        }
        let obs = match handled {
            Ok(Some(obs)) => obs,
            Ok(None) => continue,
            Err(e) => {
                // A robot keeps talking: a bad message is reported and skipped.
                eprintln!("line {}: {e}", n + 1);
                continue;
            }
        };
        let cmd = if obs[0].goal_distance <= d.tolerance {
            Command { v: 0.0, omega: 0.0 }
        } else {
            d.controller.act_observed(&obs, d.limits)
        };
        writeln!(out, "{}", twist_line(&d.config.cmd_topic, cmd))?;
        out.flush()?;
        sent += 1;
    }
    Ok(sent)
}

/// Parses a `Twist` publication back into a command (the loopback robot's side).
fn command_of(line: &str) -> anyhow::Result<Command> {
    let v: serde_json::Value = serde_json::from_str(line)?;
    let get = |p: &str| {
        v.pointer(p)
            .and_then(serde_json::Value::as_f64)
            .with_context(|| format!("twist without {p}: {line}"))
    };
    Ok(Command {
        v: get("/msg/linear/x")?,
        omega: get("/msg/angular/z")?,
    })
}

/// One loopback episode: the world publishes, the bridge answers, the world executes.
fn loopback_episode(
    d: &mut Driver,
    map: &Arc<socnav_goal::GoalMap>,
    seed: u64,
) -> anyhow::Result<(GoalOutcome, u64)> {
    let mut world = GoalWorld::new(Arc::clone(map), seed);
    let mut bridge = Bridges::new(d, None)?;
    d.controller.start();
    let c = d.config.clone();
    let mut steps = 0;
    while !world.outcome.is_terminal() {
        let mut cmd = None;
        for line in [
            loopback::odometry_line(&world, &c.odom_topic),
            loopback::goal_line(&world, &c.goal_topic),
            loopback::scan_line(&world, &c.scan_topic, 360, 10.0),
        ] {
            if let Some(obs) = bridge.handle(&line)? {
                let chosen = d.controller.act_observed(&obs, d.limits);
                cmd = Some(command_of(&twist_line(&c.cmd_topic, chosen))?);
            }
        }
        world.step(cmd.context("the bridge answered no scan")?);
        steps += 1;
    }
    Ok((world.outcome, steps))
}

/// `socnav goal bridge`.
pub fn bridge(a: GoalBridgeArgs) -> anyhow::Result<()> {
    let mut d = driver(&a)?;
    let Some(path) = &a.loopback else {
        let sent = run(&mut d, std::io::stdin().lock(), std::io::stdout().lock())?;
        eprintln!("input ended after {sent} commands");
        return Ok(());
    };
    if !d.config.range_topics.is_empty() {
        bail!("--loopback publishes a LaserScan; leave out --range-topics");
    }
    let map = load_map(path)?;
    d.limits = map.robot.limits();
    d.config.sensor_offset = map.robot.radius;
    let mut reached = 0;
    for k in 0..a.episodes {
        let (outcome, steps) = loopback_episode(&mut d, &map, a.seed.wrapping_add(k))?;
        reached += u64::from(outcome == GoalOutcome::Reached);
        println!(
            "seed {}: {outcome:?} after {steps} commands",
            a.seed.wrapping_add(k)
        );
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

    fn root() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    fn args(policy: GoalPolicy, model: &str) -> GoalBridgeArgs {
        GoalBridgeArgs {
            policy,
            model: root().join(model),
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
    fn stdin_messages_get_subscriptions_first_then_one_twist_per_scan() {
        let map = load_map(&root().join("maps/open.toml")).unwrap();
        let world = GoalWorld::new(Arc::clone(&map), 1_000_000);
        let input = [
            loopback::scan_line(&world, "/scan", 360, 10.0), // before the pose: no command
            loopback::odometry_line(&world, "/odom"),
            loopback::goal_line(&world, "/goal_pose"),
            "garbage".to_string(), // reported and skipped
            loopback::scan_line(&world, "/scan", 360, 10.0),
        ]
        .join("\n");
        let mut d = driver(&args(GoalPolicy::Dqn, "models/goal-dqn.safetensors")).unwrap();
        let mut out = Vec::new();
        let sent = run(&mut d, input.as_bytes(), &mut out).unwrap();
        assert_eq!(sent, 1);
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].contains("\"subscribe\"") && lines[0].contains("/odom"));
        assert!(
            lines
                .iter()
                .any(|l| l.contains("sensor_msgs/msg/LaserScan"))
        );
        let cmd = command_of(lines.last().unwrap()).unwrap();
        assert!(
            (0.0..=1.0).contains(&cmd.v) && cmd.omega.abs() <= 2.0,
            "{cmd:?}"
        );
    }

    #[test]
    fn learned_controllers_reach_the_goal_through_the_bridge_as_in_simulation() {
        let map = load_map(&root().join("maps/open.toml")).unwrap();
        for (policy, model) in [
            (GoalPolicy::Dqn, "models/goal-dqn.safetensors"),
            (GoalPolicy::Sl, "models/goal-sl.safetensors"),
        ] {
            let mut d = driver(&args(policy, model)).unwrap();
            d.config.sensor_offset = map.robot.radius;
            d.limits = map.robot.limits();
            let mut direct =
                crate::cmd_goal::controller(policy, Some(&root().join(model)), &map).unwrap();
            let (mut via_bridge, mut in_sim) = (0, 0);
            for seed in 1_000_000..1_000_010 {
                let (o, _) = loopback_episode(&mut d, &map, seed).unwrap();
                via_bridge += usize::from(o == GoalOutcome::Reached);
                let r = socnav_goal_learn::run_episode(&map, seed, direct.as_mut(), None);
                in_sim += usize::from(r.outcome == GoalOutcome::Reached);
            }
            // The scan has more beams than the simulated sweeps, so episodes may differ
            // a little, not the controller's competence.
            assert!(
                via_bridge + 2 >= in_sim && via_bridge >= 6,
                "{policy:?}: {via_bridge}/10 through the bridge, {in_sim}/10 in simulation"
            );
        }
    }

    #[test]
    fn bad_bridge_arguments_name_the_flag() {
        let mut a = args(GoalPolicy::Dqn, "models/goal-dqn.safetensors");
        a.v_max = 0.0;
        let e = driver(&a).err().unwrap().to_string();
        assert!(e.contains("--v-max 0: allowed (0, 10]"), "{e}");
        let mut a = args(GoalPolicy::Dqn, "models/goal-dqn.safetensors");
        a.range_topics = vec!["/s0".into()];
        let e = driver(&a).err().unwrap().to_string();
        assert!(e.contains("1 topics for a model with 3 sensors"), "{e}");
        // The shipped SL model mixes members on fan6 and fan12: one Range topic per sensor
        // cannot feed both, a LaserScan can (one converter per layout).
        let mut a = args(GoalPolicy::Sl, "models/goal-sl.safetensors");
        a.range_topics = (0..6).map(|k| format!("/s{k}")).collect();
        let e = driver(&a).err().unwrap().to_string();
        assert!(e.contains("read 2 different sensor layouts"), "{e}");
        assert_eq!(
            driver(&args(GoalPolicy::Sl, "models/goal-sl.safetensors"))
                .unwrap()
                .layouts,
            [SensorLayout::fan6(), SensorLayout::fan12()]
        );
        let e = driver(&args(GoalPolicy::Expert, "x"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("cannot drive from sensors"), "{e}");
    }
}
