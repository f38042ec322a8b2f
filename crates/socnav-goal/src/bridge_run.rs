//! The bridge runtime's message loop (paper IV): [`run`] reads rosbridge v2 JSON lines
//! (at most [`MAX_LINE_BYTES`] each, [`read_line_limited`]) and answers one `Twist` per
//! completed sensor frame, the subscriptions first; [`loopback_episode`] drives a
//! simulated robot through the very same messages, [`loopback_run`] a run of episodes.
//!
//! Safety: every input line the bridge cannot drive from (too long, not UTF-8, not JSON,
//! wrong fields, a scan or range without a usable reading, a missing or stale pose, no
//! goal) and every non-finite command publishes a zero `Twist`; the reason goes to the
//! caller's report (once while it repeats). Within the goal tolerance the robot stops.
//! The stdin/stdout plumbing is the caller's: any `BufRead` in, any `Write` out.

use crate::bridge::{BridgeError, MAX_LINE_BYTES, loopback, twist_line};
use crate::bridge_driver::{BridgeDriver, Bridges};
use crate::diff_drive::Command;
use crate::episode::episode_seed;
use crate::map::GoalMap;
use crate::world::{GoalOutcome, GoalWorld};
use std::io::{BufRead, Write};
use std::sync::Arc;

/// Why the bridge loop ended early.
#[derive(Debug, thiserror::Error)]
pub enum BridgeRunError {
    /// The input could not be read.
    #[error("reading the input: {0}")]
    Read(#[source] std::io::Error),
    /// The output could not be written.
    #[error(transparent)]
    Write(#[from] std::io::Error),
    /// The bridges could not be set up.
    #[error(transparent)]
    Bridge(#[from] BridgeError),
    /// The bridge answered a loopback frame without a command.
    #[error("the bridge answered no scan")]
    NoCommand,
    /// A loopback run of no episodes.
    #[error("a loopback run needs at least 1 episode")]
    NoEpisodes,
    /// Range topics for a loopback run, which publishes a `LaserScan`.
    #[error("the loopback publishes a LaserScan: range topics are not used")]
    LoopbackRangeTopics,
    /// A `Twist` line that does not parse back (loopback).
    #[error("twist without {field}: {line}")]
    Twist {
        /// The missing JSON pointer.
        field: &'static str,
        /// The line.
        line: String,
    },
}

/// Reads one line (up to and without `\n`) into `buf`, keeping at most `max` bytes (the
/// rest of a longer line is read and dropped). `Ok(None)` at the end of the input, else
/// whether the line was cut.
pub fn read_line_limited<R: BufRead>(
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
/// stops included). Every line that cannot be used stops the robot and hands
/// `line N: stop: REASON` to `report` (again only when the reason changes or after the
/// robot drove).
pub fn run<R: BufRead, W: Write>(
    d: &mut BridgeDriver,
    mut input: R,
    mut out: W,
    mut report: impl FnMut(&str),
) -> Result<u64, BridgeRunError> {
    let stop = Command { v: 0.0, omega: 0.0 };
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
        read_line_limited(&mut input, &mut buf, MAX_LINE_BYTES).map_err(BridgeRunError::Read)?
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
                    stop
                } else {
                    d.controller.act_observed(&obs, d.limits)
                };
                if c.v.is_finite() && c.omega.is_finite() {
                    c
                } else {
                    report(&format!("line {n}: stop: the controller gave {c:?}"));
                    stop
                }
            }
            Err(e) => {
                // A robot keeps talking: a bad message is reported and skipped, and
                // without a usable reading the only safe command is to stop.
                let why = e.to_string();
                if last_stop.as_deref() != Some(why.as_str()) {
                    report(&format!("line {n}: stop: {why}"));
                    last_stop = Some(why);
                }
                stop
            }
        };
        writeln!(out, "{}", twist_line(&d.config.cmd_topic, cmd))?;
        out.flush()?;
        sent += 1;
    }
    Ok(sent)
}

/// Parses a `Twist` publication back into a command (the loopback robot's side).
pub fn command_of(line: &str) -> Result<Command, BridgeRunError> {
    let v: serde_json::Value = serde_json::from_str(line).map_err(|_| BridgeRunError::Twist {
        field: "JSON",
        line: line.to_string(),
    })?;
    let get = |field: &'static str| {
        v.pointer(field)
            .and_then(serde_json::Value::as_f64)
            .ok_or_else(|| BridgeRunError::Twist {
                field,
                line: line.to_string(),
            })
    };
    Ok(Command {
        v: get("/msg/linear/x")?,
        omega: get("/msg/angular/z")?,
    })
}

/// One loopback episode: the world publishes (odometry, goal, a 360-beam scan), the
/// bridge answers, the world executes; returns the outcome and the commands sent. Call
/// [`BridgeDriver::for_map`] first.
pub fn loopback_episode(
    d: &mut BridgeDriver,
    map: &Arc<GoalMap>,
    seed: u64,
) -> Result<(GoalOutcome, u64), BridgeRunError> {
    let mut world = GoalWorld::new(Arc::clone(map), seed);
    let mut bridge = Bridges::new(d, None)?;
    d.controller.start();
    let c = d.config.clone();
    // Beyond the map's diagonal nothing is out of range: every beam returns.
    let range_max = crate::distance_scale(map) + 1.0;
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
        world.step(cmd.ok_or(BridgeRunError::NoCommand)?);
        steps += 1;
    }
    Ok((world.outcome, steps))
}

/// `episodes` loopback episodes on `map` (episode k on [`episode_seed`]`(first_seed, k)`),
/// `on_episode(seed, outcome, commands)` after each; returns how many reached the goal.
/// Sets `d` up for the map ([`BridgeDriver::for_map`]). Refused without episodes and with
/// range topics (the loopback publishes a scan).
pub fn loopback_run(
    d: &mut BridgeDriver,
    map: &Arc<GoalMap>,
    first_seed: u64,
    episodes: u64,
    mut on_episode: impl FnMut(u64, GoalOutcome, u64),
) -> Result<u64, BridgeRunError> {
    if episodes == 0 {
        return Err(BridgeRunError::NoEpisodes);
    }
    if !d.config.range_topics.is_empty() {
        return Err(BridgeRunError::LoopbackRangeTopics);
    }
    d.for_map(map);
    let mut reached = 0;
    for k in 0..episodes {
        let seed = episode_seed(first_seed, k);
        let (outcome, steps) = loopback_episode(d, map, seed)?;
        reached += u64::from(outcome == GoalOutcome::Reached);
        on_episode(seed, outcome, steps);
    }
    Ok(reached)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bridge_driver::{DriverError, DriverSettings};
    use crate::controller::SensingController;
    use crate::{DriveLimits, Observation, SensorLayout};

    /// Turns towards the goal at half speed.
    struct Homing(Vec<SensorLayout>);

    impl SensingController for Homing {
        fn layouts(&self) -> &[SensorLayout] {
            &self.0
        }
        fn start(&mut self) {}
        fn act_observed(&mut self, obs: &[Observation], l: DriveLimits) -> Command {
            let omega = (2.0 * obs[0].heading_error).clamp(-l.omega_max, l.omega_max);
            Command {
                v: 0.5 * l.v_max,
                omega,
            }
        }
    }

    fn driver(s: &DriverSettings) -> Result<BridgeDriver, DriverError> {
        BridgeDriver::new(Box::new(Homing(vec![SensorLayout::front3()])), s)
    }

    fn map() -> Arc<GoalMap> {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml");
        Arc::new(GoalMap::load(&p).unwrap())
    }

    #[test]
    fn stdin_messages_get_subscriptions_first_then_one_twist_per_scan() {
        let world = GoalWorld::new(map(), 1_000_000);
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
        let mut d = driver(&DriverSettings::default()).unwrap();
        let (mut out, mut reports) = (Vec::new(), Vec::new());
        let sent = run(&mut d, input.as_slice(), &mut out, |r| {
            reports.push(r.to_string())
        })
        .unwrap();
        assert_eq!(sent, 4);
        assert_eq!(reports.len(), 3, "{reports:?}");
        assert!(reports[1].starts_with("line 4: stop:"), "{reports:?}");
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
            (cmd.v - 0.5).abs() < 1e-12 && cmd.omega.abs() <= 2.0,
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
    fn bad_settings_name_the_field_and_loopback_drives_to_an_outcome() {
        let bad = |s: DriverSettings| driver(&s).err().unwrap().to_string();
        let e = bad(DriverSettings {
            v_max: 0.0,
            ..DriverSettings::default()
        });
        assert_eq!(e, "`v_max` = 0: allowed (0, 10]");
        let e = bad(DriverSettings {
            range_topics: vec!["/s0".into()],
            ..DriverSettings::default()
        });
        assert!(e.contains("1 topics for a model with 3 sensors"), "{e}");
        let e = bad(DriverSettings {
            goal: Some((f64::NAN, 0.0)),
            ..DriverSettings::default()
        });
        assert!(e.contains("needs two finite numbers"), "{e}");
        let map = map();
        let mut d = driver(&DriverSettings::default()).unwrap();
        d.for_map(&map);
        assert_eq!(d.config.sensor_offset, map.robot.radius);
        let (outcome, steps) = loopback_episode(&mut d, &map, 1_000_000).unwrap();
        assert!(outcome.is_terminal() && steps > 0);
        let mut seen = Vec::new();
        let reached = loopback_run(&mut d, &map, u64::MAX, 2, |seed, outcome, _| {
            seen.push((seed, outcome))
        })
        .unwrap();
        assert_eq!(seen.iter().map(|s| s.0).collect::<Vec<_>>(), [u64::MAX, 0]);
        let reached_seen = seen.iter().filter(|s| s.1 == GoalOutcome::Reached).count();
        assert_eq!(reached, reached_seen as u64);
        let e = loopback_run(&mut d, &map, 0, 0, |_, _, _| {}).unwrap_err();
        assert!(matches!(e, BridgeRunError::NoEpisodes), "{e}");
        let topics = DriverSettings {
            range_topics: (0..3).map(|k| format!("/s{k}")).collect(),
            ..DriverSettings::default()
        };
        let mut d = driver(&topics).unwrap();
        let e = loopback_run(&mut d, &map, 0, 1, |_, _, _| {}).unwrap_err();
        assert!(matches!(e, BridgeRunError::LoopbackRangeTopics), "{e}");
    }
}
