//! socnav-render: everything a person looks at, written to files, headless.
//!
//! The modules are private; everything public is re-exported here. Module map:
//! - Episode replays from `episodes.jsonl` (`episodes`: [`load_case`]; `view`: [`View`];
//!   `scene`: [`Scene`]; `replay`: [`render_episode`]): animated GIF with a fixed palette
//!   (`gif_out`), MP4 through `ffmpeg` when present, a PNG still and the SVG trajectory
//!   plot (`svg`: [`trajectory_svg`]).
//! - Learning curves from `train.csv` (`train_csv`: [`read_train_log`]; `curves`:
//!   [`learning_curves`]), whether they have flattened (`learning_trend`: [`trend`]), and
//!   bar charts with 95 % intervals from `metrics.json` (`eval_plot`: [`eval_bars`]), drawn
//!   on a small chart kit (`chart`) over [`Canvas`] (`canvas`, with the colour [`theme`]).
//! - The reward-predictor monitor from `predictor.csv` (`probes_plot`: [`probes_figure`]).
//! - Markdown reports over result directories (`report`: [`write_report`]), their labels
//!   (`run_labels`: [`run_labels`]), and an evaluation's GIFs (`eval_renders`:
//!   [`render_evaluation`]).
//! - The goal-seeking figures as plain SVG from plain data (`goal_charts`), and a
//!   goal-seeking episode's frame as pixels (`goal_frame`: [`draw_goal_frame`]).
//!
//! Text uses an embedded font (`text`); no system font, display or GPU is needed.
//! Drawing is `tiny-skia`, GIF encoding `gif`, glyphs `ab_glyph`. Every failure is a
//! [`RenderError`] (`error`). With the `clap` feature, [`ReplayOptions`] and
//! [`FrameStyle`] are `socnav render`'s flags.

mod canvas;
mod chart;
mod curves;
mod episodes;
mod error;
mod eval_plot;
mod eval_renders;
mod gif_out;
mod goal_charts;
mod goal_frame;
mod learning_trend;
mod probes_plot;
mod replay;
mod report;
mod run_labels;
mod scene;
mod svg;
mod text;
mod train_csv;
mod view;

pub use canvas::{Canvas, Rgba, theme};
pub use curves::{SIZE as CURVES_SIZE, learning_curves};
pub use episodes::{
    MAX_COORD as MAX_EPISODE_COORD, MAX_LENGTH as MAX_EPISODE_LENGTH, check as check_episode,
    load_case, parse_episodes, read_episodes,
};
pub use error::{RenderError, Result};
pub use eval_plot::{eval_bars, parse_metrics, read_dir_metrics, read_metrics};
pub use eval_renders::{EvalRenderError, chosen_episodes, render_evaluation};
pub use gif_out::{palette, quantise};
pub use goal_charts::{
    Bar, MapOutline, Series, bar_chart, command_chart, line_chart, trajectories,
};
pub use goal_frame::{GoalFrame, draw_goal_frame};
pub use learning_trend::{FLAT_SUCCESS_TOLERANCE, Trend, Verdict, Window, trend};
pub use probes_plot::{parse as parse_probes, probes_figure, read as read_probes};
pub use replay::{Format, ReplayOptions, render_episode};
pub use replay::{
    MAX_ANIMATION_AGENTS, MAX_ANIMATION_PIXELS, MAX_HOLD_SECONDS, MAX_TRAIL_SECONDS, MP4_FPS_RANGE,
    SPEED_RANGE, WIDTH_RANGE, frame_indices, gif_bytes, stride_that_fits,
    write_atomic as write_file_atomic,
};
pub use report::{ReportFiles, RunRecord, read_run, write_report};
pub use run_labels::{LabelCountError, run_labels};
pub use scene::{FOOTER, HEADER, attention_colour};
pub use scene::{FrameStyle, Overlay, Scene};
pub use svg::trajectory_svg;
pub use text::Align;
pub use train_csv::{
    TrainLog, parse as parse_train_log, parse_bytes as parse_train_log_bytes,
    read as read_train_log,
};
pub use view::View;
