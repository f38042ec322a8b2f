//! socnav-learn: learned crowd navigation on the socnav simulator.
//!
//! [`network`] holds CrowdNav's value networks, [`state`] the robot-centred state
//! transform (re-exported from `socnav_env::joint_state`) and its batches,
//! [`value_policy`] the one-step look-ahead policy, [`reward_source`] the
//! pluggable training reward, [`reward_predictor`] the learned reward of the priority-based
//! framework (fitted on [`preference_data`]), [`memory`] the replay ring, [`trainer`] imitation learning
//! and TD reinforcement learning with CrowdNav's schedule (its typed events and the
//! observer that can stop a run in [`train_events`], its error in [`train_error`]),
//! [`checkpoint`] atomic,
//! resumable run state in safetensors, [`model_file`] the model file's metadata schema,
//! [`checkpoint_rebuild`] CrowdNav-style resumption
//! from a model file when that state is lost, [`run_guard`] the run directory's identity,
//! writer's lock and temporary-file clean-up, [`policy_loader`] a trained policy from its
//! model file with every check that makes it plan as trained, [`speed`] the timings of
//! `socnav bench policy`. A new run's settings as a front end gives them, and the rule
//! that a resume takes none of them, are [`NewRunSettings`]. With the `clap` feature,
//! [`TrainOverrides`] and [`robot_policies::RobotPolicySpec`] derive `clap::Args` (the
//! `socnav train` and `socnav eval` flags).

pub mod checkpoint;
mod checkpoint_error;
pub mod checkpoint_rebuild;
pub mod learned_reward;
pub mod learner;
pub mod memory;
pub mod model_file;
pub mod network;
pub mod policy_loader;
pub mod predictor_run;
mod predictor_run_checkpoint;
pub mod preference_data;
pub mod reward_calibration;
pub mod reward_config;
pub mod reward_predictor;
mod reward_predictor_file;
mod reward_predictor_fit;
mod reward_predictor_model;
mod reward_predictor_source;
pub mod reward_source;
pub mod robot_policies;
pub mod rollout;
pub mod run_guard;
pub mod speed;
pub mod state;
pub mod train_config;
mod train_config_error;
pub mod train_error;
pub mod train_events;
pub mod train_log;
mod train_request;
mod train_run;
mod train_stages;
mod train_stages_checkpoint;
mod train_stages_imitation;
mod train_stages_rl;
mod train_stages_test;
pub mod trainer;
pub mod value_policy;

pub use network::{NetKind, SarlSizes, ValueNetwork};
pub use reward_source::{CrowdNavReward, RewardSource, WeightedSum};
pub use state::{StateBatch, StateEncoding};
pub use train_config::{TrainConfig, TrainOverrides};
pub use train_request::{NewRunError, NewRunSetting, NewRunSettings, ResumeConflict};
pub use trainer::{
    ControlFlow, Silent, TrainError, TrainEvent, TrainObserver, TrainRow, TrainRun, TrainStage,
    TrainSummary,
};
pub use value_policy::{LookaheadOrder, Mode, ValuePolicy};
