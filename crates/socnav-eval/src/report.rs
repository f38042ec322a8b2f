//! Writing evaluation results: `metrics.json`, `episodes.csv` (one row per case),
//! `episodes.jsonl` (full trajectories), all written atomically (socnav-records' writer,
//! re-exported here), and a readable text table.

use crate::episode_stats::EpisodeStats;
use crate::metrics::Metrics;
use serde::Serialize;
use socnav_sim::EpisodeLog;
use socnav_sim::write_jsonl_line;
use std::fmt::Write as _;
use std::path::Path;

pub use socnav_records::write_atomic;

/// Writes a value as pretty JSON, atomically.
pub fn write_json(path: &Path, value: &impl Serialize) -> std::io::Result<()> {
    write_atomic(path, |out| {
        serde_json::to_writer_pretty(&mut *out, value)?;
        out.write_all(b"\n")
    })
}

/// Writes the episode logs as JSONL, atomically.
pub fn write_episodes_jsonl(path: &Path, logs: &[EpisodeLog]) -> std::io::Result<()> {
    write_atomic(path, |out| {
        logs.iter().try_for_each(|l| write_jsonl_line(out, l))
    })
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// Writes one CSV row per episode, atomically.
pub fn write_episodes_csv(path: &Path, stats: &[EpisodeStats]) -> std::io::Result<()> {
    write_atomic(path, |out| {
        writeln!(
            out,
            "case,seed,outcome,time,steps,discounted_return,path_length,straight_distance,spl,min_distance,\
             danger_steps,danger_gap_sum,jerk,intimate_share,personal_share,min_time_to_collision,\
             humans,humans_not_at_goal,reward_collision,reward_discomfort,reward_goal,reward_progress,reward_time"
        )?;
        for s in stats {
            writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                s.case,
                s.seed,
                s.outcome,
                s.time,
                s.steps,
                s.discounted_return,
                s.path_length,
                s.straight_distance,
                s.spl,
                opt(s.min_distance),
                s.danger_steps,
                s.danger_gap_sum,
                opt(s.jerk),
                s.intimate_share,
                s.personal_share,
                opt(s.min_time_to_collision),
                s.humans,
                s.humans_not_at_goal,
                s.reward_collision,
                s.reward_discomfort,
                s.reward_goal,
                s.reward_progress,
                s.reward_time
            )?;
        }
        Ok(())
    })
}

fn ci(v: Option<[f64; 2]>, digits: usize) -> String {
    v.map(|[a, b]| format!("[{a:.digits$}, {b:.digits$}]"))
        .unwrap_or_else(|| "-".into())
}

fn val(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}"))
        .unwrap_or_else(|| "-".into())
}

/// A readable table: CrowdNav's line first (for comparison with published numbers), then
/// the full metric set with 95 % intervals.
pub fn table(title: &str, m: &Metrics) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{title} ({} episodes)", m.episodes);
    let _ = writeln!(
        s,
        "CrowdNav: success rate {:.2}, collision rate {:.2}, nav time {:.2}, total reward {:.4}, \
         frequency of being in danger {:.2}, average min separate distance in danger {:.2}",
        m.success_rate,
        m.collision_rate,
        m.nav_time,
        m.discounted_reward,
        m.crowdnav_danger_frequency,
        m.min_separation_in_danger.unwrap_or(0.0)
    );
    let rows: Vec<(&str, String, String)> = vec![
        (
            "success rate",
            format!("{:.3}", m.success_rate),
            ci(Some(m.success_rate_ci), 3),
        ),
        (
            "collision rate",
            format!("{:.3}", m.collision_rate),
            ci(Some(m.collision_rate_ci), 3),
        ),
        (
            "timeout rate",
            format!("{:.3}", m.timeout_rate),
            ci(Some(m.timeout_rate_ci), 3),
        ),
        (
            "nav time (s)",
            format!("{:.2}", m.nav_time),
            ci(m.nav_time_ci, 2),
        ),
        (
            "discounted reward",
            format!("{:.4}", m.discounted_reward),
            ci(Some(m.discounted_reward_ci), 4),
        ),
        (
            "discomfort frequency",
            format!("{:.3}", m.discomfort_frequency),
            ci(m.discomfort_frequency_ci, 3),
        ),
        (
            "min separation in danger (m)",
            val(m.min_separation_in_danger, 3),
            ci(m.min_separation_in_danger_ci, 3),
        ),
        (
            "path length (m)",
            val(m.path_length, 2),
            ci(m.path_length_ci, 2),
        ),
        ("SPL", format!("{:.3}", m.spl), ci(Some(m.spl_ci), 3)),
        (
            "min distance to humans (m)",
            val(m.min_distance, 3),
            ci(m.min_distance_ci, 3),
        ),
        ("jerk (m/s^3)", val(m.jerk, 2), ci(m.jerk_ci, 2)),
        (
            "intimate-zone time share",
            format!("{:.3}", m.intimate_intrusion),
            "-".into(),
        ),
        (
            "personal-zone time share",
            format!("{:.3}", m.personal_intrusion),
            "-".into(),
        ),
        (
            "min time to collision (s)",
            val(m.min_time_to_collision, 2),
            "-".into(),
        ),
        (
            "humans stuck (timeouts)",
            val(m.humans_stuck, 3),
            "-".into(),
        ),
    ];
    let w = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    let _ = writeln!(s, "{:w$}  {:>9}  95 % interval", "metric", "value");
    for (name, value, interval) in rows {
        let _ = writeln!(s, "{name:w$}  {value:>9}  {interval}");
    }
    s
}
