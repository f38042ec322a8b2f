//! The crowd node on DDS ([`run_crowd_node`]): subscribes to odometry, the goal and the
//! tracked people (`people_msgs/People` or `hunav_msgs/Agents`, `crowd.people_source`),
//! answers each people frame with the policy's `Twist` through [`CrowdCore`], and stops
//! the robot on stale inputs, unusable inputs (reported, skipped) and shutdown.

use crate::config::{NodeConfig, PeopleSource};
use crate::crowd_node::{CrowdAnswer, CrowdCore};
use crate::goal_run::{NodeIo, NodeStats, publish_reported, shutdown_stops, take_all};
use crate::msgs::{Time, Twist};
use crate::msgs_perception::{Agents, People};
use crate::node_loop::{Gate, Reporter, Shutdown, StampGate, Watchdog};
use crate::transport::{Pub, TransportError};
use std::collections::VecDeque;
use std::time::{Duration, Instant};

enum Frame {
    People(People),
    Agents(Agents),
}

impl Frame {
    fn stamp(&self) -> Time {
        match self {
            Frame::People(p) => p.header.stamp,
            Frame::Agents(a) => a.header.stamp,
        }
    }
}

fn answer(
    a: CrowdAnswer,
    cmd: &Pub<Twist>,
    rep: &mut Reporter,
    stats: &mut NodeStats,
    last: &mut Option<String>,
) -> Result<(), TransportError> {
    match a.report {
        Some(r) if last.as_deref() != Some(r.as_str()) => {
            rep.report(&format!("stop: {r}"));
            *last = Some(r);
        }
        Some(_) => {}
        None if a.command.is_some() => *last = None,
        None => {}
    }
    if let Some(t) = a.command {
        publish_reported(cmd, t, rep, stats);
    }
    Ok(())
}

fn stop(why: String) -> CrowdAnswer {
    CrowdAnswer {
        command: Some(Twist::STOP),
        report: Some(why),
    }
}

/// Runs the crowd node until `shutdown` is raised.
pub fn run_crowd_node(
    config: &NodeConfig,
    mut core: CrowdCore,
    shutdown: &Shutdown,
) -> Result<NodeStats, TransportError> {
    let mut rep = Reporter::new(&format!("socnav-ros crowd ({})", config.node_name));
    let NodeIo {
        mut node,
        sensor,
        cmd,
        odom,
        goal,
        mut waiter,
    } = NodeIo::open(config)?;
    let t = &config.topics;
    let (mut people, mut agents) = (None, None);
    let source = match config.crowd.people_source {
        PeopleSource::People => {
            let mut s = node.subscription::<People>(&t.people, &sensor)?;
            waiter.register(&mut s)?;
            people = Some(s);
            format!("people {}", t.people)
        }
        PeopleSource::Hunav => {
            let mut s = node.subscription::<Agents>(&t.human_states, &sensor)?;
            waiter.register(&mut s)?;
            agents = Some(s);
            format!("HuNavSim agents {}", t.human_states)
        }
    };
    rep.report(&format!(
        "policy {}: listening: odometry {}, goal {}, {source}; commands on {}",
        core.name(),
        t.odom,
        t.goal,
        t.cmd_vel
    ));
    let mut watchdog = Watchdog::new(config);
    let mut gate = StampGate::new(config, false);
    let mut held: VecDeque<(Frame, Instant)> = VecDeque::new();
    let mut odom_at: Option<Instant> = None;
    let mut stats = NodeStats::default();
    let mut last: Option<String> = None;
    while !shutdown.raised() {
        waiter.wait(watchdog.period().min(Duration::from_millis(50)));
        let now = Instant::now();
        for m in take_all(&odom) {
            let a = match m {
                Ok(m) => {
                    odom_at = Some(Instant::now());
                    gate.odom(m.header.stamp);
                    core.odom(&m)
                }
                Err(why) => stop(why),
            };
            answer(a, &cmd, &mut rep, &mut stats, &mut last)?;
        }
        for m in take_all(&goal) {
            let a = match m {
                Ok(m) => {
                    gate.goal(m.header.stamp);
                    core.goal(&m)
                }
                Err(why) => stop(why),
            };
            answer(a, &cmd, &mut rep, &mut stats, &mut last)?;
        }
        let mut frames: Vec<Result<Frame, String>> = Vec::new();
        if let Some(s) = &people {
            frames.extend(take_all(s).into_iter().map(|m| m.map(Frame::People)));
        }
        if let Some(s) = &agents {
            frames.extend(take_all(s).into_iter().map(|m| m.map(Frame::Agents)));
        }
        for f in frames {
            match f {
                Ok(f) => held.push_back((f, Instant::now())),
                Err(why) => answer(stop(why), &cmd, &mut rep, &mut stats, &mut last)?,
            }
        }
        while let Some((frame, arrived)) = held.front() {
            let a = match gate.check(frame.stamp(), *arrived, now) {
                Gate::Hold => break,
                Gate::GiveUp(why) => stop(why),
                Gate::Go if watchdog.stale(odom_at, now) => stop(format!(
                    "odometry on {} is stale: none for {:.2} s",
                    t.odom,
                    odom_at.map_or(0.0, |a| now.duration_since(a).as_secs_f64())
                )),
                Gate::Go => match frame {
                    Frame::People(p) => core.people(p),
                    Frame::Agents(a) => core.agents(a),
                },
            };
            watchdog.frame(now);
            held.pop_front();
            answer(a, &cmd, &mut rep, &mut stats, &mut last)?;
        }
        if let Some(age) = watchdog.due(Instant::now()) {
            let a = stop(format!("no people frame for {age:.2} s: inputs are stale"));
            answer(a, &cmd, &mut rep, &mut stats, &mut last)?;
        }
    }
    shutdown_stops(&cmd, &mut rep, &mut stats);
    rep.report(&format!(
        "shutdown: published a stop; {} commands, {} reports",
        stats.commands,
        rep.count()
    ));
    stats.reports = rep.count();
    Ok(stats)
}
