//! The controller interface shared by the scripted expert, the supervised regressor and
//! the DQN, and the one episode loop that evaluates any of them: both live in
//! `socnav-goal` ([`socnav_goal::controller`], [`socnav_goal::episode`]), which needs no
//! learning code; re-exported here under their old paths.

pub use socnav_goal::{EpisodeResult, run_episode, run_episodes};
pub use socnav_goal::{GoalController, SensingController, observe_all};
