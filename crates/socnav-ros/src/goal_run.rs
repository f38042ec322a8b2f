//! The goal-seeking node on DDS ([`run_goal_node`]): subscribes to odometry, the goal and
//! a scan (or one `Range` topic per sensor) with the QoS of `node.toml`, answers each
//! completed sensor frame with a `Twist` on `cmd_vel` through [`GoalCore`], and publishes
//! zero velocity on stale inputs (watchdog), on every input it cannot use (reported on
//! stderr and skipped, including samples that do not decode), and on shutdown.

use crate::config::NodeConfig;
use crate::goal_node::{Answer, GoalCore, GoalInput};
use crate::msgs::{Odometry, PoseStamped, Time, Twist};
use crate::msgs_perception::{LaserScan, Range};
use crate::node_loop::{Gate, Reporter, Shutdown, StampGate, Watchdog};
use crate::transport::{Pub, RosNode, Sub, TransportError, Waiter, qos_profile};
use ros2_client::QosProfile;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// A held sensor frame.
enum Frame {
    Scan(LaserScan),
    Range(usize, Range),
}

impl Frame {
    fn stamp(&self) -> Time {
        match self {
            Frame::Scan(s) => s.header.stamp,
            Frame::Range(_, r) => r.header.stamp,
        }
    }
}

/// Counts of a node run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NodeStats {
    /// Commands published (stops included).
    pub commands: u64,
    /// Problems reported.
    pub reports: u64,
}

/// Publishes `a`'s command and reports its problem.
fn answer(
    a: Answer,
    cmd: &crate::transport::Pub<Twist>,
    rep: &mut Reporter,
    stats: &mut NodeStats,
) -> Result<(), TransportError> {
    if let Some(r) = a.report {
        rep.report(&format!("stop: {r}"));
    }
    if let Some(c) = a.command {
        publish_reported(cmd, Twist::planar(c.v, 0.0, c.omega), rep, stats);
    }
    Ok(())
}

/// Publishes `t`; a failed publication (e.g. a reliable send window that stayed full) is
/// reported and the node goes on: the next frame answers again.
pub fn publish_reported(
    cmd: &crate::transport::Pub<Twist>,
    t: Twist,
    rep: &mut Reporter,
    stats: &mut NodeStats,
) {
    match cmd.publish(t) {
        Ok(()) => stats.commands += 1,
        Err(e) => rep.report(&format!("{e}: this command was not sent")),
    }
}

/// The stop at shutdown: sent three times 0.2 s apart (a repeated stop is still a stop),
/// then 0.5 s for the reliable writer to deliver it before the participant goes.
pub fn shutdown_stops(
    cmd: &crate::transport::Pub<Twist>,
    rep: &mut Reporter,
    stats: &mut NodeStats,
) {
    for _ in 0..3 {
        publish_reported(cmd, Twist::STOP, rep, stats);
        std::thread::sleep(Duration::from_millis(200));
    }
    std::thread::sleep(Duration::from_millis(500));
}

/// Every waiting sample of `sub`; one that does not decode (a message of the wrong size
/// or type) is an `Err` with the reason.
pub fn take_all<T: crate::msgs::RosType>(sub: &Sub<T>) -> Vec<Result<T, String>> {
    let mut out = Vec::new();
    loop {
        match sub.take() {
            Ok(Some(m)) => out.push(Ok(m)),
            Ok(None) => return out,
            Err(e) => out.push(Err(format!(
                "{} on {}: a sample that does not decode ({e}): skipped",
                T::dds_type_name(),
                sub.topic()
            ))),
        }
    }
}

/// What both nodes open first: the node, the sensor QoS (for their own sensor topics), the
/// command publisher, and the odometry and goal subscriptions registered with one waiter.
pub struct NodeIo {
    /// The ROS 2 node.
    pub node: RosNode,
    /// The sensor topics' QoS of `node.toml`.
    pub sensor: QosProfile,
    /// `cmd_vel`.
    pub cmd: Pub<Twist>,
    /// Odometry.
    pub odom: Sub<Odometry>,
    /// Goal poses.
    pub goal: Sub<PoseStamped>,
    /// Wakes on odometry and goals (and on what the node registers next).
    pub waiter: Waiter,
}

impl NodeIo {
    /// Opens them with `config`'s names, topics and QoS.
    pub fn open(config: &NodeConfig) -> Result<Self, TransportError> {
        let mut node = RosNode::new(config, &config.node_name)?;
        let (q, t) = (&config.qos, &config.topics);
        let sensor = qos_profile(q.sensor, q.depth);
        let cmd = node.publisher::<Twist>(&t.cmd_vel, &qos_profile(q.command, q.depth))?;
        let mut odom = node.subscription::<Odometry>(&t.odom, &sensor)?;
        let mut goal = node.subscription::<PoseStamped>(&t.goal, &qos_profile(q.goal, q.depth))?;
        let mut waiter = Waiter::new()?;
        waiter.register(&mut odom)?;
        waiter.register(&mut goal)?;
        Ok(Self {
            node,
            sensor,
            cmd,
            odom,
            goal,
            waiter,
        })
    }
}

/// Runs the goal node until `shutdown` is raised.
pub fn run_goal_node(
    config: &NodeConfig,
    mut core: GoalCore,
    shutdown: &Shutdown,
) -> Result<NodeStats, TransportError> {
    let mut rep = Reporter::new(&format!("socnav-ros goal ({})", config.node_name));
    let NodeIo {
        mut node,
        sensor,
        cmd,
        odom,
        goal,
        mut waiter,
    } = NodeIo::open(config)?;
    let t = &config.topics;
    let mut scan = None;
    let mut ranges = Vec::new();
    if t.ranges.is_empty() {
        let mut s = node.subscription::<LaserScan>(&t.scan, &sensor)?;
        waiter.register(&mut s)?;
        scan = Some(s);
    } else {
        for r in &t.ranges {
            let mut s = node.subscription::<Range>(r, &sensor)?;
            waiter.register(&mut s)?;
            ranges.push(s);
        }
    }
    let mut watchdog = Watchdog::new(config);
    let mut gate = StampGate::new(config, config.goal.goal.is_some());
    let mut held: VecDeque<(Frame, Instant)> = VecDeque::new();
    let mut odom_at: Option<Instant> = None;
    let mut stats = NodeStats::default();
    rep.report(&format!(
        "listening: odometry {}, goal {}, {}; commands on {}",
        t.odom,
        t.goal,
        if t.ranges.is_empty() {
            format!("scan {}", t.scan)
        } else {
            format!("ranges {}", t.ranges.join(", "))
        },
        t.cmd_vel
    ));
    while !shutdown.raised() {
        waiter.wait(watchdog.period().min(Duration::from_millis(50)));
        let now = Instant::now();
        // Poses and goals first, so that a frame sees the latest of them.
        for m in take_all(&odom) {
            let a = match m {
                Ok(m) => {
                    odom_at = Some(Instant::now());
                    gate.odom(m.header.stamp);
                    core.handle(GoalInput::Odom(&m))
                }
                Err(why) => core.stop(why),
            };
            answer(a, &cmd, &mut rep, &mut stats)?;
        }
        for m in take_all(&goal) {
            let a = match m {
                Ok(m) => {
                    gate.goal(m.header.stamp);
                    core.handle(GoalInput::Goal(&m))
                }
                Err(why) => core.stop(why),
            };
            answer(a, &cmd, &mut rep, &mut stats)?;
        }
        let mut frames: Vec<Result<Frame, String>> = Vec::new();
        if let Some(s) = &scan {
            frames.extend(take_all(s).into_iter().map(|m| m.map(Frame::Scan)));
        }
        for (i, s) in ranges.iter().enumerate() {
            frames.extend(
                take_all(s)
                    .into_iter()
                    .map(|m| m.map(|r| Frame::Range(i, r))),
            );
        }
        for f in frames {
            match f {
                Ok(f) => held.push_back((f, Instant::now())),
                Err(why) => {
                    let a = core.stop(why);
                    answer(a, &cmd, &mut rep, &mut stats)?;
                }
            }
        }
        while let Some((frame, arrived)) = held.front() {
            let a = match gate.check(frame.stamp(), *arrived, now) {
                Gate::Hold => break,
                Gate::GiveUp(why) => core.stop(why),
                Gate::Go if watchdog.stale(odom_at, now) => core.stop(format!(
                    "odometry on {} is stale: none for {:.2} s",
                    t.odom,
                    odom_at.map_or(0.0, |a| now.duration_since(a).as_secs_f64())
                )),
                Gate::Go => match frame {
                    Frame::Scan(s) => core.handle(GoalInput::Scan(s)),
                    Frame::Range(i, r) => core.handle(GoalInput::Range(*i, r)),
                },
            };
            watchdog.frame(now);
            held.pop_front();
            answer(a, &cmd, &mut rep, &mut stats)?;
        }
        if let Some(age) = watchdog.due(Instant::now()) {
            let a = core.stop(format!("no sensor frame for {age:.2} s: inputs are stale"));
            answer(a, &cmd, &mut rep, &mut stats)?;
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
