//! The flatness test of the report: whether each training's learning curve had flattened
//! by the end of its schedule ([`socnav_render::learning_trend`]: success and return over
//! the third against the last quarter of the RL episodes), with the last validations.

use crate::plan::{Method, SarlFPlan};
use crate::training_records::TrainRecords;
use std::fmt::Write as _;

/// Whether each training's curve had flattened by the end of the schedule
/// ([`socnav_render::learning_trend`]), with the last validations.
pub(crate) fn flattening(plan: &SarlFPlan, records: &TrainRecords, s: &mut String) {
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
        socnav_render::FLAT_SUCCESS_TOLERANCE
    );
    for &h in &plan.humans {
        for method in Method::ALL {
            // A missing record or a run too short to judge is a row saying so, never a
            // silently absent row (a reader would take the table as complete).
            let log = match records.get(h, method) {
                Ok(log) => log,
                Err(e) => {
                    let _ = writeln!(s, "| {h} | {method} | no record: {e} | | | | | | |");
                    continue;
                }
            };
            let Some(t) = socnav_render::trend(log) else {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Schedule;

    #[test]
    fn a_run_without_a_readable_training_record_gets_a_flatness_row_that_says_so() {
        let plan = SarlFPlan {
            humans: vec![5],
            schedule: Schedule {
                config: socnav_learn::TrainConfig::default(),
                name: "test".into(),
            },
            test_episodes: 1,
            order: None,
            methods: Method::ALL.to_vec(),
            output: std::env::temp_dir().join(format!("socnav-report-flat-{}", std::process::id())),
            seed: 0,
        };
        let mut s = String::new();
        flattening(&plan, &TrainRecords::load(&plan), &mut s);
        let _ = std::fs::remove_dir_all(&plan.output);
        assert!(s.contains("| 5 | sarl | no record: "), "{s}");
        assert!(s.contains("| 5 | sarl_f | no record: "), "{s}");
    }
}
