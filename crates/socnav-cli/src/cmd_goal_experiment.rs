//! `socnav experiment goal-seeking`: the paper's comparison (III.C). Both trained
//! controllers (and optionally the expert) run the same episodes (same seeds: same start,
//! goal and dynamic obstacles, re-sampled per episode) on each map; the report gives
//! success / collision / timeout rates and mean +/- std distance of successful runs, a
//! paired comparison on the episodes both controllers finished, a bar chart with error
//! bars (paper fig. 6) and renders of both controllers on the same case.
#![allow(clippy::print_stdout)]

use crate::cmd_goal::write_text;
use crate::cmd_goal::{controller, load_map};
use crate::cmd_goal_args::{GoalExperimentArgs, GoalPolicy};
use crate::cmd_goal_svg::{Bar, bar_chart, trajectories};
use crate::progress::bar;
use anyhow::Context;
use serde::Serialize;
use socnav_eval::report::write_json;
use socnav_goal::{GoalOutcome, GoalWorld};
use socnav_goal_learn::{EpisodeResult, Summary, run_episode};
use std::fmt::Write as _;
use std::sync::Arc;

#[derive(Serialize)]
struct Row {
    map: String,
    controller: String,
    summary: Summary,
}

#[derive(Serialize)]
struct Paired {
    map: String,
    both_reached: usize,
    sl_distance_mean: f64,
    dqn_distance_mean: f64,
    dqn_shorter_share: f64,
}

/// `socnav experiment goal-seeking`.
pub fn goal_seeking(a: GoalExperimentArgs) -> anyhow::Result<()> {
    if a.episodes == 0 {
        anyhow::bail!("--episodes must be at least 1");
    }
    std::fs::create_dir_all(&a.output)
        .with_context(|| format!("creating {}", a.output.display()))?;
    let mut policies = vec![
        ("SL", GoalPolicy::Sl, Some(a.sl.clone()), "#d62728"),
        ("DQN", GoalPolicy::Dqn, Some(a.dqn.clone()), "#1f77b4"),
    ];
    if a.with_expert {
        policies.push(("expert", GoalPolicy::Expert, None, "#2ca02c"));
    }
    let maps: Vec<_> = a
        .map
        .iter()
        .map(|p| load_map(p))
        .collect::<Result<_, _>>()?;
    let pb = bar(
        a.episodes
            .saturating_mul((maps.len() * policies.len()) as u64),
        "episodes",
    );
    let t0 = std::time::Instant::now();
    let mut rows = Vec::new();
    let mut paired = Vec::new();
    let mut csv = String::from("map,controller,seed,outcome,distance,steps,straight_line\n");
    for map in &maps {
        let mut per_policy: Vec<Vec<EpisodeResult>> = Vec::new();
        for (name, policy, model, color) in &policies {
            let mut c = controller(*policy, model.as_deref(), map)?;
            let results: Vec<EpisodeResult> = (0..a.episodes)
                .map(|k| {
                    pb.inc(1);
                    run_episode(map, a.seed.wrapping_add(k), c.as_mut(), None)
                })
                .collect();
            for r in &results {
                let _ = writeln!(
                    csv,
                    "{},{name},{},{:?},{},{},{}",
                    map.name, r.seed, r.outcome, r.distance, r.steps, r.straight_line
                );
            }
            rows.push(Row {
                map: map.name.clone(),
                controller: name.to_string(),
                summary: Summary::of(&results),
            });
            per_policy.push(results);
            let _ = color;
        }
        let (sl, dqn) = (&per_policy[0], &per_policy[1]);
        let both: Vec<(f64, f64)> = sl
            .iter()
            .zip(dqn)
            .filter(|(s, d)| s.outcome == GoalOutcome::Reached && d.outcome == GoalOutcome::Reached)
            .map(|(s, d)| (s.distance, d.distance))
            .collect();
        let n = both.len().max(1) as f64;
        paired.push(Paired {
            map: map.name.clone(),
            both_reached: both.len(),
            sl_distance_mean: both.iter().map(|p| p.0).sum::<f64>() / n,
            dqn_distance_mean: both.iter().map(|p| p.1).sum::<f64>() / n,
            dqn_shorter_share: both.iter().filter(|p| p.1 < p.0).count() as f64 / n,
        });
        // Render both controllers on the first case.
        let mut paths = Vec::new();
        for (name, policy, model, color) in &policies {
            let mut c = controller(*policy, model.as_deref(), map)?;
            let mut trace = Vec::new();
            let r = run_episode(map, a.seed, c.as_mut(), Some(&mut trace));
            paths.push((
                format!("{name}: {:?}, {:.1} m", r.outcome, r.distance),
                *color,
                trace,
            ));
        }
        let w = GoalWorld::new(Arc::clone(map), a.seed);
        let refs: Vec<crate::cmd_goal_svg::Path<'_>> = paths
            .iter()
            .map(|(l, c, t)| (l.as_str(), *c, t.as_slice()))
            .collect();
        write_text(
            &a.output.join(format!("render_{}.svg", map.name)),
            &trajectories(
                &format!("{}: case {}", map.name, a.seed),
                map,
                (w.goal.x, w.goal.y),
                &refs,
            ),
        )?;
    }
    pb.finish_and_clear();
    let secs = t0.elapsed().as_secs_f64();
    write_text(
        &a.output.join(socnav_records::names::eval::EPISODES_CSV),
        &csv,
    )?;
    write_json(
        &a.output.join("results.json"),
        &serde_json::json!({ "episodes_per_map": a.episodes, "first_seed": a.seed, "seconds": secs, "rows": rows, "paired": paired }),
    )?;
    let legend: Vec<(&str, &str)> = policies.iter().map(|p| (p.0, p.3)).collect();
    let bars: Vec<Bar> = rows
        .iter()
        .map(|r| Bar {
            group: r.map.clone(),
            series: policies
                .iter()
                .position(|p| p.0 == r.controller)
                .unwrap_or(0),
            mean: r.summary.distance_mean,
            std: r.summary.distance_std,
        })
        .collect();
    write_text(
        &a.output.join("fig6_distance.svg"),
        &bar_chart(
            "Distance travelled to reach the goal (successful runs, mean +/- std)",
            "distance (m)",
            &legend,
            &bars,
        ),
    )?;
    let report = markdown(
        &a,
        &rows,
        &paired,
        &maps.iter().map(|m| m.name.clone()).collect::<Vec<_>>(),
        secs,
    );
    write_text(&a.output.join("report.md"), &report)?;
    println!("{report}");
    Ok(())
}

fn markdown(
    a: &GoalExperimentArgs,
    rows: &[Row],
    paired: &[Paired],
    maps: &[String],
    secs: f64,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Goal seeking: supervised learning vs DQN\n");
    let _ = writeln!(
        s,
        "{} episodes per map and controller, seeds {}..{} (same start, goal and dynamic obstacles for every controller); SL model `{}`, DQN model `{}`; {:.0} s.\n",
        a.episodes,
        a.seed,
        a.seed.wrapping_add(a.episodes),
        a.sl.display(),
        a.dqn.display(),
        secs
    );
    let _ = writeln!(
        s,
        "| map | controller | success [95 % Wilson interval] | collision | timeout | distance of successful runs (m) |\n|---|---|---|---|---|---|"
    );
    for r in rows {
        let m = &r.summary;
        let _ = writeln!(
            s,
            "| {} | {} | {:.1} % [{:.1}, {:.1}] | {:.1} % | {:.1} % | {:.2} +/- {:.2} |",
            r.map,
            r.controller,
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
    for p in paired {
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
    let shorter: Vec<&str> = paired
        .iter()
        .filter(|p| p.both_reached > 0 && p.dqn_distance_mean < p.sl_distance_mean)
        .map(|p| p.map.as_str())
        .collect();
    let longer: Vec<&str> = paired
        .iter()
        .filter(|p| p.both_reached > 0 && p.dqn_distance_mean >= p.sl_distance_mean)
        .map(|p| p.map.as_str())
        .collect();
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
        a.seed,
        maps.iter()
            .map(|m| format!("`render_{m}.svg`"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s
}
