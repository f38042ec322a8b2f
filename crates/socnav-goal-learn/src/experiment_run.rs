//! The paper's comparison (III.C) from request to output directory
//! ([`run_goal_experiment`]): both trained controllers, optionally the expert, on the same
//! seeds of every map ([`crate::experiment::run_experiment`]), then `episodes.csv`,
//! `results.json`, the distance bars with error bars (the paper's fig. 6), a render of
//! every controller on each map's first case and `report.md`, drawn by
//! `socnav_render::goal_charts` from the results. What every front end calls; it only
//! reports each episode and returns the report to print.

use crate::experiment::{Contender, ExperimentResults, Row, markdown, run_experiment};
use crate::policy::{PolicyError, PolicyKind};
use crate::run_files::{RunFileError, create_dir, write_json, write_text};
use socnav_goal::{GoalError, GoalMap};
use socnav_render::{Bar, MapOutline, bar_chart, trajectories};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The comparison's fig. 6 (distance bars).
pub const FIG6: &str = "fig6_distance.svg";
/// The comparison's per-map, per-controller results.
pub const RESULTS_JSON: &str = "results.json";
/// The comparison's report.
pub const REPORT_MD: &str = "report.md";

/// One comparison: the models, the maps, how many episodes from which seed, where. With
/// the `clap` feature, the flags of `socnav experiment goal-seeking` (the docs are their
/// help, the defaults the shipped models and maps).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct ExperimentRequest {
    /// Supervised model.
    #[cfg_attr(
        feature = "clap",
        arg(
            long,
            value_name = "FILE",
            default_value = "models/goal-sl.safetensors"
        )
    )]
    pub sl: PathBuf,
    /// DQN model.
    #[cfg_attr(
        feature = "clap",
        arg(
            long,
            value_name = "FILE",
            default_value = "models/goal-dqn.safetensors"
        )
    )]
    pub dqn: PathBuf,
    /// Maps to compare on.
    #[cfg_attr(feature = "clap", arg(long = "map", id = "map", value_name = "FILE", num_args = 1..,
        default_values = ["maps/open.toml", "maps/cluttered.toml", "maps/corridor.toml", "maps/corner.toml"]))]
    pub maps: Vec<PathBuf>,
    /// Episodes per map and controller (at least 1).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 1000))]
    pub episodes: u64,
    /// First seed (the default keeps clear of training and demonstration seeds).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 1_000_000))]
    pub seed: u64,
    /// Also run the scripted expert as a reference.
    #[cfg_attr(feature = "clap", arg(long))]
    pub with_expert: bool,
    /// Output directory (created; files in it are replaced).
    #[cfg_attr(feature = "clap", arg(long, value_name = "DIR"))]
    pub output: PathBuf,
}

impl ExperimentRequest {
    /// The controllers compared with their colours in the figures, in order.
    fn contenders(&self) -> Vec<(Contender, &'static str)> {
        let c = |name: &str, kind, model: Option<&PathBuf>| Contender {
            name: name.to_string(),
            kind,
            model: model.cloned(),
        };
        let mut v = vec![
            (c("SL", PolicyKind::Sl, Some(&self.sl)), "#d62728"),
            (c("DQN", PolicyKind::Dqn, Some(&self.dqn)), "#1f77b4"),
        ];
        if self.with_expert {
            v.push((c("expert", PolicyKind::Expert, None), "#2ca02c"));
        }
        v
    }

    /// Episodes run in all (maps x controllers x episodes): what the callback counts.
    pub fn total_episodes(&self) -> u64 {
        let controllers = 2 + u64::from(self.with_expert);
        self.episodes
            .saturating_mul(self.maps.len() as u64 * controllers)
    }
}

/// Why a comparison was refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentRunError {
    /// No episodes asked for.
    #[error("episodes must be at least 1")]
    NoEpisodes,
    /// A map that cannot be used.
    #[error(transparent)]
    Map(#[from] GoalError),
    /// A controller that cannot be built (a model file).
    #[error(transparent)]
    Policy(#[from] PolicyError),
    /// An output file could not be written.
    #[error(transparent)]
    File(#[from] RunFileError),
}

/// What the trajectory renders draw of `map`.
pub fn outline(map: &GoalMap) -> MapOutline<'_> {
    MapOutline {
        min: map.bounds.min,
        max: map.bounds.max,
        polygons: &map.polygons,
        start: (map.start.min, map.start.max),
        goal: (map.goal.min, map.goal.max),
    }
}

/// One bar per row: its map's group, the series of its controller in `names`, the mean
/// and standard deviation of the distance of successful runs.
pub fn distance_bars(rows: &[Row], names: &[&str]) -> Vec<Bar> {
    rows.iter()
        .map(|r| Bar {
            group: r.map.clone(),
            series: names.iter().position(|n| *n == r.controller).unwrap_or(0),
            mean: r.summary.distance_mean,
            std: r.summary.distance_std,
        })
        .collect()
}

/// Runs the comparison of `request` (calling `before_each` before every episode) and
/// writes its files; returns the results and the Markdown report.
pub fn run_goal_experiment(
    request: &ExperimentRequest,
    before_each: impl FnMut(),
) -> Result<(ExperimentResults, String), ExperimentRunError> {
    if request.episodes == 0 {
        return Err(ExperimentRunError::NoEpisodes);
    }
    let dir = &request.output;
    create_dir(dir)?;
    let policies = request.contenders();
    let contenders: Vec<Contender> = policies.iter().map(|p| p.0.clone()).collect();
    let maps = request
        .maps
        .iter()
        .map(|p| Ok(Arc::new(GoalMap::load(p)?)))
        .collect::<Result<Vec<_>, ExperimentRunError>>()?;
    let r = run_experiment(
        &maps,
        &contenders,
        request.episodes,
        request.seed,
        before_each,
    )?;
    write_renders(dir, &r, &policies, request.seed)?;
    write_text(
        &dir.join(socnav_records::names::eval::EPISODES_CSV),
        &r.episodes_csv(),
    )?;
    write_json(&dir.join(RESULTS_JSON), &r.to_json())?;
    let legend: Vec<(&str, &str)> = policies.iter().map(|p| (p.0.name.as_str(), p.1)).collect();
    let names: Vec<&str> = legend.iter().map(|l| l.0).collect();
    write_text(
        &dir.join(FIG6),
        &bar_chart(
            "Distance travelled to reach the goal (successful runs, mean +/- std)",
            "distance (m)",
            &legend,
            &distance_bars(&r.rows, &names),
        ),
    )?;
    let report = markdown(&r, &request.sl, &request.dqn);
    write_text(&dir.join(REPORT_MD), &report)?;
    Ok((r, report))
}

/// `render_{map}.svg`: every controller's run of the map's first case (`seed`).
fn write_renders(
    dir: &Path,
    r: &ExperimentResults,
    policies: &[(Contender, &str)],
    seed: u64,
) -> Result<(), RunFileError> {
    for run in &r.runs {
        let labels: Vec<String> = run
            .traces
            .iter()
            .zip(policies)
            .map(|((e, _), (c, _))| format!("{}: {:?}, {:.1} m", c.name, e.outcome, e.distance))
            .collect();
        let paths: Vec<_> = run
            .traces
            .iter()
            .zip(&labels)
            .zip(policies)
            .map(|(((_, t), l), p)| (l.as_str(), p.1, t.as_slice()))
            .collect();
        let title = format!("{}: case {seed}", run.map.name);
        write_text(
            &dir.join(format!("render_{}.svg", run.map.name)),
            &trajectories(&title, &outline(&run.map), run.goal, &paths),
        )?;
    }
    Ok(())
}
