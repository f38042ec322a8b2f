//! socnav-render: everything a person looks at, written to files, headless.
//!
//! - Episode replays from `episodes.jsonl` ([`episodes`], [`view`], [`scene`], [`replay`]): animated
//!   GIF with a fixed palette ([`gif_out`]), MP4 through `ffmpeg` when present, a PNG still
//!   and the SVG trajectory plot ([`svg`]).
//! - Learning curves from `train.csv` ([`train_csv`], [`curves`]), whether they have
//!   flattened ([`learning_trend`]), and bar charts with 95 % intervals from `metrics.json`
//!   ([`eval_plot`]), drawn on a small chart kit ([`chart`]).
//! - The reward-predictor monitor from `predictor.csv` ([`probes_plot`]).
//! - Markdown reports over result directories ([`report`]), their labels ([`run_labels`]),
//!   and an evaluation's GIFs ([`render_evaluation`]).
//! - The goal-seeking figures as plain SVG from plain data ([`goal_charts`]), and a
//!   goal-seeking episode's frame as pixels ([`goal_frame`]).
//!
//! Text uses an embedded font ([`text`]); no system font, display or GPU is needed.
//! Drawing is `tiny-skia`, GIF encoding `gif`, glyphs `ab_glyph`. With the `clap` feature,
//! [`ReplayOptions`] and [`FrameStyle`] are `socnav render`'s flags.

pub mod canvas;
pub mod chart;
pub mod curves;
pub mod episodes;
pub mod error;
pub mod eval_plot;
mod eval_renders;
pub mod gif_out;
pub mod goal_charts;
pub mod goal_frame;
pub mod learning_trend;
pub mod probes_plot;
pub mod replay;
pub mod report;
mod run_labels;
pub mod scene;
pub mod svg;
pub mod text;
pub mod train_csv;
pub mod view;

pub use error::{RenderError, Result};
pub use eval_renders::{EvalRenderError, chosen_episodes, render_evaluation};
pub use goal_frame::{GoalFrame, draw_goal_frame};
pub use replay::{Format, ReplayOptions, render_episode};
pub use run_labels::{LabelCountError, run_labels};
pub use scene::{FrameStyle, Overlay, Scene};
pub use view::View;
