//! socnav-view: the interactive episode viewer. [`viewer_html`] turns episode logs
//! (`episodes.jsonl` of `socnav eval`) into one self-contained HTML file: the script, the
//! style and the data are embedded, nothing is fetched. It plays episodes on a canvas
//! (play / pause / step / scrub, speed, trails, goals, obstacles, the discomfort ring) and
//! shows, at every step, the attention on each human, a polar heat map of the 81 action
//! values with the chosen one marked (when the log carries them: `socnav eval
//! --log-action-values`), the reward vector and the scalar reward, and the outcome.
//! Several episodes play side by side on one shared time slider. Goal-seeking episode logs
//! (`socnav goal eval --log-episodes`) play in the same page: the map's obstacles, the
//! moving obstacles, the robot and its goal, the sensor rays coloured by their reading,
//! and per step the command, the reward and the outcome.
//!
//! Module map:
//! - `load`: [`load_episodes`], the logs' kind told ([`log_kind`]), read with that kind's
//!   checked reader (socnav-render's, socnav-goal's) and picked by case (a malformed log is
//!   an error here, never a blank page);
//! - `data`: [`ViewerEpisode`], what the page receives per episode (a crowd episode: the
//!   log, a label and the geometry of its action set for the heat map; a goal-seeking
//!   one: the log and a label);
//! - `html`: [`viewer_html`], the page (`assets/viewer.js`, `assets/viewer_goal.js`,
//!   `assets/viewer.css`);
//! - `error`: [`ViewError`].

mod data;
mod error;
mod html;
mod load;

pub use data::{ActionCell, CrowdEpisode, GoalEpisode, ViewerEpisode, action_cells};
pub use error::ViewError;
pub use html::{GOAL_SCRIPT, VIEWER_SCRIPT, viewer_html};
pub use load::{LogKind, load_episodes, log_kind, write_viewer};
