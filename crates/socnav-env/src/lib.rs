//! socnav-env: Gymnasium-shaped environments over socnav's simulators, with no learning
//! code: the layer a Python binding (Gymnasium / MO-Gymnasium / PufferLib), a Ray trial or
//! a ROS node calls.
//!
//! Every environment declares its spaces, writes observations into caller-provided `f32`
//! buffers (zero-copy NumPy views later) with owned variants beside, keeps `terminated`
//! (goal, collision) and `truncated` (time limit) apart, and is deterministic in its
//! seeds. Options are validated once at construction; a step fails only at its boundary
//! (an action outside the space, a wrong buffer, an episode already over).
//!
//! Module map:
//! - `space`: [`Space`] (`Discrete`, `Box`, `Dict` of named boxes) and [`BoxSpace`];
//! - `env`: the [`Env`] trait, [`StepResult`], [`RewardComponents`];
//! - [`joint_state`]: CrowdNav's robot-centred state transform ([`rotate`], [`JOINT_DIM`],
//!   local maps), shared with socnav-learn's networks;
//! - `observation`: [`ObservationKind`] (`Dict`, `Rotated`, `Flat`) and its writer;
//!   `observed_scene`: a `Dict` observation read back into a scene ([`scene_of_dict`]) for
//!   a policy acting on observations alone;
//! - `action`: [`EnvAction`], [`ActionBatch`], CrowdNav's [`CrowdActions`];
//! - `crowdnav_options`: [`CrowdNavOptions`], [`ResetRequest`] (what a seed means);
//! - `crowdnav`: [`CrowdNavEnv`] over `socnav_sim::CrowdEnv`; `lookahead`: its batched
//!   one-step look-ahead ([`Lookahead`]);
//! - `goal`: [`GoalSeekingEnv`] over `socnav_goal::GoalWorld`;
//! - `vec_env`: [`VecEnv`], N worlds on a persistent thread pool with Gymnasium's
//!   autoreset modes; `vec_buffers`: its options and thread rule ([`VecEnvOptions`]),
//!   seeds ([`world_seed`]) and buffers ([`VecBuffers`]); `vec_lanes`: the per-world step
//!   and the loop over a lane of worlds; `vec_shards`: the caller's buffers cut into one
//!   disjoint chunk per lane; `vec_pool`: the worker threads (the crate's only `unsafe`
//!   code is in these last two);
//! - `error`: [`EnvError`].
//!
//! ```
//! use socnav_env::{CrowdNavEnv, CrowdNavOptions, Env, EnvAction, ObservationKind, ResetRequest};
//! use socnav_sim::{EnvConfig, Phase};
//!
//! let options = CrowdNavOptions { observation: ObservationKind::Rotated, ..Default::default() };
//! let mut env = CrowdNavEnv::new(EnvConfig::default(), options).unwrap();
//! let mut obs = vec![0.0; env.obs_len()];
//! let case = env.reset_into(ResetRequest::case(Phase::Test, 0), &mut obs).unwrap();
//! assert_eq!(case.seed, 1000);
//! assert!(env.observation_space().contains(&obs));
//! let step = env.step_into(EnvAction::Discrete(5), &mut obs).unwrap();
//! assert!(!step.terminated && !step.truncated);
//! let batch = env.lookahead().unwrap();
//! assert_eq!(batch.len(), 81);
//! ```

mod action;
mod crowdnav;
mod crowdnav_options;
mod env;
mod error;
mod goal;
pub mod joint_state;
mod lookahead;
mod observation;
mod observed_scene;
mod space;
mod vec_buffers;
mod vec_env;
mod vec_lanes;
mod vec_pool;
mod vec_shards;

pub use action::{ActionBatch, ActionKind, CrowdActions, EnvAction};
pub use crowdnav::{CrowdInfo, CrowdNavEnv, CrowdStep, Event};
pub use crowdnav_options::{CrowdNavOptions, MAX_HUMANS_LIMIT, ResetRequest, scene_max_humans};
pub use env::{Env, OBJECTIVE_NAMES, RewardComponents, StepResult};
pub use error::EnvError;
pub use goal::{GoalEnvOptions, GoalInfo, GoalResetInfo, GoalSeekingEnv, GoalStep};
pub use joint_state::{JOINT_DIM, LocalMap, SELF_DIM, StateEncoding, local_maps, rotate};
pub use lookahead::Lookahead;
pub use observation::{HUMAN_DIM, ObservationKind, ObservationLayout, ROBOT_DIM};
pub use observed_scene::scene_of_dict;
pub use space::{BoxSpace, Space};
pub use vec_env::{
    AutoresetMode, MAX_THREADS, MAX_WORLDS, MIN_WORLDS_PER_THREAD, VecBuffers, VecEnv,
    VecEnvOptions, VecSlices, world_seed,
};
