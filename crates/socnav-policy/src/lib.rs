//! socnav-policy: robot controllers and the episode loop.
//!
//! [`RobotPolicy`] is the one interface every controller implements; [`OrcaRobot`] and
//! [`LinearRobot`] are CrowdNav's non-learned baselines; [`action_space`] holds CrowdNav's
//! discrete action sets for value-network policies; [`runner`] runs episodes; [`observed`] lets a policy decide on an observed scene
//! (a robot's tracked people, an observation from Python) instead of a simulated world.

pub mod action_space;
pub mod baselines;
pub mod observed;
pub mod policy;
pub mod runner;

pub use baselines::{LinearRobot, OrcaRobot};
pub use observed::{ObservedActor, ObservedScene, SceneError};
pub use policy::{ActContext, Decision, RobotPolicy};
pub use runner::{EpisodeSummary, run_episode, run_episode_summary};
