//! socnav-policy: robot controllers and the episode loop.
//!
//! [`RobotPolicy`] is the one interface every controller implements; [`OrcaRobot`] and
//! [`LinearRobot`] are CrowdNav's non-learned baselines; [`action_space`] holds CrowdNav's
//! discrete action sets for value-network policies; [`runner`] runs episodes.

pub mod action_space;
pub mod baselines;
pub mod policy;
pub mod runner;

pub use baselines::{LinearRobot, OrcaRobot};
pub use policy::{ActContext, Decision, RobotPolicy};
pub use runner::{EpisodeSummary, run_episode, run_episode_summary};
