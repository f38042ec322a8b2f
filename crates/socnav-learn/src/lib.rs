//! socnav-learn: learned crowd navigation on the socnav simulator.
//!
//! The modules are private and everything public is re-exported here, except
//! [`checkpoint`], the run-state file format (`checkpoint::save`, `checkpoint::load`, its
//! progress and metadata), kept as its own namespace. Module map:
//! - `network`: CrowdNav's value networks ([`ValueNetwork`]: CADRL, LSTM-RL, SARL);
//!   `state`: the robot-centred state transform (from `socnav_env::joint_state`) and its
//!   batches ([`StateBatch`]); `value_policy`: the one-step look-ahead policy
//!   ([`ValuePolicy`]);
//! - `reward_source`: the pluggable training reward ([`RewardSource`]);
//!   `reward_predictor*`: the learned reward of the priority-based framework
//!   ([`RewardPredictor`], fitted on `preference_data`: [`PreferenceData`]);
//!   `learned_reward`: a fitted model as an env reward ([`LearnedReward`]);
//! - `memory`: the replay ring ([`ReplayMemory`]); `learner`: network + optimiser
//!   ([`Learner`]); `rollout`: one training episode;
//! - `trainer`, `train_run`, `train_stages*`: imitation learning and TD reinforcement
//!   learning with CrowdNav's schedule ([`TrainRun`]), with typed events and an observer
//!   that can stop a run (`train_events`: [`TrainEvent`], [`TrainObserver`]), its error
//!   (`train_error`: [`TrainError`]) and `train.csv` rows (`train_log`);
//! - `train_config*`, `reward_config`: [`TrainConfig`] and the flags that override it
//!   ([`TrainOverrides`]); `train_request`: a new run's settings as a front end gives them
//!   and the rule that a resume takes none of them ([`NewRunSettings`]);
//! - [`checkpoint`] (with `checkpoint_error`): atomic, resumable run state in
//!   safetensors; `model_file`: the model file's metadata schema ([`load_saved_model`]);
//!   `checkpoint_rebuild`: CrowdNav-style resumption from a model file when that state is
//!   lost; `run_guard`: the run directory's identity, writer's lock and temporary-file
//!   clean-up; `predictor_run*`: the reward predictor's part of a run;
//! - `policy_loader`: a trained policy from its model file with every check that makes it
//!   plan as trained ([`load_policy`]); `robot_policies`: every robot policy by name
//!   ([`RobotPolicySpec`]); `speed`: the timings of `socnav bench policy`.
//!
//! With the `clap` feature, [`TrainOverrides`] and [`RobotPolicySpec`] derive
//! `clap::Args` (the `socnav train` and `socnav eval` flags).

pub mod checkpoint;
mod checkpoint_error;
mod checkpoint_rebuild;
mod learned_reward;
mod learner;
mod memory;
mod model_file;
mod network;
mod policy_loader;
mod predictor_run;
mod predictor_run_checkpoint;
mod preference_data;
mod reward_calibration;
mod reward_config;
mod reward_predictor;
mod reward_predictor_file;
mod reward_predictor_fit;
mod reward_predictor_model;
mod reward_predictor_source;
mod reward_source;
mod robot_policies;
mod rollout;
mod run_guard;
mod speed;
mod state;
mod train_config;
mod train_config_error;
mod train_error;
mod train_events;
mod train_log;
mod train_request;
mod train_run;
mod train_stages;
mod train_stages_checkpoint;
mod train_stages_imitation;
mod train_stages_rl;
mod train_stages_test;
mod trainer;
mod value_policy;

pub use checkpoint_rebuild::{CROWDNAV_REFILL_EPISODES, RebuildSummary};
pub use learned_reward::{LearnedReward, LearnedRewardError};
pub use learner::{Learner, StepRecord};
pub use memory::{ReplayMemory, Sample};
pub use model_file::{CROWDNAV_GAMMA, MODEL_SCHEMA, load_saved_model, upgrade_model_file};
pub use network::{Forward, NetKind, SarlSizes, ValueNetwork};
pub use policy_loader::{LoadPolicyError, load_policy};
pub use predictor_run::{PredictorRow, PredictorRun};
pub use preference_data::{Pair, PreferenceData, PreferenceStep, Sampling, StepClass};
pub use reward_calibration::{
    AnchorLevels, Calibration, ClassSample, Normalisation, REWARD_CLIP, anchors_from_json,
};
pub use reward_config::{PredictorConfig, RewardConfig, RewardKind};
pub use reward_predictor::{FitConfig, PredictorReward, RewardPredictor};
pub use reward_predictor_file::RewardModelError;
pub use reward_predictor_model::RankingAccuracy;
pub use reward_source::{CrowdNavReward, RewardSource, WeightedSum};
pub use robot_policies::{RobotPolicyError, RobotPolicyKind, RobotPolicySpec};
pub use rollout::{Rollout, rollout};
pub use run_guard::RunIdentity;
pub use speed::{ActRow, BatchRow, PolicyBench, ScheduleEstimate, bench_policies};
pub use state::rotate;
pub use state::{StateBatch, StateEncoding};
pub use train_config::TrainConfigError;
pub use train_config::{ImitationConfig, RlConfig, TrainConfig, TrainOverrides};
pub use train_events::RowStage;
pub use train_log::last_wall_seconds;
pub use train_request::{NewRunError, NewRunSetting, NewRunSettings, ResumeConflict};
pub use trainer::{
    ControlFlow, Silent, TrainError, TrainEvent, TrainObserver, TrainRow, TrainRun, TrainStage,
    TrainSummary,
};
pub use value_policy::{LookaheadOrder, Mode, ValuePolicy};
