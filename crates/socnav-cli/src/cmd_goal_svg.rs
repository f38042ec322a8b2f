//! The goal-seeking figures of `socnav experiment goal-seeking`: the data handed to
//! `socnav_render::goal_charts` (which draws them as SVG from plain data) — a map's
//! outline for the trajectory renders and the distance bars of fig. 6.

use socnav_goal::GoalMap;
use socnav_goal_learn::experiment::Row;
use socnav_render::goal_charts::{Bar, MapOutline};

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
