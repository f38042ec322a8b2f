//! The figures a training run writes, drawn by `socnav_render::goal_charts` from this
//! crate's plain data: the supervised regressor's commands against the expert's over one
//! episode ([`write_command_figures`], the paper's figs. 3-4) and the DQN's learning
//! curves ([`write_dqn_curves`], fig. 5, the collision-free distance smoothed with
//! [`trailing_mean`]).

use crate::dqn::CurvePoint;
use crate::run_files::{RunFileError, names, write_text};
use crate::summary::Summary;
use crate::train_outputs::{CommandPair, trailing_mean};
use socnav_render::{Series, command_chart, line_chart};
use std::path::Path;

/// Writes `DIR/{stem}_v.svg` and `DIR/{stem}_omega.svg`; `what` names the episode in the
/// titles, `labels` the two lines (expert, model).
pub fn write_command_figures(
    dir: &Path,
    stem: &str,
    what: &str,
    labels: (&str, &str),
    pairs: &[CommandPair],
) -> Result<(), RunFileError> {
    let series = |f: fn(&CommandPair) -> f64| -> Vec<(f64, f64)> {
        pairs.iter().map(|p| (f64::from(p.step), f(p))).collect()
    };
    for (name, title, unit, e, m) in [
        (
            "v",
            "Linear velocity",
            "v (m/s)",
            series(|p| p.v_expert),
            series(|p| p.v_model),
        ),
        (
            "omega",
            "Angular velocity",
            "omega (rad/s)",
            series(|p| p.omega_expert),
            series(|p| p.omega_model),
        ),
    ] {
        let svg = command_chart(&format!("{title} {what}"), unit, labels, e, m);
        write_text(&dir.join(format!("{stem}_{name}.svg")), &svg)?;
    }
    Ok(())
}

/// Writes the DQN's fig. 5 into `dir`: distance to the goal over training
/// ([`names::FIG5A`]) and the collision-free distance, raw and smoothed over the last 5
/// points, the paper's "smoothened" ([`names::FIG5B`]).
pub fn write_dqn_curves(dir: &Path, curve: &[CurvePoint]) -> Result<(), RunFileError> {
    let pts = |f: fn(&Summary) -> f64| {
        curve
            .iter()
            .map(|p| (p.steps as f64, f(&p.summary)))
            .collect::<Vec<_>>()
    };
    write_text(
        &dir.join(names::FIG5A),
        &line_chart(
            "Distance travelled to reach the goal (greedy evaluation, successful runs)",
            "training steps",
            "distance (m)",
            &[Series {
                label: "DQN",
                color: "blue",
                points: pts(|s| s.distance_mean),
            }],
        ),
    )?;
    let raw = pts(|s| s.collision_free_distance_mean);
    let smooth = trailing_mean(&raw, 5);
    write_text(
        &dir.join(names::FIG5B),
        &line_chart(
            "Distance travelled without collision",
            "training steps",
            "distance (m)",
            &[
                Series {
                    label: "raw",
                    color: "#aac",
                    points: raw,
                },
                Series {
                    label: "smoothed (5)",
                    color: "blue",
                    points: smooth,
                },
            ],
        ),
    )
}
