//! socnav-policy: robot controllers and the episode loop.
//!
//! [`RobotPolicy`] is the one interface every controller implements; [`OrcaRobot`] and
//! [`LinearRobot`] are CrowdNav's non-learned baselines; [`action_space`] holds CrowdNav's
//! discrete action sets for value-network policies (a public namespace); the private
//! `runner` runs episodes ([`run_episode`]); `observed` lets a policy decide on an observed
//! scene ([`ObservedActor`]: a robot's tracked people, an observation from Python) instead
//! of a simulated world. Everything else public is re-exported here.

pub mod action_space;
mod baselines;
mod observed;
mod policy;
mod runner;

pub use action_space::{ROTATION_SAMPLES, SPEED_SAMPLES};
pub use baselines::{LinearRobot, OrcaRobot};
pub use observed::{
    MAX_OBSERVED_MAGNITUDE, ObservedActor, ObservedScene, SceneError, constant_velocity_plan,
};
pub use policy::{ActContext, Decision, RobotPolicy};
pub use runner::{EpisodeSummary, run_episode, run_episode_summary};
