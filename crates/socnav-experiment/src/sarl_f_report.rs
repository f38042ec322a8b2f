//! The report of SARL vs SARL_f: the tables at the training density (with 95 %
//! intervals), the generalisation matrices and the slides' claims checked, followed by the
//! flatness table ([`crate::flatness`]), the predictor's last fit and the training cost
//! ([`crate::training_records`]), and the plots and renders ([`crate::sarl_f_figures`]).

use crate::error::Result;
use crate::flatness::flattening;
use crate::format::{clarity, opt_ci, outcome_cells};
use crate::plan::{Method, SarlFPlan};
use crate::sarl_f_figures::plots_and_renders;
use crate::training_records::{TrainRecords, predictor_and_cost};
use socnav_eval::Metrics;
use std::fmt::Write as _;

/// One entry of the generalisation matrix: a model trained at `train_humans` with `method`,
/// tested at `test_humans`.
#[derive(Clone, Debug, PartialEq)]
pub struct MatrixCell {
    /// Human count of the training.
    pub train_humans: u32,
    /// The method.
    pub method: Method,
    /// Human count of the test.
    pub test_humans: u32,
    /// Its test metrics.
    pub metrics: Metrics,
}

/// The cells as `results.json` lists them (method, train_humans, test_humans, metrics).
pub(crate) fn results_json(cells: &[MatrixCell]) -> serde_json::Value {
    serde_json::Value::Array(
        cells
            .iter()
            .map(|c| {
                serde_json::json!({
                    "method": c.method.name(), "train_humans": c.train_humans,
                    "test_humans": c.test_humans, "metrics": c.metrics
                })
            })
            .collect(),
    )
}

/// The Markdown report of a finished SARL vs SARL_f experiment (writing its plots and
/// renders on the way); `command` is quoted as the way it was made.
pub(crate) fn report(plan: &SarlFPlan, cells: &[MatrixCell], command: &str) -> Result<String> {
    let get = |h: u32, method: Method, t: u32| {
        cells
            .iter()
            .find(|c| c.train_humans == h && c.method == method && c.test_humans == t)
            .map(|c| &c.metrics)
    };
    let mut s = String::new();
    let _ = writeln!(s, "# SARL vs SARL_f\n");
    let _ = writeln!(
        s,
        "Command: `{command}`\n\nSchedule ({}): {}; seed {}, \
         robot invisible and holonomic, circle crossing; each model evaluated on CrowdNav's \
         first {} test cases. 95 % intervals: Wilson for rates, normal for means.\n",
        plan.schedule.name,
        plan.schedule.summary(),
        plan.seed,
        plan.test_episodes
    );
    let _ = writeln!(s, "## At the training density\n");
    let _ = writeln!(
        s,
        "| humans | method | success | collision | timeout | nav time (s) | discomfort freq. | min separation (m) | path length (m) |\n|---|---|---|---|---|---|---|---|---|"
    );
    for &h in &plan.humans {
        for method in Method::ALL {
            if let Some(m) = get(h, method, h) {
                let _ = writeln!(
                    s,
                    "| {h} | {method} | {} | {} | {} |",
                    outcome_cells(m),
                    opt_ci(m.min_distance, m.min_distance_ci),
                    opt_ci(m.path_length, m.path_length_ci),
                );
            }
        }
    }
    for (title, f) in [
        (
            "success rate",
            (|m: &Metrics| m.success_rate) as fn(&Metrics) -> f64,
        ),
        ("discomfort frequency", |m: &Metrics| m.discomfort_frequency),
    ] {
        let _ = writeln!(
            s,
            "\n## Generalisation: {title} (rows: trained at, columns: tested at)\n"
        );
        let header: Vec<String> = plan.humans.iter().map(|t| format!("{t} humans")).collect();
        let _ = writeln!(s, "| method | trained at | {} |", header.join(" | "));
        let _ = writeln!(s, "|---|---|{}", "---|".repeat(plan.humans.len()));
        for method in Method::ALL {
            for &h in &plan.humans {
                let cells: Vec<String> = plan
                    .humans
                    .iter()
                    .map(|&t| get(h, method, t).map_or("-".into(), |m| format!("{:.3}", f(m))))
                    .collect();
                let _ = writeln!(s, "| {method} | {h} | {} |", cells.join(" | "));
            }
        }
    }
    let _ = writeln!(
        s,
        "\n## The slides' claims, checked here\n\nA difference whose 95 % intervals overlap is \
         called \"no clear difference\" (its direction is still given).\n"
    );
    for &h in &plan.humans {
        if let (Some(a), Some(b)) = (get(h, Method::Sarl, h), get(h, Method::SarlF, h)) {
            let discomfort_lower = b.discomfort_frequency < a.discomfort_frequency;
            let _ = writeln!(
                s,
                "- {h} humans: discomfort SARL_f {:.3} vs SARL {:.3} ({}{}); success SARL_f {:.3} vs SARL {:.3} ({}{}).",
                b.discomfort_frequency,
                a.discomfort_frequency,
                if discomfort_lower {
                    "lower, as claimed"
                } else {
                    "not lower"
                },
                clarity(b.discomfort_frequency_ci, a.discomfort_frequency_ci),
                b.success_rate,
                a.success_rate,
                match (h <= 10, b.success_rate < a.success_rate) {
                    (true, true) => "lower, as claimed at 5 and 10",
                    (true, false) => "not lower, unlike the slides at 5 and 10",
                    (false, false) => "not lower, as claimed at 15 and 20",
                    (false, true) => "lower, unlike the slides at 15 and 20",
                },
                clarity(Some(b.success_rate_ci), Some(a.success_rate_ci)),
            );
        }
    }
    let records = TrainRecords::load(plan);
    flattening(plan, &records, &mut s);
    predictor_and_cost(plan, &records, &mut s);
    plots_and_renders(plan, &records, &mut s)?;
    Ok(s)
}
