//! socnav-sim: a deterministic, CrowdNav-compatible crowd simulator.
//!
//! The world holds a robot, humans (ORCA, linear or static) and optional static polygon
//! obstacles. A step follows CrowdNav exactly: humans plan from the current state, the
//! robot's command is checked for collision (swept segment distance), goal and discomfort
//! in CrowdNav's order, then everyone moves. Each step yields CrowdNav's scalar reward, the
//! named reward vector of the multi-objective framework and an [`Outcome`]. Scenes are
//! sampled from a NumPy-compatible stream so case *k* is CrowdNav's case *k*.
//!
//! The crate depends on no learning code. Its modules are private; everything public is
//! re-exported here. Module map:
//! - `agent`: robot and human states ([`FullState`], [`ObservableState`]) and [`Action`];
//! - `config`, `limits`, `config_overrides`: [`EnvConfig`] and its sections (CrowdNav's
//!   `env.config`, every value checked against the bounds of `limits` at load), and setting
//!   keys by name ([`with_overrides`]);
//! - `scenario`, `rng`: scene sampling from the NumPy-compatible stream ([`NumpyRandom`]);
//! - `crowd`: human motion ([`Human`], ORCA / linear / static);
//! - `geometry`, `obstacles`: [`Vec2`], distance queries, static polygons ([`Obstacles`]);
//! - `world`: [`World`] and its step ([`Transition`]); `outcome`: [`Outcome`];
//!   `reward`: CrowdNav's reward and the [`RewardVector`];
//! - `env`: [`CrowdEnv`], CrowdNav's reset bookkeeping (phases, case counters, seeds);
//! - `episode`: [`EpisodeLog`] and its JSON Lines form;
//! - `names`, `error`: enum names as text ([`Named`]; with the `clap` feature,
//!   `named_parser`, a flag's value parser by those names) and the crate's errors;
//! - `env_selection`: a run's environment as a front end picks it, a config file and a few
//!   overrides ([`EnvSelection`]; with the `clap` feature the command line's
//!   `--env-config`, `--humans`, ... flags).
//!
//! Typical use:
//!
//! ```
//! use socnav_sim::{CrowdEnv, EnvConfig, Phase, ResetOptions, Action};
//! let mut env = CrowdEnv::new(EnvConfig::default()).unwrap();
//! env.reset(ResetOptions { phase: Phase::Test, case: Some(0), multiagent: true }).unwrap();
//! let t = env.world_mut().step(Action::Holonomic { vx: 0.0, vy: 1.0 });
//! assert!(!t.outcome.is_terminal());
//! ```

mod agent;
mod config;
mod config_overrides;
mod crowd;
mod env;
mod env_selection;
mod episode;
mod error;
mod geometry;
mod limits;
mod names;
mod obstacles;
mod outcome;
mod reward;
mod rng;
mod scenario;
mod world;

pub use agent::{Action, FullState, ObservableState};
pub use config::{
    EnvConfig, EnvSection, HumanPolicyKind, HumansSection, Kinematics, MAX_LENGTH, ObstacleConfig,
    OrcaSection, RewardSection, RobotSection, ScenarioKind, SimSection,
};
pub use config_overrides::{override_keys, resolve_key, with_overrides};
pub use crowd::{Human, linear_velocity};
pub use env::{CaseId, CrowdEnv, Phase, ResetOptions};
pub use env_selection::{EnvSelection, EnvSelectionError};
pub use episode::{
    AgentSpec, EpisodeLog, Frame, LogError, MAX_LOG_LINE_BYTES, PolicyInfo, StepRecord, read_jsonl,
    write_jsonl_line,
};
pub use error::{ConfigError, MAX_CONFIG_BYTES, ScenarioError, read_config_text, shorten_message};
pub use geometry::{
    Vec2, point_in_polygon, point_to_segment_dist, polygon_self_intersects, segment_polygon_dist,
    segment_segment_dist, segments_intersect, signed_area2,
};
pub use limits::{MAX_HORIZON, MAX_REWARD, MAX_SPEED};
#[cfg(feature = "clap")]
pub use names::named_parser;
pub use names::{Named, UnknownName};
pub use obstacles::Obstacles;
pub use outcome::{Collider, Outcome};
pub use reward::{Objective, RewardVector, StepFacts};
pub use rng::NumpyRandom;
/// The bounded readers of regular files (socnav-records'), re-exported for the loaders
/// that depend on this crate.
pub use socnav_records::{open_regular, read_regular, read_regular_text};
pub use world::{HumanPlan, Transition, World, WorldParams};
