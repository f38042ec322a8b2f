//! The supervised regressor's figure files (paper figs. 3-4): v and omega over one
//! episode, the regressor's commands against the expert's, drawn by
//! `socnav_render::goal_charts::command_chart` from `socnav_goal_learn::train_outputs`'
//! command pairs (a held-out demonstration, and the run it drives after training).

use crate::goal_common::write_text;
use socnav_goal_learn::train_outputs::CommandPair;
use socnav_render::goal_charts::command_chart;
use std::path::Path;

/// Writes `DIR/{stem}_v.svg` and `DIR/{stem}_omega.svg`; `what` names the episode in the
/// titles, `expert` and `model` label the two lines.
pub fn write_command_figures(
    dir: &Path,
    stem: &str,
    what: &str,
    labels: (&str, &str),
    pairs: &[CommandPair],
) -> anyhow::Result<()> {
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
