//! The figures of the SARL vs SARL_f report: per density the test-metric bars, the
//! learning curves, the predictor's probes, and renders (GIFs) of the test cases where SARL
//! and SARL_f behave most differently, written under `plots/` and `renders/` and linked
//! from the report.

use crate::error::{ExperimentError, Result};
use crate::outcome::write_png;
use crate::plan::{Method, SarlFPlan};
use crate::training_records::TrainRecords;
use socnav_records::names::{eval, run};
use socnav_sim::{EpisodeLog, Outcome};
use std::fmt::Write as _;

/// Writes the figures and appends their section to the report `s`.
pub(crate) fn plots_and_renders(
    plan: &SarlFPlan,
    records: &TrainRecords,
    s: &mut String,
) -> Result<()> {
    let plots = plan.output.join("plots");
    std::fs::create_dir_all(&plots).map_err(ExperimentError::io("creating", &plots))?;
    let _ = writeln!(s, "\n## Plots and renders\n");
    for &h in &plan.humans {
        let mut bars = Vec::new();
        let mut curves = Vec::new();
        let mut missing_curves = Vec::new();
        for method in Method::ALL {
            let e = plan.eval_dir(h, method, h);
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
        let probes_csv = plan.train_dir(h, Method::SarlF).join(run::PREDICTOR_CSV);
        if let Ok(fits) = socnav_render::probes_plot::read(&probes_csv) {
            write_png(
                &plots.join(format!("h{h}-probes.png")),
                socnav_render::probes_plot::probes_figure(&fits)?,
            )?;
            let _ = writeln!(s, "![reward predictor probes](plots/h{h}-probes.png)\n");
        }
        for (case, why) in differing_cases(plan, h)? {
            let renders = plan.output.join("renders");
            std::fs::create_dir_all(&renders).map_err(ExperimentError::io("creating", &renders))?;
            let mut cells = Vec::new();
            for method in Method::ALL {
                let jsonl = plan.eval_dir(h, method, h).join(eval::EPISODES_JSONL);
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
    let read = |method: Method| -> Result<Vec<EpisodeLog>> {
        let path = plan.eval_dir(h, method, h).join(eval::EPISODES_JSONL);
        socnav_sim::read_jsonl(&path)
            .map_err(|source| ExperimentError::Trajectories { path, source })
    };
    let (a, b) = (read(Method::Sarl)?, read(Method::SarlF)?);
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
