//! SARL vs SARL_f end to end (`spec/sarl-f.md` 6): for every human count, train SARL
//! (CrowdNav's reward) and SARL_f (the reward predictor), evaluate each at its own density
//! and at every other one (the generalisation matrix) on CrowdNav's test cases, and write
//! `results.json` and the report ([`crate::sarl_f_report`]).
//!
//! Every stage is resumable ([`crate::stages`]): a finished training or evaluation is
//! reused, an interrupted training continues from its checkpoint, so [`run_sarl_f`] can be
//! called again until it is done; a directory trained with other settings is refused
//! ([`crate::reuse`]). While some trainings are missing, a call evaluates the models
//! trained so far.

use crate::error::{ExperimentError, Result};
use crate::observer::{Event, ExperimentObserver};
use crate::outcome::{Outcome, Report, write_results};
use crate::plan::{Method, SarlFPlan, env_for};
use crate::reuse::{check_same_settings, trained};
use crate::sarl_f_report::{MatrixCell, report, results_json};
use crate::stages::{Trained, evaluate_model, train_into};

/// Runs SARL vs SARL_f (resuming whatever a previous call finished); `command` is quoted
/// in the report as the way it was made.
pub fn run_sarl_f(
    plan: &SarlFPlan,
    command: &str,
    observer: &mut dyn ExperimentObserver,
) -> Result<Outcome> {
    plan.validate()?;
    std::fs::create_dir_all(&plan.output).map_err(ExperimentError::io("creating", &plan.output))?;
    // 1. Trainings.
    for &h in &plan.humans {
        for method in Method::ALL {
            let dir = plan.train_dir(h, method);
            let config = plan.training_config(method);
            if trained(&dir, method) {
                check_same_settings(&dir, &config, &env_for(h)?)?;
                observer.event(&Event::TrainingReused {
                    method,
                    humans: h,
                    dir: &dir,
                });
                continue;
            }
            if !plan.methods.contains(&method) {
                continue;
            }
            if !observer.keep_going() {
                return Ok(Outcome::Stopped);
            }
            if train_into(&dir, config, h, method, observer)? == Trained::Stopped {
                return Ok(Outcome::Stopped);
            }
        }
    }
    let missing: Vec<(Method, u32)> = plan
        .humans
        .iter()
        .flat_map(|&h| Method::ALL.into_iter().map(move |m| (m, h)))
        .filter(|&(m, h)| !trained(&plan.train_dir(h, m), m))
        .collect();
    // 2. Evaluations: every trained model at every density (while some trainings are
    // missing, the models trained so far, so the cores are not idle at the end).
    let mut cells = Vec::new();
    for &h in &plan.humans {
        for method in Method::ALL {
            if !trained(&plan.train_dir(h, method), method) {
                continue;
            }
            for &t in &plan.humans {
                if !observer.keep_going() {
                    return Ok(Outcome::Stopped);
                }
                cells.push(MatrixCell {
                    train_humans: h,
                    method,
                    test_humans: t,
                    metrics: evaluate_model(plan, h, method, t, observer)?,
                });
            }
        }
    }
    if !missing.is_empty() {
        return Ok(Outcome::Incomplete {
            missing,
            evaluated: cells.len() / plan.humans.len(),
        });
    }
    // 3. Tables, plots, renders, report.
    write_results(&plan.output, &results_json(&cells))?;
    let markdown = report(plan, &cells, command)?;
    Ok(Outcome::Complete(Report::write(&plan.output, markdown)?))
}
