//! socnav-goal-learn: the learned goal-seeking controllers of Khare et al. (ACIRS 2018) —
//! a supervised regressor observation -> (v, omega) trained on demonstrations ([`sl`]),
//! and a DQN over discrete (v, omega) commands trained on the maps ([`dqn`]) — plus the
//! shared controller interface and episode runner ([`controller`]) and the inputs both
//! learned controllers see ([`features`]). The regressor's settings are in [`sl_config`],
//! the trained regressor as a controller in [`sl_controller`]; likewise the DQN's in
//! [`dqn_config`] and [`dqn_controller`].
//!
//! Networks are `socnav-nn` MLPs trained with [`adam::Adam`]; models are safetensors with
//! the sensor layout, scales and action set in the metadata.

pub mod adam;
pub mod command_head;
pub mod consequence;
pub mod controller;
pub mod dagger;
pub mod dqn;
pub mod dqn_config;
pub mod dqn_controller;
pub mod error;
pub mod features;
pub mod model_meta;
pub mod net;
pub mod sl;
pub mod sl_config;
pub mod sl_controller;
pub mod sl_ensemble;

pub use consequence::Consequences;
pub use controller::{
    EpisodeResult, GoalController, SensingController, Summary, observe_all, run_episode,
};
pub use dagger::{
    DaggerConfig, DaggerLog, DaggerRound, dagger, drive_and_label, drive_label_and_weigh,
};
pub use dqn::{CurvePoint, DqnConfig, DqnController, DqnOutcome, TrainEpisode, train_dqn};
pub use error::LearnError;
pub use sl::{
    SlConfig, SlController, SlOutcome, SlScales, demo_episodes, odometry_features, sl_features,
    sl_input_width, sl_width, train_sl, train_sl_episodes, train_sl_from,
};
pub use sl_ensemble::SlEnsemble;
