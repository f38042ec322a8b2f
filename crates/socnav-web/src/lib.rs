//! socnav-web: the goal-seeking paper's demonstrations game in a browser. A person drives
//! the robot with the keyboard on a map and sees its sensors; every finished episode is
//! written to the terminal game's demonstration file (`socnav play`'s JSON Lines format)
//! atomically, so a closed tab or a stopped server loses at most the episode in progress.
//!
//! Module map:
//! - `session`: [`WebGame`], one playing session (keys, frames, episodes, the file);
//! - `server`: [`serve`], the HTTP server on 127.0.0.1 (`tiny_http`) with the page
//!   (`assets/game.html`) and its JSON endpoints;
//! - `error`: [`WebError`].

mod error;
mod server;
mod session;

pub use error::WebError;
pub use server::{ServeOptions, serve};
pub use session::{FrameView, MapView, WebGame};
