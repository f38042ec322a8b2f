//! `socnav goal bridge`: a learned goal-seeking controller on a real robot (paper IV).
//!
//! rosbridge v2 JSON lines come in on stdin (`LaserScan` or one `Range` per sensor,
//! `Odometry`, the goal as `PoseStamped`), `Twist` commands go out on stdout, one per
//! completed sensor frame; the subscriptions are sent first. Message handling lives in
//! `socnav_goal::bridge`; this module adds the controller, the goal tolerance and the
//! loopback mode, which drives a simulated robot through the very same messages.
//!
//! Safety: every input line the bridge cannot drive from (not UTF-8, not JSON, wrong
//! fields, a scan or range without a usable reading, a missing or stale pose, no goal)
//! publishes a zero `Twist` and prints the reason on stderr (once while it repeats);
//! see `socnav_goal::bridge` for the rules and bounds.
#![allow(clippy::print_stdout)]

use crate::cmd_goal::load_map;
use crate::cmd_goal_args::{GoalBridgeArgs, GoalPolicy};
use anyhow::{Context, bail};
use socnav_goal::bridge::{BridgeReply, MAX_LINE_BYTES, loopback, twist_line};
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
    let goal = match a.goal {
        None => None,
        Some((x, y)) if x.is_finite() && y.is_finite() => Some(Vec2::new(x, y)),
        Some((x, y)) => bail!("--goal {x},{y}: needs two finite numbers X,Y"),
    };
    if a.loopback.is_some() && a.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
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

    /// Every bridge handles `line`: the observations (one per layout) when a usable frame
    /// is done, `Err` (stop) when any bridge cannot use the line, `Ok(None)` otherwise.
    fn handle(&mut self, line: &[u8]) -> Result<Option<Vec<Observation>>, BridgeError> {
        let replies: Vec<_> = self.0.iter_mut().map(|b| b.handle_bytes(line)).collect();
        let mut obs = Vec::with_capacity(replies.len());
        let mut quiet = false;
        for r in replies {
            match r {
                BridgeReply::Stop(e) => return Err(e),
                BridgeReply::Drive(o) => obs.push(o),
                BridgeReply::Quiet => quiet = true,
            }
        }
        Ok((!quiet).then_some(obs))
    }
}

/// Reads one line (up to and without `\n`) into `buf`, keeping at most `max` bytes (the
/// rest of a longer line is read and dropped). `Ok(None)` at the end of the input, else
/// whether the line was cut.
fn read_line_limited<R: BufRead>(
    r: &mut R,
    buf: &mut Vec<u8>,
    max: usize,
) -> std::io::Result<Option<bool>> {
    buf.clear();
    let (mut any, mut cut) = (false, false);
    loop {
        let chunk = match r.fill_buf() {
            Ok(c) => c,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        if chunk.is_empty() {
            return Ok(any.then_some(cut));
        }
        any = true;
        let (part, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (&chunk[..i], Some(i + 1)),
            None => (chunk, None),
        };
        let room = max.saturating_sub(buf.len());
        cut |= part.len() > room;
        buf.extend_from_slice(&part[..part.len().min(room)]);
        let used = done.unwrap_or(chunk.len());
        r.consume(used);
        if done.is_some() {
            return Ok(Some(cut));
        }
    }
}

/// Runs the bridge over `input` until it ends; returns the commands sent (zero-velocity
/// stops included). Every line that cannot be used stops the robot with its reason on
/// stderr (printed again only when the reason changes or after the robot drove).
fn run<R: BufRead, W: Write>(d: &mut Driver, mut input: R, mut out: W) -> anyhow::Result<u64> {
    let mut bridge = Bridges::new(d, d.goal)?;
    for l in bridge.opening_lines() {
        writeln!(out, "{l}")?;
    }
    out.flush()?;
    d.controller.start();
    let mut goal = bridge.goal();
    let mut sent = 0;
    let mut last_stop: Option<String> = None;
    let mut buf = Vec::new();
    let mut n = 0u64;
    while let Some(cut) =
        read_line_limited(&mut input, &mut buf, MAX_LINE_BYTES).context("reading stdin")?
    {
        n += 1;
        let handled = if cut {
            Err(BridgeError::Encoding {
                problem: format!("longer than {MAX_LINE_BYTES} bytes: skipped"),
            })
        } else if buf.trim_ascii().is_empty() {
            continue;
        } else {
            bridge.handle(&buf)
        };
        if bridge.goal() != goal {
            // A new goal starts a new run: forget the previous frame (reading changes,
            // last command), as at the start of an episode.
            goal = bridge.goal();
            d.controller.start();
        }
        let cmd = match handled {
            Ok(None) => continue,
            Ok(Some(obs)) => {
                last_stop = None;
                let c = if obs[0].goal_distance <= d.tolerance {
                    Command { v: 0.0, omega: 0.0 }
                } else {
                    d.controller.act_observed(&obs, d.limits)
                };
                if c.v.is_finite() && c.omega.is_finite() {
                    c
                } else {
                    eprintln!("line {n}: stop: the controller gave {c:?}");
                    Command { v: 0.0, omega: 0.0 }
                }
            }
            Err(e) => {
                // A robot keeps talking: a bad message is reported and skipped, and
                // without a usable reading the only safe command is to stop.
                let why = e.to_string();
                if last_stop.as_deref() != Some(why.as_str()) {
                    eprintln!("line {n}: stop: {why}");
                    last_stop = Some(why);
                }
                Command { v: 0.0, omega: 0.0 }
            }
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
    // Beyond the map's diagonal nothing is out of range: every beam returns.
    let range_max = socnav_goal::distance_scale(map) + 1.0;
    let mut steps = 0;
    while !world.outcome.is_terminal() {
        let mut cmd = None;
        for line in [
            loopback::odometry_line(&world, &c.odom_topic),
            loopback::goal_line(&world, &c.goal_topic),
            loopback::scan_line(&world, &c.scan_topic, 360, range_max),
        ] {
            if let Some(obs) = bridge.handle(line.as_bytes())? {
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
        let mut input = [
            loopback::scan_line(&world, "/scan", 360, 20.0), // before the pose: stop
            loopback::odometry_line(&world, "/odom"),
            loopback::goal_line(&world, "/goal_pose"),
            "garbage".to_string(), // reported, skipped, stop
        ]
        .join("\n")
        .into_bytes();
        input.extend_from_slice(b"\n\xff\xfe not UTF-8\n\n"); // stop; an empty line is ignored
        input.extend_from_slice(loopback::scan_line(&world, "/scan", 360, 20.0).as_bytes());
        let mut d = driver(&args(GoalPolicy::Dqn, "models/goal-dqn.safetensors")).unwrap();
        let mut out = Vec::new();
        let sent = run(&mut d, input.as_slice(), &mut out).unwrap();
        assert_eq!(sent, 4);
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let twists: Vec<Command> = lines
            .iter()
            .filter(|l| l.contains("/cmd_vel") && l.contains("publish"))
            .map(|l| command_of(l).unwrap())
            .collect();
        assert_eq!(twists[..3], [Command { v: 0.0, omega: 0.0 }; 3]);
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
    fn long_lines_are_cut_and_the_rest_of_the_input_still_read() {
        let mut input: &[u8] = b"abcdef\nxy\nlast";
        let mut buf = Vec::new();
        assert_eq!(
            read_line_limited(&mut input, &mut buf, 3).unwrap(),
            Some(true)
        );
        assert_eq!(buf, b"abc");
        assert_eq!(
            read_line_limited(&mut input, &mut buf, 3).unwrap(),
            Some(false)
        );
        assert_eq!(buf, b"xy");
        assert_eq!(
            read_line_limited(&mut input, &mut buf, 3).unwrap(),
            Some(true)
        );
        assert_eq!(read_line_limited(&mut input, &mut buf, 3).unwrap(), None);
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
