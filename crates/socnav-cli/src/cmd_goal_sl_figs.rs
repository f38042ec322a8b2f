//! The supervised regressor's figures (paper figs. 3-4): v and omega over one episode,
//! the regressor's commands against the expert's. Two episodes are drawn after training:
//! a held-out demonstration (the expert drove; what the regressor would have commanded)
//! and a run the regressor drives itself on the first `--map` (what the expert would have
//! commanded in the states the regressor visits), with their rows as CSV.

use crate::cmd_goal::write_text;
use crate::cmd_goal_svg::{Series, line_chart};
use socnav_goal::DemoFrame;
use socnav_goal_learn::sl::PredictionRow;
use std::path::Path;

/// One frame of a figure: the reference command (the expert's) and the regressor's.
pub struct CommandPair {
    /// Step within the episode.
    pub step: u32,
    /// The expert's v, m/s.
    pub v_expert: f64,
    /// The regressor's v, m/s.
    pub v_model: f64,
    /// The expert's omega, rad/s.
    pub omega_expert: f64,
    /// The regressor's omega, rad/s.
    pub omega_model: f64,
}

/// The first held-out demonstration episode of `rows`.
pub fn test_episode_pairs(rows: &[PredictionRow]) -> Vec<CommandPair> {
    let Some(first) = rows.first() else {
        return Vec::new();
    };
    rows.iter()
        .filter(|r| r.episode == first.episode)
        .map(|r| CommandPair {
            step: r.step,
            v_expert: r.v,
            v_model: r.v_pred,
            omega_expert: r.omega,
            omega_model: r.omega_pred,
        })
        .collect()
}

/// The frames of a driven run (labels: the expert's; executed: the regressor's).
pub fn driven_pairs(frames: &[DemoFrame]) -> Vec<CommandPair> {
    frames
        .iter()
        .map(|f| {
            let c = f.executed_command();
            CommandPair {
                step: f.step,
                v_expert: f.v,
                v_model: c.v,
                omega_expert: f.omega,
                omega_model: c.omega,
            }
        })
        .collect()
}

/// Writes `DIR/{stem}_v.svg` and `DIR/{stem}_omega.svg`; `what` names the episode in the
/// titles, `expert` and `model` label the two lines.
pub fn write_command_figures(
    dir: &Path,
    stem: &str,
    what: &str,
    (expert, model): (&str, &str),
    pairs: &[CommandPair],
) -> anyhow::Result<()> {
    let series = |f: fn(&CommandPair) -> f64| {
        pairs
            .iter()
            .map(|p| (p.step as f64, f(p)))
            .collect::<Vec<_>>()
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
        let svg = line_chart(
            &format!("{title} {what}"),
            "time step",
            unit,
            &[
                Series {
                    label: expert,
                    color: "red",
                    points: e,
                },
                Series {
                    label: model,
                    color: "blue",
                    points: m,
                },
            ],
        );
        write_text(&dir.join(format!("{stem}_{name}.svg")), &svg)?;
    }
    Ok(())
}

/// The CSV of a driven run: one row per frame.
pub fn driven_csv(pairs: &[CommandPair]) -> String {
    let mut csv = String::from("step,v_expert,v_regressor,omega_expert,omega_regressor\n");
    for p in pairs {
        csv.push_str(&format!(
            "{},{},{},{},{}\n",
            p.step, p.v_expert, p.v_model, p.omega_expert, p.omega_model
        ));
    }
    csv
}
