//! The report of the objective-order study: the outcome table per order (with 95 %
//! intervals), the best order per measure, the predictor's last fit and each training's
//! wall time, and the plots (`plots/eval.png`, test metrics per order; `plots/train.png`,
//! the learning curves of all orders).

use crate::error::{ExperimentError, Result};
use crate::format::outcome_cells;
use crate::orders_plan::OrdersPlan;
use crate::outcome::write_png;
use crate::plan::{Method, SarlFPlan};
use socnav_eval::Metrics;
use socnav_records::names::run;
use socnav_render::TrainLog;
use std::fmt::Write as _;
use std::path::PathBuf;

/// One trained and evaluated order, with its training record read once for the wall-time
/// column, `results.json` and the learning curves.
pub(crate) struct OrderResult {
    pub(crate) order: Vec<String>,
    pub(crate) plan: SarlFPlan,
    pub(crate) metrics: Metrics,
    pub(crate) log: TrainLog,
}

impl OrderResult {
    pub(crate) fn name(&self) -> String {
        self.order.join(">")
    }
    fn train_dir(&self) -> PathBuf {
        self.plan.train_dir(self.plan.humans[0], Method::SarlF)
    }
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

/// The rows as `results.json` lists them (order, metrics, training wall time).
pub(crate) fn results_json(rows: &[OrderResult]) -> serde_json::Value {
    serde_json::Value::Array(
        rows.iter()
            .map(|r| {
                serde_json::json!({
                    "order": r.name(),
                    "metrics": r.metrics,
                    "train_wall_seconds": r.log.wall_seconds,
                })
            })
            .collect(),
    )
}

/// The report's text: outcome table, the best order per measure, the predictor's last
/// fit and each training's wall time.
pub(crate) fn report_tables(plan: &OrdersPlan, rows: &[OrderResult], command: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Objective orders: SARL_f at {} humans

Command: `{command}`

Schedule ({}): {}; seed {}, {} test cases each, 95 % intervals (Wilson for rates, normal
for means). Plot labels use the objectives' initials, highest priority first.
",
        plan.humans,
        plan.schedule.name,
        plan.schedule.summary(),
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
        match socnav_render::read_probes(&dir.join(run::PREDICTOR_CSV)) {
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
pub(crate) fn plots(plan: &OrdersPlan, rows: &[OrderResult], s: &mut String) -> Result<()> {
    let dir = plan.output.join("plots");
    std::fs::create_dir_all(&dir).map_err(ExperimentError::io("creating", &dir))?;
    let mut bars = Vec::new();
    let mut curves = Vec::new();
    for r in rows {
        let label = short_label(&r.order);
        let e = r.plan.eval_dir(plan.humans, Method::SarlF, plan.humans);
        bars.push((label.clone(), socnav_render::read_dir_metrics(&e)?));
        curves.push((label, r.log.clone()));
    }
    write_png(&dir.join("eval.png"), socnav_render::eval_bars(&bars)?)?;
    write_png(
        &dir.join("train.png"),
        socnav_render::learning_curves(&curves, 200)?,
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

    #[test]
    fn short_labels_are_the_initials_highest_first() {
        let order = ["discomfort", "goal", "collision"].map(String::from);
        assert_eq!(short_label(&order), "D>G>C");
    }
}
