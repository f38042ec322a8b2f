//! `socnav experiment goal-seeking`: the paper's comparison (III.C). The runs, tables and
//! report are `socnav_goal_learn::experiment`'s (both trained controllers, optionally the
//! expert, on the same seeds of every map); this module shows progress and writes
//! `episodes.csv`, `results.json`, the bar chart with error bars (paper fig. 6), renders
//! of every controller on the first case and `report.md`.
#![allow(clippy::print_stdout)]

use crate::cmd_goal_args::GoalExperimentArgs;
use crate::cmd_goal_svg::{distance_bars, outline};
use crate::goal_common::{load_map, policy_error, write_text};
use crate::progress::bar;
use anyhow::Context;
use socnav_eval::report::write_json;
use socnav_goal_learn::PolicyKind;
use socnav_goal_learn::experiment::{Contender, markdown, run_experiment};
use socnav_render::goal_charts::{bar_chart, trajectories};

/// `socnav experiment goal-seeking`.
pub fn goal_seeking(a: GoalExperimentArgs) -> anyhow::Result<()> {
    if a.episodes == 0 {
        anyhow::bail!("--episodes must be at least 1");
    }
    std::fs::create_dir_all(&a.output)
        .with_context(|| format!("creating {}", a.output.display()))?;
    let mut policies = vec![
        ("SL", PolicyKind::Sl, Some(a.sl.clone()), "#d62728"),
        ("DQN", PolicyKind::Dqn, Some(a.dqn.clone()), "#1f77b4"),
    ];
    if a.with_expert {
        policies.push(("expert", PolicyKind::Expert, None, "#2ca02c"));
    }
    let contenders: Vec<Contender> = policies
        .iter()
        .map(|(name, kind, model, _)| Contender {
            name: name.to_string(),
            kind: *kind,
            model: model.clone(),
        })
        .collect();
    let maps: Vec<_> = a
        .map
        .iter()
        .map(|p| load_map(p))
        .collect::<Result<_, _>>()?;
    let total = a
        .episodes
        .saturating_mul((maps.len() * policies.len()) as u64);
    let pb = bar(total, "episodes");
    let r = run_experiment(&maps, &contenders, a.episodes, a.seed, || pb.inc(1))
        .map_err(policy_error)?;
    pb.finish_and_clear();
    for run in &r.runs {
        let labels: Vec<String> = run
            .traces
            .iter()
            .zip(&contenders)
            .map(|((e, _), c)| format!("{}: {:?}, {:.1} m", c.name, e.outcome, e.distance))
            .collect();
        let paths: Vec<_> = run
            .traces
            .iter()
            .zip(&labels)
            .zip(&policies)
            .map(|(((_, t), l), p)| (l.as_str(), p.3, t.as_slice()))
            .collect();
        let title = format!("{}: case {}", run.map.name, a.seed);
        write_text(
            &a.output.join(format!("render_{}.svg", run.map.name)),
            &trajectories(&title, &outline(&run.map), run.goal, &paths),
        )?;
    }
    let csv_path = a.output.join(socnav_records::names::eval::EPISODES_CSV);
    write_text(&csv_path, &r.episodes_csv())?;
    write_json(&a.output.join("results.json"), &r.to_json())?;
    let legend: Vec<(&str, &str)> = policies.iter().map(|p| (p.0, p.3)).collect();
    let names: Vec<&str> = policies.iter().map(|p| p.0).collect();
    write_text(
        &a.output.join("fig6_distance.svg"),
        &bar_chart(
            "Distance travelled to reach the goal (successful runs, mean +/- std)",
            "distance (m)",
            &legend,
            &distance_bars(&r.rows, &names),
        ),
    )?;
    let report = markdown(&r, &a.sl, &a.dqn);
    write_text(&a.output.join("report.md"), &report)?;
    println!("{report}");
    Ok(())
}
