//! `socnav experiment orders`: the slides' future work — SARL_f trained with every
//! permutation of a set of objectives at one density, each evaluated on CrowdNav's test
//! cases, tabulated (success, collision, timeout, navigation time, discomfort, with 95 %
//! intervals), with the reward predictor's last fit and the wall time per order, a bar
//! chart and the learning curves of all orders in one figure, and a Markdown report.
//!
//! Each order is one `experiment sarl-f` training of SARL_f (`ORDER/train/hN-sarl_f`,
//! the order's names joined by `-`), so orders can also be trained one by one or in
//! parallel with `socnav experiment sarl-f --methods sarl_f --order A,B,C --output
//! DIR/A-B-C`, and this command picks them up; like there, every stage resumes.

use crate::cmd_experiment::{
    SarlFPlan, eval_dir, evaluate, schedule_summary, train_dir, train_into,
};
use crate::cmd_experiment_report::outcome_cells;
use anyhow::{Context, Result, bail};
use socnav_eval::Metrics;
use socnav_eval::report::write_json;
use socnav_learn::TrainConfig;
use socnav_learn::reward_config::RewardKind;
use socnav_render::train_csv::TrainLog;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What `socnav experiment orders` was asked to do.
pub struct OrdersPlan {
    /// The objectives whose permutations are trained.
    pub objectives: Vec<String>,
    /// Human count.
    pub humans: u32,
    /// The shared training schedule (as in [`SarlFPlan::base`]).
    pub base: TrainConfig,
    /// Where `base` came from.
    pub base_name: String,
    /// Test cases per evaluation.
    pub test_episodes: usize,
    /// Output directory.
    pub output: PathBuf,
    /// Seed of every training.
    pub seed: u64,
}

/// Every ordering of `items`, in lexicographic order of positions (the input order first).
fn permutations(items: &[String]) -> Vec<Vec<String>> {
    if items.len() <= 1 {
        return vec![items.to_vec()];
    }
    let mut out = Vec::new();
    for i in 0..items.len() {
        let mut rest = items.to_vec();
        let first = rest.remove(i);
        for mut p in permutations(&rest) {
            p.insert(0, first.clone());
            out.push(p);
        }
    }
    out
}

/// A short label for plots: the objectives' initials, e.g. `C>D>G`.
fn short_label(order: &[String]) -> String {
    order
        .iter()
        .map(|o| {
            o.chars()
                .next()
                .map_or(String::new(), |c| c.to_uppercase().collect())
        })
        .collect::<Vec<_>>()
        .join(">")
}

/// One trained and evaluated order, with its training record read once for the wall-time
/// column, `results.json` and the learning curves.
struct OrderResult {
    order: Vec<String>,
    plan: SarlFPlan,
    metrics: Metrics,
    log: TrainLog,
}

impl OrderResult {
    fn name(&self) -> String {
        self.order.join(">")
    }
    fn train_dir(&self) -> PathBuf {
        train_dir(&self.plan, self.plan.humans[0], "sarl_f")
    }
}

/// Runs the objective-order study (resuming whatever a previous call finished).
pub fn orders(plan: &OrdersPlan, command: &str) -> Result<()> {
    if plan.objectives.is_empty() || plan.objectives.len() > 4 {
        bail!(
            "--objectives needs 1 to 4 objectives (4 gives 24 trainings), got {}",
            plan.objectives.len()
        );
    }
    socnav_mo::ObjectiveOrder::from_names(&plan.objectives)?;
    crate::cmd_experiment::check_plan_inputs(plan.test_episodes, &[plan.humans])?;
    let mut rows = Vec::new();
    for order in permutations(&plan.objectives) {
        let sub = SarlFPlan {
            humans: vec![plan.humans],
            base: plan.base.clone(),
            base_name: plan.base_name.clone(),
            test_episodes: plan.test_episodes,
            order: Some(order.join(",")),
            methods: vec!["sarl_f".into()],
            output: plan.output.join(order.join("-")),
            seed: plan.seed,
        };
        // The same training `experiment sarl-f --methods sarl_f --order ...` would run.
        let dir = train_dir(&sub, plan.humans, "sarl_f");
        let config = sub.training_config(RewardKind::Predictor);
        train_into(&dir, config, plan.humans, RewardKind::Predictor)?;
        let e = eval_dir(&sub, plan.humans, "sarl_f", plan.humans);
        let metrics = evaluate(
            &sub,
            plan.humans,
            "sarl_f",
            RewardKind::Predictor,
            plan.humans,
            &e,
        )?;
        let log = socnav_render::train_csv::read(&dir.join(socnav_records::names::run::TRAIN_CSV))?;
        rows.push(OrderResult {
            order,
            plan: sub,
            metrics,
            log,
        });
    }
    let mut s = report_tables(plan, &rows, command);
    plots(plan, &rows, &mut s)?;
    let json = serde_json::Value::Array(
        rows.iter()
            .map(|r| {
                serde_json::json!({
                    "order": r.name(),
                    "metrics": r.metrics,
                    "train_wall_seconds": r.log.wall_seconds,
                })
            })
            .collect(),
    );
    write_json(&plan.output.join("results.json"), &json).context("writing results.json")?;
    let path = plan.output.join("report.md");
    socnav_eval::report::write_atomic(&path, |out| std::io::Write::write_all(out, s.as_bytes()))
        .with_context(|| format!("writing {}", path.display()))?;
    println!("{s}");
    eprintln!("wrote {}", path.display());
    Ok(())
}

/// The report's text: outcome table, the best order per measure, the predictor's last
/// fit and each training's wall time.
fn report_tables(plan: &OrdersPlan, rows: &[OrderResult], command: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Objective orders: SARL_f at {} humans

Command: `{command}`

Schedule ({}): {}; seed {}, {} test cases each, 95 % intervals (Wilson for rates, normal
for means). Plot labels use the objectives' initials, highest priority first.
",
        plan.humans,
        plan.base_name,
        schedule_summary(&plan.base),
        plan.seed,
        plan.test_episodes
    );
    let _ = writeln!(
        s,
        "| order (highest first) | success | collision | timeout | nav time (s) | discomfort freq. |\n|---|---|---|---|---|---|"
    );
    for r in rows {
        let _ = writeln!(s, "| {} | {} |", r.name(), outcome_cells(&r.metrics));
    }
    let best = |key: fn(&Metrics) -> f64, lowest: bool| {
        rows.iter()
            .filter(|r| key(&r.metrics).is_finite())
            .min_by(|a, b| {
                let (x, y) = (key(&a.metrics), key(&b.metrics));
                if lowest {
                    x.total_cmp(&y)
                } else {
                    y.total_cmp(&x)
                }
            })
            .map(|r| format!("{} ({:.3})", r.name(), key(&r.metrics)))
            .unwrap_or_else(|| "-".into())
    };
    let _ = writeln!(
        s,
        "\nHighest success: {}. Lowest collision rate: {}. Lowest discomfort frequency: {}. \
         Shortest navigation time: {}.",
        best(|m| m.success_rate, false),
        best(|m| m.collision_rate, true),
        best(|m| m.discomfort_frequency, true),
        best(|m| m.nav_time, true),
    );
    let _ = writeln!(
        s,
        "\n## Reward predictor at the end of training, and wall time\n\n\
         Held-out ranking accuracy of the last refit (state pairs uniform and class-balanced, \
         8-step segment pairs; labels follow each run's own order) and the probe rewards. \
         Wall time from each `train.csv`; runs that shared the cores with different work are \
         not comparable.\n\n\
         | order | state acc. | balanced | segment acc. | Success | Other | Discomfort | Collision | train (min) |\n\
         |---|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let dir = r.train_dir();
        let wall = r
            .log
            .wall_seconds
            .map_or("-".into(), |w| format!("{:.1}", w / 60.0));
        match socnav_render::probes_plot::read(&dir.join(socnav_records::names::run::PREDICTOR_CSV))
        {
            Ok(fits) if !fits.is_empty() => {
                let last = &fits[fits.len() - 1];
                let cells: Vec<String> = last
                    .accuracy
                    .iter()
                    .chain(&last.probes)
                    .map(|v| {
                        if v.is_finite() {
                            format!("{v:.3}")
                        } else {
                            "-".into() // a probe class that never occurred
                        }
                    })
                    .collect();
                let _ = writeln!(s, "| {} | {} | {wall} |", r.name(), cells.join(" | "));
            }
            _ => {
                let _ = writeln!(s, "| {} | - | - | - | - | - | - | - | {wall} |", r.name());
            }
        }
    }
    s
}

/// `plots/eval.png` (test metrics per order) and `plots/train.png` (learning curves).
fn plots(plan: &OrdersPlan, rows: &[OrderResult], s: &mut String) -> Result<()> {
    let dir = plan.output.join("plots");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let write_png = |path: &Path, canvas: socnav_render::canvas::Canvas| -> Result<()> {
        socnav_render::replay::write_atomic(path, &canvas.png())
            .with_context(|| format!("writing {}", path.display()))
    };
    let mut bars = Vec::new();
    let mut curves = Vec::new();
    for r in rows {
        let label = short_label(&r.order);
        let e = eval_dir(&r.plan, plan.humans, "sarl_f", plan.humans);
        bars.push((
            label.clone(),
            socnav_render::eval_plot::read_dir_metrics(&e)?,
        ));
        curves.push((label, r.log.clone()));
    }
    write_png(
        &dir.join("eval.png"),
        socnav_render::eval_plot::eval_bars(&bars)?,
    )?;
    write_png(
        &dir.join("train.png"),
        socnav_render::curves::learning_curves(&curves, 200)?,
    )?;
    let _ = writeln!(
        s,
        "\n## Plots\n\n![test metrics per order](plots/eval.png)\n\n![learning curves](plots/train.png)"
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(items: &[&str]) -> Vec<String> {
        items.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn permutations_cover_every_order_once() {
        let p = permutations(&names(&["a", "b", "c"]));
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], names(&["a", "b", "c"]));
        let mut joined: Vec<String> = p.iter().map(|v| v.join("")).collect();
        joined.sort();
        joined.dedup();
        assert_eq!(joined.len(), 6);
    }

    #[test]
    fn short_labels_are_the_initials_highest_first() {
        assert_eq!(
            short_label(&names(&["discomfort", "goal", "collision"])),
            "D>G>C"
        );
    }
}
