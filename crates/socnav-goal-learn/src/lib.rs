//! socnav-goal-learn: the learned goal-seeking controllers of Khare et al. (ACIRS 2018) —
//! a supervised regressor observation -> (v, omega) trained on demonstrations (`sl`),
//! and a DQN over discrete (v, omega) commands trained on the maps (`dqn`) — plus the
//! shared controller interface and episode runner (`controller`, from `socnav-goal`), the
//! summaries with Wilson intervals (`summary`), controllers by kind (`policy`), the
//! paper's comparison (`experiment`) and the inputs both learned controllers see
//! (`features`). DAgger's recipe as a settings file is `dagger_settings`; a whole
//! training recipe as one file (policy, inputs, settings, DAgger, expert) is `recipe`,
//! the expert's settings as a section or as overrides `expert_settings`. The regressor's settings are in `sl_config`,
//! the trained regressor as a controller in `sl_controller`; likewise the DQN's in
//! `dqn_config` and `dqn_controller`.
//!
//! Front ends (the CLI, later Python and ROS) call one function per job: a training run
//! from request to run directory is [`train_goal`] (`train_request` says what it is asked
//! and reports, `train_error` why it refused, `train_charts` draws its figures; settings
//! files are read by `settings_file`), the comparison with its files is
//! [`run_goal_experiment`] (`experiment_run`); both write through `run_files`.
//!
//! Networks are `socnav-nn` MLPs trained with [`socnav_nn::Adam`]; models are safetensors with
//! the sensor layout, scales and action set in the metadata.
//!
//! With the `clap` feature, the command line's flag groups derive from the types here:
//! [`ExpertOverrides`] (the `--expert-*` flags), [`DaggerOverrides`] (`--dagger-*`),
//! [`PolicyKind`] (`--policy`) and [`ExperimentRequest`] (`socnav experiment
//! goal-seeking`).

mod command_head;
mod consequence;
mod controller;
mod dagger;
mod dagger_settings;
mod dqn;
mod dqn_config;
mod dqn_controller;
mod error;
mod experiment;
mod experiment_run;
mod expert_settings;
mod features;
mod model_meta;
mod net;
mod policy;
mod recipe;
mod run_files;
mod settings_file;
mod sl;
mod sl_config;
mod sl_controller;
mod sl_ensemble;
mod summary;
mod train_charts;
mod train_error;
mod train_outputs;
mod train_request;
mod train_run;

pub use command_head::CommandHead;
pub use consequence::{Consequences, Judgement};
pub use controller::{
    EpisodeResult, GoalController, SensingController, observe_all, run_episode, run_episodes,
};
pub use dagger::{
    DaggerConfig, DaggerLog, DaggerRound, dagger, drive_and_label, drive_label_and_weigh,
};
pub use dagger_settings::{DaggerOverrides, DaggerSettings};
pub use dqn::{CurvePoint, DqnConfig, DqnController, DqnOutcome, TrainEpisode, train_dqn};
pub use error::LearnError;
pub use experiment::{
    Contender, ExperimentResults, MapRun, Paired, Row as ExperimentRow, run_experiment,
};
pub use experiment_run::{ExperimentRequest, ExperimentRunError, run_goal_experiment};
pub use expert_settings::{
    ExpertOverrides, ExpertSettings, PredictionSetting, SamplesError, UnknownPrediction,
    parse_samples,
};
pub use features::{ODOMETRY_FEATURES, step_features};
pub use net::Net;
pub use policy::{
    PolicyError, PolicyKind, controller, controller_of_models, load_ensemble, sensing_controller,
};
pub use recipe::{GoalRecipe, RecipeError, RecipePolicy, TrainInputs, train_recipe};
pub use run_files::RunFileError;
pub use settings_file::{SettingsError, read_file, read_settings};
pub use sl::{
    PredictionRow, SlConfig, SlController, SlOutcome, SlScales, demo_episodes, odometry_features,
    sl_features, sl_input_width, sl_width, train_sl, train_sl_episodes, train_sl_from,
};
pub use sl_ensemble::SlEnsemble;
pub use summary::{Summary, evaluate, evaluate_logged, failure_line};
pub use train_error::GoalTrainError;
pub use train_request::{
    DqnRecipe, DqnRunSummary, GoalTrainRequest, GoalTrainSummary, SettingsSource, SlRecipe,
    SlRunSummary, TrainEvent, TrainRecipe, TrainStage,
};
pub use train_run::train_goal;
