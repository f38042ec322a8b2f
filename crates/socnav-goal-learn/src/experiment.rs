//! The paper's comparison (III.C) as a library: every controller runs the same episodes
//! (same seeds: same start, goal and dynamic obstacles, re-sampled per episode) on each
//! map ([`run_experiment`]); the results give success / collision / timeout rates and
//! mean +/- std distance of successful runs per map and controller ([`Row`]), a paired
//! comparison of the first two controllers (SL, DQN) on the episodes both finished
//! ([`Paired`]), each controller's trace on the first case of each map, the per-episode
//! CSV ([`ExperimentResults::episodes_csv`]) and the Markdown report ([`markdown`]).

use crate::policy::{PolicyError, PolicyKind, controller};
use crate::summary::Summary;
use serde::Serialize;
use socnav_goal::{
    EpisodeResult, ExpertParams, GoalMap, GoalOutcome, GoalWorld, TracePose, run_episode,
    run_episodes,
};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

/// One compared controller: its name in the report, kind and model file.
#[derive(Clone, Debug, PartialEq)]
pub struct Contender {
    /// Name in tables and legends (`SL`, `DQN`, `expert`).
    pub name: String,
    /// Which controller.
    pub kind: PolicyKind,
    /// Its model file (none for the expert).
    pub model: Option<PathBuf>,
}

/// One controller on one map.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// Map name.
    pub map: String,
    /// Controller name.
    pub controller: String,
    /// Its summary.
    pub summary: Summary,
}

/// The first two controllers (SL, DQN) on the episodes both finished on one map.
#[derive(Clone, Debug, Serialize)]
pub struct Paired {
    /// Map name.
    pub map: String,
    /// Episodes both reached the goal in.
    pub both_reached: usize,
    /// Mean distance of the first controller over them, metres.
    pub sl_distance_mean: f64,
    /// Mean distance of the second controller over them, metres.
    pub dqn_distance_mean: f64,
    /// Share of them in which the second was shorter.
    pub dqn_shorter_share: f64,
}

/// One map's episodes and its first case driven by every controller.
#[derive(Clone, Debug)]
pub struct MapRun {
    /// The map.
    pub map: Arc<GoalMap>,
    /// Per controller (in order), the episodes.
    pub results: Vec<Vec<EpisodeResult>>,
    /// Per controller, a fresh controller's run of the first seed with its poses.
    pub traces: Vec<(EpisodeResult, Vec<TracePose>)>,
    /// The goal of the first case.
    pub goal: (f64, f64),
}

/// Everything [`run_experiment`] measured.
#[derive(Clone, Debug)]
pub struct ExperimentResults {
    /// The controllers, in order.
    pub contenders: Vec<Contender>,
    /// Episodes per map and controller.
    pub episodes: u64,
    /// First seed.
    pub first_seed: u64,
    /// Wall-clock seconds of the runs.
    pub seconds: f64,
    /// One row per map and controller.
    pub rows: Vec<Row>,
    /// One paired comparison per map.
    pub paired: Vec<Paired>,
    /// Per map, in order.
    pub runs: Vec<MapRun>,
}

/// Runs `episodes` episodes from `first_seed` of every contender (at least two; the
/// first two are paired) on every map; `before_each` is called before each episode.
pub fn run_experiment(
    maps: &[Arc<GoalMap>],
    contenders: &[Contender],
    episodes: u64,
    first_seed: u64,
    mut before_each: impl FnMut(),
) -> Result<ExperimentResults, PolicyError> {
    let t0 = std::time::Instant::now();
    let build = |c: &Contender, map: &GoalMap| {
        controller(c.kind, c.model.as_deref(), map, ExpertParams::default())
    };
    let (mut rows, mut paired, mut runs) = (Vec::new(), Vec::new(), Vec::new());
    for map in maps {
        let mut results = Vec::new();
        for c in contenders {
            let mut ctl = build(c, map)?;
            let r = run_episodes(map, first_seed, episodes, ctl.as_mut(), |_| before_each());
            rows.push(Row {
                map: map.name.clone(),
                controller: c.name.clone(),
                summary: Summary::of(&r),
            });
            results.push(r);
        }
        paired.push(pair(&map.name, &results[0], &results[1]));
        let mut traces = Vec::new();
        for c in contenders {
            let mut ctl = build(c, map)?;
            let mut trace = Vec::new();
            let r = run_episode(map, first_seed, ctl.as_mut(), Some(&mut trace));
            traces.push((r, trace));
        }
        let w = GoalWorld::new(Arc::clone(map), first_seed);
        runs.push(MapRun {
            map: Arc::clone(map),
            results,
            traces,
            goal: (w.goal.x, w.goal.y),
        });
    }
    Ok(ExperimentResults {
        contenders: contenders.to_vec(),
        episodes,
        first_seed,
        seconds: t0.elapsed().as_secs_f64(),
        rows,
        paired,
        runs,
    })
}

fn pair(map: &str, sl: &[EpisodeResult], dqn: &[EpisodeResult]) -> Paired {
    let both: Vec<(f64, f64)> = sl
        .iter()
        .zip(dqn)
        .filter(|(s, d)| s.outcome == GoalOutcome::Reached && d.outcome == GoalOutcome::Reached)
        .map(|(s, d)| (s.distance, d.distance))
        .collect();
    let n = both.len().max(1) as f64;
    Paired {
        map: map.to_string(),
        both_reached: both.len(),
        sl_distance_mean: both.iter().map(|p| p.0).sum::<f64>() / n,
        dqn_distance_mean: both.iter().map(|p| p.1).sum::<f64>() / n,
        dqn_shorter_share: both.iter().filter(|p| p.1 < p.0).count() as f64 / n,
    }
}

impl ExperimentResults {
    /// One CSV row per episode: `map,controller,seed,outcome,distance,steps,straight_line`.
    pub fn episodes_csv(&self) -> String {
        let mut csv = String::from("map,controller,seed,outcome,distance,steps,straight_line\n");
        for run in &self.runs {
            for (c, results) in self.contenders.iter().zip(&run.results) {
                for r in results {
                    let _ = writeln!(
                        csv,
                        "{},{},{},{:?},{},{},{}",
                        run.map.name,
                        c.name,
                        r.seed,
                        r.outcome,
                        r.distance,
                        r.steps,
                        r.straight_line
                    );
                }
            }
        }
        csv
    }

    /// The `results.json` document.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({ "episodes_per_map": self.episodes, "first_seed": self.first_seed, "seconds": self.seconds, "rows": self.rows, "paired": self.paired })
    }
}

/// The Markdown report; `sl` and `dqn` are the model files named in it.
pub fn markdown(r: &ExperimentResults, sl: &std::path::Path, dqn: &std::path::Path) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Goal seeking: supervised learning vs DQN\n");
    let _ = writeln!(
        s,
        "{} episodes per map and controller, seeds {}..{} (same start, goal and dynamic obstacles for every controller); SL model `{}`, DQN model `{}`; {:.0} s.\n",
        r.episodes,
        r.first_seed,
        socnav_goal::episode_seed(r.first_seed, r.episodes),
        sl.display(),
        dqn.display(),
        r.seconds
    );
    let _ = writeln!(
        s,
        "| map | controller | success [95 % Wilson interval] | collision | timeout | distance of successful runs (m) |\n|---|---|---|---|---|---|"
    );
    for row in &r.rows {
        let m = &row.summary;
        let _ = writeln!(
            s,
            "| {} | {} | {:.1} % [{:.1}, {:.1}] | {:.1} % | {:.1} % | {:.2} +/- {:.2} |",
            row.map,
            row.controller,
            100.0 * m.success_rate,
            100.0 * m.success_rate_ci[0],
            100.0 * m.success_rate_ci[1],
            100.0 * m.collision_rate,
            100.0 * m.timeout_rate,
            m.distance_mean,
            m.distance_std
        );
    }
    let _ = writeln!(
        s,
        "\nPaired comparison on the episodes both controllers finished:\n\n| map | both reached | SL distance (m) | DQN distance (m) | DQN shorter in |\n|---|---|---|---|---|"
    );
    for p in &r.paired {
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {:.2} | {:.1} % |",
            p.map,
            p.both_reached,
            p.sl_distance_mean,
            p.dqn_distance_mean,
            100.0 * p.dqn_shorter_share
        );
    }
    let maps_where = |shorter: bool| -> Vec<&str> {
        r.paired
            .iter()
            .filter(|p| p.both_reached > 0 && (p.dqn_distance_mean < p.sl_distance_mean) == shorter)
            .map(|p| p.map.as_str())
            .collect()
    };
    let (shorter, longer) = (maps_where(true), maps_where(false));
    let _ = writeln!(
        s,
        "\n**The paper's finding (RL travels a shorter distance than SL):** {}.",
        if longer.is_empty() && !shorter.is_empty() {
            format!("holds on every map ({})", shorter.join(", "))
        } else if shorter.is_empty() {
            format!(
                "does not hold on any map (DQN is not shorter on {})",
                longer.join(", ")
            )
        } else {
            format!(
                "holds on {} but not on {}",
                shorter.join(", "),
                longer.join(", ")
            )
        }
    );
    let _ = writeln!(
        s,
        "\nFigures: `fig6_distance.svg` (bar chart with error bars); renders of both controllers on case {}: {}.",
        r.first_seed,
        r.runs
            .iter()
            .map(|m| format!("`render_{}.svg`", m.map.name))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_contender_runs_the_same_seeds_and_the_report_compares_the_first_two() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let map = Arc::new(GoalMap::load(&root.join("maps/open.toml")).unwrap());
        let expert = |name: &str| Contender {
            name: name.into(),
            kind: PolicyKind::Expert,
            model: None,
        };
        let mut calls = 0;
        let r = run_experiment(&[map], &[expert("SL"), expert("DQN")], 3, u64::MAX, || {
            calls += 1
        })
        .unwrap();
        assert_eq!(calls, 6);
        let seeds: Vec<u64> = r.runs[0].results[1].iter().map(|e| e.seed).collect();
        assert_eq!(seeds, [u64::MAX, 0, 1]);
        assert_eq!(r.runs[0].results[0], r.runs[0].results[1]);
        assert_eq!(r.episodes_csv().lines().count(), 7);
        assert_eq!(r.paired[0].dqn_shorter_share, 0.0);
        let md = markdown(&r, "a".as_ref(), "b".as_ref());
        assert!(md.contains("seeds 18446744073709551615..2"), "{md}");
        assert!(
            md.contains("| open | SL |") && md.contains("does not hold on any map"),
            "{md}"
        );
        assert_eq!(r.to_json()["rows"].as_array().map(Vec::len), Some(2));
    }
}
