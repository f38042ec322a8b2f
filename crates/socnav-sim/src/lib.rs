//! socnav-sim: a deterministic, CrowdNav-compatible crowd simulator.
//!
//! The world holds a robot, humans (ORCA, linear or static) and optional static polygon
//! obstacles. A step follows CrowdNav exactly: humans plan from the current state, the
//! robot's command is checked for collision (swept segment distance), goal and discomfort
//! in CrowdNav's order, then everyone moves. Each step yields CrowdNav's scalar reward, the
//! named reward vector of the multi-objective framework and an [`Outcome`]. Scenes are
//! sampled from a NumPy-compatible stream so case *k* is CrowdNav's case *k*.
//!
//! A run's environment as a front end picks it (a config file and a few overrides) is an
//! [`EnvSelection`]; with the `clap` feature it is the command line's `--env-config`,
//! `--humans`, ... flags, and [`names::value_parser`] parses a flag by an enum's names.
//!
//! The crate depends on no learning code. Typical use:
//!
//! ```
//! use socnav_sim::{CrowdEnv, EnvConfig, Phase, ResetOptions, Action};
//! let mut env = CrowdEnv::new(EnvConfig::default()).unwrap();
//! env.reset(ResetOptions { phase: Phase::Test, case: Some(0), multiagent: true }).unwrap();
//! let t = env.world_mut().step(Action::Holonomic { vx: 0.0, vy: 1.0 });
//! assert!(!t.outcome.is_terminal());
//! ```

pub mod agent;
pub mod config;
pub mod config_overrides;
pub mod crowd;
pub mod env;
mod env_selection;
pub mod episode;
pub mod error;
pub mod geometry;
pub mod limits;
pub mod names;
pub mod obstacles;
pub mod outcome;
pub mod reward;
pub mod rng;
pub mod scenario;
pub mod world;

pub use agent::{Action, FullState, ObservableState};
pub use config::{EnvConfig, HumanPolicyKind, Kinematics, ScenarioKind};
pub use crowd::Human;
pub use env::{CaseId, CrowdEnv, Phase, ResetOptions};
pub use env_selection::{EnvSelection, EnvSelectionError};
pub use episode::{EpisodeLog, PolicyInfo};
pub use error::{ConfigError, MAX_CONFIG_BYTES, ScenarioError, read_config_text, shorten_message};
pub use geometry::Vec2;
pub use names::UnknownName;
pub use obstacles::Obstacles;
pub use outcome::{Collider, Outcome};
pub use reward::{Objective, RewardVector};
pub use rng::NumpyRandom;
/// The bounded readers of regular files (socnav-records'), re-exported for the loaders
/// that depend on this crate.
pub use socnav_records::{open_regular, read_regular, read_regular_text};
pub use world::{HumanPlan, Transition, World, WorldParams};
