//! `socnav-ros sim` on DDS ([`run_sim`]): a [`SimWorld`] published as a robot's topics
//! (`/clock`, odometry, goal, and the scan or the people) and driven by `cmd_vel`, in
//! lock-step: it publishes one frame, waits for one `Twist`, steps, and so on, so the
//! result does not depend on timing. It first waits for the node to match every topic.

use crate::config::{NodeConfig, PeopleSource};
use crate::episodes::{EpisodeError, EpisodeRecord, run_episodes};
use crate::msgs::{Clock, Odometry, PoseStamped, Twist};
use crate::msgs_people::{Agents, People};
use crate::msgs_sensor::LaserScan;
use crate::sim_worlds::{Sensor, SimWorld, StepFrame};
use crate::transport::{Pub, RosNode, TransportError, Waiter, qos_profile};
use std::time::{Duration, Instant};

/// How the simulator waits.
#[derive(Clone, Copy, Debug)]
pub struct SimTiming {
    /// Longest wait for the node's endpoints to match.
    pub connect: Duration,
    /// Longest wait for the command of one frame.
    pub command: Duration,
}

impl Default for SimTiming {
    fn default() -> Self {
        Self {
            connect: Duration::from_secs(60),
            command: Duration::from_secs(20),
        }
    }
}

/// Why the simulator stopped.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// DDS setup or publication.
    #[error(transparent)]
    Transport(#[from] TransportError),
    /// An episode could not go on.
    #[error(transparent)]
    Episode(#[from] EpisodeError),
}

enum SensorPub {
    Scan(Pub<LaserScan>),
    People(Pub<People>),
    Agents(Pub<Agents>),
}

/// Runs `sim` over DDS with `config`'s topics and QoS (the sensor topic is the scan for a
/// goal world, the people or agents topic of `crowd.people_source` for a crowd world);
/// `keep_commands` records every command received.
pub fn run_sim(
    config: &NodeConfig,
    sim: &mut dyn SimWorld,
    crowd: bool,
    timing: SimTiming,
    keep_commands: bool,
    on_episode: impl FnMut(&EpisodeRecord),
) -> Result<Vec<EpisodeRecord>, SimError> {
    let mut node = RosNode::new(config, &format!("{}_sim", config.node_name))?;
    let q = &config.qos;
    let (sensor_q, goal_q, cmd_q) = (
        qos_profile(q.sensor, q.depth),
        qos_profile(q.goal, q.depth),
        qos_profile(q.command, q.depth),
    );
    let t = &config.topics;
    let clock = node.publisher::<Clock>(&t.clock, &sensor_q)?;
    let odom = node.publisher::<Odometry>(&t.odom, &sensor_q)?;
    let goal = node.publisher::<PoseStamped>(&t.goal, &goal_q)?;
    let sensor = if !crowd {
        SensorPub::Scan(node.publisher::<LaserScan>(&t.scan, &sensor_q)?)
    } else if config.crowd.people_source == PeopleSource::Hunav {
        SensorPub::Agents(node.publisher::<Agents>(&t.human_states, &sensor_q)?)
    } else {
        SensorPub::People(node.publisher::<People>(&t.people, &sensor_q)?)
    };
    let mut cmd = node.subscription::<Twist>(&t.cmd_vel, &cmd_q)?;
    let mut waiter = Waiter::new()?;
    waiter.register(&mut cmd)?;
    eprintln!(
        "socnav-ros sim: waiting for a node on {}, {} and {}",
        t.odom, t.goal, t.cmd_vel
    );
    node.wait_subscriber(&odom, timing.connect)?;
    node.wait_subscriber(&goal, timing.connect)?;
    match &sensor {
        SensorPub::Scan(p) => node.wait_subscriber(p, timing.connect)?,
        SensorPub::People(p) => node.wait_subscriber(p, timing.connect)?,
        SensorPub::Agents(p) => node.wait_subscriber(p, timing.connect)?,
    }
    node.wait_publisher(&cmd, timing.connect)?;
    // Both directions of discovery: give the node's readers time to match our writers.
    std::thread::sleep(Duration::from_millis(1000));
    while let Ok(Some(_)) = cmd.take() {}
    let mut publish = |f: &StepFrame| -> Result<Twist, String> {
        let e = |e: TransportError| e.to_string();
        clock
            .publish(Clock {
                clock: f.odom.header.stamp,
            })
            .map_err(e)?;
        odom.publish(f.odom.clone()).map_err(e)?;
        goal.publish(f.goal.clone()).map_err(e)?;
        match (&sensor, &f.sensor) {
            (SensorPub::Scan(p), Sensor::Scan(s)) => p.publish(s.clone()).map_err(e)?,
            (SensorPub::People(p), Sensor::People(s)) => p.publish(s.clone()).map_err(e)?,
            (SensorPub::Agents(p), Sensor::Agents(s)) => p.publish(s.clone()).map_err(e)?,
            _ => return Err("the world's sensor frame is not of the published kind".into()),
        }
        let end = Instant::now() + timing.command;
        loop {
            match cmd.take() {
                Ok(Some(t)) => return Ok(t),
                Ok(None) => {}
                Err(e) => return Err(format!("a command that does not decode: {e}")),
            }
            let now = Instant::now();
            if now >= end {
                return Err(format!(
                    "no command on {} within {} s",
                    cmd.topic(),
                    timing.command.as_secs_f64()
                ));
            }
            waiter.wait((end - now).min(Duration::from_millis(50)));
        }
    };
    Ok(run_episodes(sim, &mut publish, keep_commands, on_episode)?)
}
