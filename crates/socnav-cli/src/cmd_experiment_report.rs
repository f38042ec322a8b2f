//! The report side of `socnav experiment sarl-f`: `results.json`, the Markdown tables
//! (training density with 95 % intervals, generalisation matrices, the slides' claims
//! checked, the predictor's last fit, training cost), learning-curve and test-metric plots,
//! probe plots, and renders of the test cases where SARL and SARL_f differ most.

use crate::cmd_experiment::{METHODS, SarlFPlan, eval_dir, schedule_summary, train_dir};
use anyhow::{Context, Result};
use socnav_eval::Metrics;
use socnav_render::train_csv::TrainLog;
use socnav_sim::{EpisodeLog, Outcome};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

pub(crate) fn results_json(results: &[(u32, &str, u32, Metrics)]) -> serde_json::Value {
    serde_json::Value::Array(
        results
            .iter()
            .map(|(h, method, t, m)| {
                serde_json::json!({
                    "method": method, "train_humans": h, "test_humans": t, "metrics": m
                })
            })
            .collect(),
    )
}

/// `""` when both 95 % intervals are known and apart, else a note that the difference
/// is not clear (overlapping or unknown intervals).
fn clarity(x: Option<[f64; 2]>, y: Option<[f64; 2]>) -> &'static str {
    match (x, y) {
        (Some(x), Some(y)) if x[1] < y[0] || y[1] < x[0] => "",
        (Some(_), Some(_)) => "; no clear difference: the intervals overlap",
        _ => "; no interval to judge it by",
    }
}

fn ci(v: f64, c: [f64; 2]) -> String {
    format!("{v:.3} [{:.3}, {:.3}]", c[0], c[1])
}

fn opt_ci(v: Option<f64>, c: Option<[f64; 2]>) -> String {
    match (v, c) {
        (Some(v), Some(c)) => format!("{v:.2} [{:.2}, {:.2}]", c[0], c[1]),
        (Some(v), None) => format!("{v:.2}"),
        _ => "-".into(),
    }
}

/// The cells both reports share: success, collision, timeout, nav time, discomfort.
pub(crate) fn outcome_cells(m: &Metrics) -> String {
    format!(
        "{} | {} | {:.3} | {} | {}",
        ci(m.success_rate, m.success_rate_ci),
        ci(m.collision_rate, m.collision_rate_ci),
        m.timeout_rate,
        opt_ci(Some(m.nav_time), m.nav_time_ci),
        // Three decimals: the methods and orders differ by thousandths here.
        m.discomfort_frequency_ci.map_or_else(
            || format!("{:.3}", m.discomfort_frequency),
            |c| ci(m.discomfort_frequency, c)
        ),
    )
}

pub(crate) fn report(
    plan: &SarlFPlan,
    results: &[(u32, &str, u32, Metrics)],
    command: &str,
) -> Result<String> {
    let get = |h: u32, method: &str, t: u32| {
        results
            .iter()
            .find(|r| r.0 == h && r.1 == method && r.2 == t)
            .map(|r| &r.3)
    };
    let mut s = String::new();
    let _ = writeln!(s, "# SARL vs SARL_f\n");
    let _ = writeln!(
        s,
        "Command: `{command}`\n\nSchedule ({}): {}; seed {}, \
         robot invisible and holonomic, circle crossing; each model evaluated on CrowdNav's \
         first {} test cases. 95 % intervals: Wilson for rates, normal for means.\n",
        plan.base_name,
        schedule_summary(&plan.base),
        plan.seed,
        plan.test_episodes
    );
    let _ = writeln!(s, "## At the training density\n");
    let _ = writeln!(
        s,
        "| humans | method | success | collision | timeout | nav time (s) | discomfort freq. | min separation (m) | path length (m) |\n|---|---|---|---|---|---|---|---|---|"
    );
    for &h in &plan.humans {
        for (method, _) in METHODS {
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
        for (method, _) in METHODS {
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
        if let (Some(a), Some(b)) = (get(h, "sarl", h), get(h, "sarl_f", h)) {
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
    predictor_and_cost(plan, &records, &mut s)?;
    plots_and_renders(plan, &records, &mut s)?;
    Ok(s)
}

/// Every training's `train.csv`, read once for the flatness table, the cost table and the
/// learning curves; an unreadable record keeps its error for the rows that name it.
pub(crate) struct TrainRecords(BTreeMap<(u32, &'static str), Result<TrainLog, String>>);

impl TrainRecords {
    pub(crate) fn load(plan: &SarlFPlan) -> Self {
        let mut map = BTreeMap::new();
        for &h in &plan.humans {
            for (method, _) in METHODS {
                let csv = train_dir(plan, h, method).join(socnav_records::names::run::TRAIN_CSV);
                let log = socnav_render::train_csv::read(&csv).map_err(|e| e.to_string());
                map.insert((h, method), log);
            }
        }
        Self(map)
    }

    fn get(&self, h: u32, method: &'static str) -> Result<&TrainLog, &str> {
        match self.0.get(&(h, method)) {
            Some(Ok(log)) => Ok(log),
            Some(Err(e)) => Err(e),
            None => Err("not loaded"),
        }
    }
}

/// Whether each training's curve had flattened by the end of the schedule
/// ([`socnav_render::learning_trend`]), with the last validations.
fn flattening(plan: &SarlFPlan, records: &TrainRecords, s: &mut String) {
    let _ = writeln!(
        s,
        "\n## Has training flattened?\n\n\
         Training success (exploration included) and mean discounted return under the run's \
         own reward over the third and the last quarter of the RL episodes. Flat: the success \
         change is within max({:.2}, its 95 % noise); the return's change is shown with its \
         95 % noise and not judged.\n\n\
         | humans | method | RL episodes | success, 3rd -> 4th quarter | change (noise) | \
         return, 3rd -> 4th quarter | change (noise) | last validations | verdict |\n\
         |---|---|---|---|---|---|---|---|---|",
        socnav_render::learning_trend::FLAT_SUCCESS_TOLERANCE
    );
    for &h in &plan.humans {
        for (method, _) in METHODS {
            // A missing record or a run too short to judge is a row saying so, never a
            // silently absent row (a reader would take the table as complete).
            let log = match records.get(h, method) {
                Ok(log) => log,
                Err(e) => {
                    let _ = writeln!(s, "| {h} | {method} | no record: {e} | | | | | | |");
                    continue;
                }
            };
            let Some(t) = socnav_render::learning_trend::trend(log) else {
                let _ = writeln!(
                    s,
                    "| {h} | {method} | {} | | | | | | too few RL episodes to judge |",
                    log.rl.len()
                );
                continue;
            };
            let vals: Vec<String> = log
                .val
                .iter()
                .rev()
                .take(4)
                .rev()
                .filter_map(|v| Some(format!("{:.2}@{}", v.success_rate?, v.episode)))
                .collect();
            let _ = writeln!(
                s,
                "| {h} | {method} | {} | {:.3} -> {:.3} | {:+.3} ({:.3}) | {:.3} -> {:.3} | {:+.3} ({:.3}) | {} | {} |",
                log.rl.len(),
                t.earlier.success,
                t.last.success,
                t.last.success - t.earlier.success,
                t.success_noise,
                t.earlier.return_mean,
                t.last.return_mean,
                t.last.return_mean - t.earlier.return_mean,
                t.return_noise,
                vals.join(", "),
                t.verdict.label()
            );
        }
    }
}

/// The predictor's last fit per density (held-out accuracy, probe order) and what the
/// predictor cost in wall time against plain SARL on the same schedule.
pub(crate) fn predictor_and_cost(
    plan: &SarlFPlan,
    records: &TrainRecords,
    s: &mut String,
) -> Result<()> {
    let _ = writeln!(
        s,
        "\n## Reward predictor at the end of training\n\n\
         Held-out pairwise ranking accuracy of the last refit (state pairs uniform and \
         class-balanced, 8-step segment pairs) and the probe rewards (acceptance: state >= 0.95, \
         segment >= 0.9, Success > Other > Discomfort > Collision).\n\n\
         | humans | fits | state acc. | balanced | segment acc. | Success | Other | Discomfort | Collision | probes ordered |\n\
         |---|---|---|---|---|---|---|---|---|---|"
    );
    for &h in &plan.humans {
        let csv = train_dir(plan, h, "sarl_f").join(socnav_records::names::run::PREDICTOR_CSV);
        // A missing or unreadable record is a row saying so, never a silently absent row.
        let fits = match socnav_render::probes_plot::read(&csv) {
            Ok(fits) => fits,
            Err(e) => {
                let _ = writeln!(s, "| {h} | no record: {e} | | | | | | | | |");
                continue;
            }
        };
        // `read` refuses a record without a fit, so there is a last one.
        let Some(last) = fits.last() else { continue };
        let p = last.probes;
        let ordered = p[0] > p[1] && p[1] > p[2] && p[2] > p[3];
        let _ = writeln!(
            s,
            "| {h} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {} |",
            fits.len(),
            last.accuracy[0],
            last.accuracy[1],
            last.accuracy[2],
            p[0],
            p[1],
            p[2],
            p[3],
            if ordered { "yes" } else { "no" }
        );
    }
    let _ = writeln!(
        s,
        "\n## Training cost\n\n\
         Wall time of each training as logged in its `train.csv` (demonstrations, predictor \
         warm-up, imitation, RL; the acceptance bound is SARL_f <= 1.5x SARL). Trainings that \
         ran while other work shared the cores are not comparable across rows, only within.\n\n\
         | humans | SARL (min) | SARL_f (min) | ratio |\n|---|---|---|---|"
    );
    let minutes =
        |t: Option<f64>| t.map_or("no record".to_string(), |t| format!("{:.1}", t / 60.0));
    let wall =
        |h: u32, method: &'static str| records.get(h, method).ok().and_then(|l| l.wall_seconds);
    for &h in &plan.humans {
        let (a, b) = (wall(h, "sarl"), wall(h, "sarl_f"));
        let ratio = match (a, b) {
            (Some(a), Some(b)) => format!("{:.2}", b / a),
            _ => "-".to_string(),
        };
        let _ = writeln!(s, "| {h} | {} | {} | {ratio} |", minutes(a), minutes(b));
    }
    Ok(())
}

pub(crate) fn plots_and_renders(
    plan: &SarlFPlan,
    records: &TrainRecords,
    s: &mut String,
) -> Result<()> {
    let plots = plan.output.join("plots");
    std::fs::create_dir_all(&plots).context("creating plots/")?;
    let write_png = |path: &Path, canvas: socnav_render::canvas::Canvas| -> Result<()> {
        socnav_render::replay::write_atomic(path, &canvas.png())
            .with_context(|| format!("writing {}", path.display()))
    };
    let _ = writeln!(s, "\n## Plots and renders\n");
    for &h in &plan.humans {
        let mut bars = Vec::new();
        let mut curves = Vec::new();
        let mut missing_curves = Vec::new();
        for (method, _) in METHODS {
            let e = eval_dir(plan, h, method, h);
            bars.push((
                method.to_string(),
                socnav_render::eval_plot::read_dir_metrics(&e)?,
            ));
            // A model whose training record is lost is still tested and reported; its
            // curve is named as missing rather than failing the whole report.
            match records.get(h, method) {
                Ok(log) => curves.push((method.to_string(), log.clone())),
                Err(e) => missing_curves.push(format!("{method}: {e}")),
            }
        }
        let bar_png = plots.join(format!("h{h}-eval.png"));
        write_png(&bar_png, socnav_render::eval_plot::eval_bars(&bars)?)?;
        let _ = writeln!(
            s,
            "### {h} humans\n\n![test metrics](plots/h{h}-eval.png)\n"
        );
        if !curves.is_empty() {
            let curve_png = plots.join(format!("h{h}-train.png"));
            write_png(
                &curve_png,
                socnav_render::curves::learning_curves(&curves, 200)?,
            )?;
            let _ = writeln!(s, "![learning curves](plots/h{h}-train.png)\n");
        }
        for m in &missing_curves {
            let _ = writeln!(s, "No learning curve for {m}\n");
        }
        let probes_csv =
            train_dir(plan, h, "sarl_f").join(socnav_records::names::run::PREDICTOR_CSV);
        if let Ok(fits) = socnav_render::probes_plot::read(&probes_csv) {
            write_png(
                &plots.join(format!("h{h}-probes.png")),
                socnav_render::probes_plot::probes_figure(&fits)?,
            )?;
            let _ = writeln!(s, "![reward predictor probes](plots/h{h}-probes.png)\n");
        }
        for (case, why) in differing_cases(plan, h)? {
            let renders = plan.output.join("renders");
            std::fs::create_dir_all(&renders).context("creating renders/")?;
            let mut cells = Vec::new();
            for (method, _) in METHODS {
                let jsonl =
                    eval_dir(plan, h, method, h).join(socnav_records::names::eval::EPISODES_JSONL);
                let log = socnav_render::episodes::load_case(&jsonl, case)?;
                let name = format!("h{h}-case{case}-{method}.gif");
                socnav_render::render_episode(&log, &renders.join(&name), &Default::default())?;
                cells.push(format!("![{method}](renders/{name})"));
            }
            let _ = writeln!(
                s,
                "Test case {case} ({why}):\n\n| SARL | SARL_f |\n|---|---|\n| {} | {} |\n",
                cells[0], cells[1]
            );
        }
    }
    Ok(())
}

/// Up to two test cases where SARL and SARL_f behave most differently at `h` humans: the
/// first where one reaches the goal and the other does not, and the one where both reach it
/// with the largest difference in navigation time (a detour or a wait).
fn differing_cases(plan: &SarlFPlan, h: u32) -> Result<Vec<(u64, String)>> {
    let read = |method: &str| -> Result<Vec<EpisodeLog>> {
        let path = eval_dir(plan, h, method, h).join(socnav_records::names::eval::EPISODES_JSONL);
        socnav_sim::episode::read_jsonl(&path)
            .with_context(|| format!("reading {}", path.display()))
    };
    let (a, b) = (read("sarl")?, read("sarl_f")?);
    let mut outcome: Option<(u64, String)> = None;
    let mut timing: Option<(usize, u64, String)> = None;
    for (x, y) in a.iter().zip(&b) {
        let (xs, ys) = (
            matches!(x.outcome, Outcome::ReachGoal),
            matches!(y.outcome, Outcome::ReachGoal),
        );
        if xs != ys {
            if outcome.is_none() {
                let why = format!("SARL: {}, SARL_f: {}", x.outcome.name(), y.outcome.name());
                outcome = Some((x.case.case, why));
            }
        } else if xs {
            let (tx, ty) = (x.steps.len(), y.steps.len());
            if timing.as_ref().is_none_or(|t| tx.abs_diff(ty) > t.0) {
                let why = format!("both reach the goal, in {tx} vs {ty} steps");
                timing = Some((tx.abs_diff(ty), x.case.case, why));
            }
        }
    }
    Ok(outcome
        .into_iter()
        .chain(timing.map(|(_, c, w)| (c, w)))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::{TrainRecords, clarity, flattening, predictor_and_cost};
    use crate::cmd_experiment::{SarlFPlan, train_dir};
    use socnav_learn::TrainConfig;

    #[test]
    fn a_density_without_a_readable_predictor_record_gets_a_row_that_says_so() {
        let output =
            std::env::temp_dir().join(format!("socnav-report-probes-{}", std::process::id()));
        let plan = SarlFPlan {
            humans: vec![5, 10],
            base: TrainConfig::default(),
            base_name: "test".into(),
            test_episodes: 1,
            order: None,
            methods: vec!["sarl_f".into()],
            output: output.clone(),
            seed: 0,
        };
        // 5 humans: no predictor.csv at all; 10 humans: a header and no refit.
        let dir = train_dir(&plan, 10, "sarl_f");
        std::fs::create_dir_all(&dir).unwrap();
        let header = "stage,episode,fit_steps,stored_steps,loss,state_accuracy,\
                      state_accuracy_balanced,segment_accuracy,probe_success,probe_other,\
                      probe_discomfort,probe_collision,shift,scale\n";
        std::fs::write(dir.join(socnav_records::names::run::PREDICTOR_CSV), header).unwrap();
        let mut s = String::new();
        predictor_and_cost(&plan, &TrainRecords::load(&plan), &mut s).unwrap();
        std::fs::remove_dir_all(&output).unwrap();
        assert!(s.contains("| 5 | no record: "), "{s}");
        assert!(s.contains("| 10 | no record: "), "{s}");
        assert!(s.contains("no fits recorded"), "{s}");
        // Neither density has a train.csv: the cost table says so rather than omitting them.
        assert!(s.contains("| 5 | no record | no record | - |"), "{s}");
        assert!(s.contains("| 10 | no record | no record | - |"), "{s}");
    }

    #[test]
    fn a_run_without_a_readable_training_record_gets_a_flatness_row_that_says_so() {
        let output =
            std::env::temp_dir().join(format!("socnav-report-flat-{}", std::process::id()));
        let plan = SarlFPlan {
            humans: vec![5],
            base: TrainConfig::default(),
            base_name: "test".into(),
            test_episodes: 1,
            order: None,
            methods: vec!["sarl".into(), "sarl_f".into()],
            output: output.clone(),
            seed: 0,
        };
        let mut s = String::new();
        flattening(&plan, &TrainRecords::load(&plan), &mut s);
        let _ = std::fs::remove_dir_all(&output);
        assert!(s.contains("| 5 | sarl | no record: "), "{s}");
        assert!(s.contains("| 5 | sarl_f | no record: "), "{s}");
    }

    #[test]
    fn a_difference_is_clear_only_when_both_intervals_are_apart() {
        assert_eq!(clarity(Some([0.1, 0.2]), Some([0.3, 0.4])), "");
        assert_eq!(clarity(Some([0.3, 0.4]), Some([0.1, 0.2])), "");
        assert!(clarity(Some([0.1, 0.3]), Some([0.2, 0.4])).contains("overlap"));
        assert!(clarity(None, Some([0.2, 0.4])).contains("no interval"));
    }
}
