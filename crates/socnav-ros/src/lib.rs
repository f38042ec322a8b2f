//! socnav on a robot: native ROS 2 nodes in pure Rust (`ros2-client` over RustDDS, no ROS
//! installation, no C library) for the goal-seeking controllers and the crowd policies,
//! and socnav's simulated worlds published over DDS to run them closed-loop.
//!
//! - [`msgs`], [`msgs_sensor`], [`msgs_people`]: the ROS message types as serde structs
//!   (CDR on the wire, [`cdr`]).
//! - [`config`]: `node.toml` (topics, QoS, frames, rates, distribution, domain).
//! - [`transport`]: the DDS node, loopback-only when asked.
//! - [`goal_node`] / [`goal_run`]: the goal-seeking node, through `socnav_goal`'s bridge.
//! - [`crowd_node`] / [`crowd_run`]: the crowd node, through `socnav_policy::ObservedActor`.
//! - [`sim_worlds`], [`episodes`], [`sim_run`]: `socnav-ros sim`, lock-step.
//! - [`inprocess`]: the same loop without DDS, the reference for closed-loop tests.
//!
//! See `docs/ros2.md` for running it against a robot.

pub mod bridge_lines;
pub mod cdr;
pub mod config;
pub mod config_check;
pub mod crowd_node;
pub mod crowd_run;
pub mod episodes;
pub mod goal_node;
pub mod goal_run;
pub mod inprocess;
pub mod msgs;
pub mod msgs_people;
pub mod msgs_sensor;
pub mod node_loop;
pub mod sim_run;
pub mod sim_worlds;
pub mod transport;

pub use config::NodeConfig;
