//! Aggregate metrics of a suite (the definitions are in `docs/file-formats.md`), with 95 % intervals, plus CrowdNav's
//! own figures for comparison with published tables.

use crate::episode_stats::EpisodeStats;
use crate::stats::{mean_ci, ratio_bootstrap, wilson};

/// The metrics of one evaluated suite: `metrics.json`'s schema, owned by
/// [`socnav_records::metrics_json`] (which also reads the file back).
pub use socnav_records::metrics_json::Metrics;

/// Aggregates per-episode figures. `time_limit` and `time_step` reproduce CrowdNav's
/// conventions.
pub fn aggregate(stats: &[EpisodeStats], time_limit: f64, time_step: f64) -> Metrics {
    let n = stats.len();
    let count = |o: &str| stats.iter().filter(|s| s.outcome == o).count();
    let (succ, coll, tout) = (count("reach_goal"), count("collision"), count("timeout"));
    let rate = |k: usize| if n == 0 { 0.0 } else { k as f64 / n as f64 };
    let successes: Vec<&EpisodeStats> =
        stats.iter().filter(|s| s.outcome == "reach_goal").collect();

    let collect = |f: &dyn Fn(&EpisodeStats) -> Option<f64>| -> Vec<f64> {
        stats.iter().filter_map(f).collect()
    };
    let nav = mean_ci(&successes.iter().map(|s| s.time).collect::<Vec<_>>());
    let path = mean_ci(&successes.iter().map(|s| s.path_length).collect::<Vec<_>>());
    let ret = mean_ci(&collect(&|s| Some(s.discounted_return))).unwrap_or((0.0, [0.0, 0.0]));
    let spl = mean_ci(&collect(&|s| Some(s.spl))).unwrap_or((0.0, [0.0, 0.0]));
    let min_d = mean_ci(&collect(&|s| s.min_distance));
    let jerk = mean_ci(&collect(&|s| s.jerk));
    let ttc = mean_ci(&collect(&|s| s.min_time_to_collision));
    let danger: Vec<f64> = stats.iter().map(|s| s.danger_steps as f64).collect();
    let steps: Vec<f64> = stats.iter().map(|s| s.steps as f64).collect();
    let gaps: Vec<f64> = stats.iter().map(|s| s.danger_gap_sum).collect();
    let freq = ratio_bootstrap(&danger, &steps);
    let sep = ratio_bootstrap(&gaps, &danger);
    let mean_of = |v: Vec<f64>| {
        if v.is_empty() {
            0.0
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };

    let timed_out: Vec<&EpisodeStats> = stats.iter().filter(|s| s.outcome == "timeout").collect();
    let stuck_humans: usize = timed_out.iter().map(|s| s.humans_not_at_goal).sum();
    let all_humans: usize = timed_out.iter().map(|s| s.humans).sum();
    let crowdnav_time: f64 = stats
        .iter()
        .map(|s| {
            if s.outcome == "timeout" {
                time_limit
            } else {
                s.time
            }
        })
        .sum();
    let crowdnav_steps = crowdnav_time / time_step;

    Metrics {
        episodes: n,
        success_rate: rate(succ),
        success_rate_ci: wilson(succ, n),
        collision_rate: rate(coll),
        collision_rate_ci: wilson(coll, n),
        timeout_rate: rate(tout),
        timeout_rate_ci: wilson(tout, n),
        nav_time: nav.map_or(time_limit, |m| m.0),
        nav_time_ci: nav.map(|m| m.1),
        discounted_reward: ret.0,
        discounted_reward_ci: ret.1,
        discomfort_frequency: freq.map_or(0.0, |f| f.0),
        discomfort_frequency_ci: freq.map(|f| f.1),
        min_separation_in_danger: sep.map(|s| s.0),
        min_separation_in_danger_ci: sep.map(|s| s.1),
        path_length: path.map(|p| p.0),
        path_length_ci: path.map(|p| p.1),
        spl: spl.0,
        spl_ci: spl.1,
        min_distance: min_d.map(|m| m.0),
        min_distance_ci: min_d.map(|m| m.1),
        jerk: jerk.map(|j| j.0),
        jerk_ci: jerk.map(|j| j.1),
        intimate_intrusion: mean_of(collect(&|s| Some(s.intimate_share))),
        personal_intrusion: mean_of(collect(&|s| Some(s.personal_share))),
        min_time_to_collision: ttc.map(|t| t.0),
        humans_stuck: (all_humans > 0).then(|| stuck_humans as f64 / all_humans as f64),
        crowdnav_danger_frequency: if crowdnav_steps > 0.0 {
            danger.iter().sum::<f64>() / crowdnav_steps
        } else {
            0.0
        },
    }
}
