//! Every training's records read once for the report ([`TrainRecords`]: `train.csv` per
//! run) and the two tables made from the training side: the reward predictor's last fit
//! per density (`predictor.csv`) and the training cost (wall time, SARL_f against SARL).
//! A missing or unreadable record is a row saying so, never a silently absent row.

use crate::plan::{Method, SarlFPlan};
use socnav_records::names::run;
use socnav_render::TrainLog;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Every training's `train.csv`, read once for the flatness table, the cost table and the
/// learning curves; an unreadable record keeps its error for the rows that name it.
pub(crate) struct TrainRecords(BTreeMap<(u32, Method), Result<TrainLog, String>>);

impl TrainRecords {
    pub(crate) fn load(plan: &SarlFPlan) -> Self {
        let mut map = BTreeMap::new();
        for &h in &plan.humans {
            for method in Method::ALL {
                let csv = plan.train_dir(h, method).join(run::TRAIN_CSV);
                let log = socnav_render::read_train_log(&csv).map_err(|e| e.to_string());
                map.insert((h, method), log);
            }
        }
        Self(map)
    }

    pub(crate) fn get(&self, h: u32, method: Method) -> Result<&TrainLog, &str> {
        match self.0.get(&(h, method)) {
            Some(Ok(log)) => Ok(log),
            Some(Err(e)) => Err(e),
            None => Err("not loaded"),
        }
    }
}

/// The predictor's last fit per density (held-out accuracy, probe order) and what the
/// predictor cost in wall time against plain SARL on the same schedule.
pub(crate) fn predictor_and_cost(plan: &SarlFPlan, records: &TrainRecords, s: &mut String) {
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
        let csv = plan.train_dir(h, Method::SarlF).join(run::PREDICTOR_CSV);
        // A missing or unreadable record is a row saying so, never a silently absent row.
        let fits = match socnav_render::read_probes(&csv) {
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
    let wall = |h: u32, method: Method| records.get(h, method).ok().and_then(|l| l.wall_seconds);
    for &h in &plan.humans {
        let (a, b) = (wall(h, Method::Sarl), wall(h, Method::SarlF));
        let ratio = match (a, b) {
            (Some(a), Some(b)) => format!("{:.2}", b / a),
            _ => "-".to_string(),
        };
        let _ = writeln!(s, "| {h} | {} | {} | {ratio} |", minutes(a), minutes(b));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Schedule;

    pub(crate) fn plan(name: &str, humans: Vec<u32>) -> SarlFPlan {
        SarlFPlan {
            humans,
            schedule: Schedule {
                config: socnav_learn::TrainConfig::default(),
                name: "test".into(),
            },
            test_episodes: 1,
            order: None,
            methods: Method::ALL.to_vec(),
            output: std::env::temp_dir()
                .join(format!("socnav-report-{name}-{}", std::process::id())),
            seed: 0,
        }
    }

    #[test]
    fn a_density_without_a_readable_predictor_record_gets_a_row_that_says_so() {
        let plan = plan("probes", vec![5, 10]);
        // 5 humans: no predictor.csv at all; 10 humans: a header and no refit.
        let dir = plan.train_dir(10, Method::SarlF);
        std::fs::create_dir_all(&dir).unwrap();
        let header = "stage,episode,fit_steps,stored_steps,loss,state_accuracy,\
                      state_accuracy_balanced,segment_accuracy,probe_success,probe_other,\
                      probe_discomfort,probe_collision,shift,scale\n";
        std::fs::write(dir.join(run::PREDICTOR_CSV), header).unwrap();
        let mut s = String::new();
        predictor_and_cost(&plan, &TrainRecords::load(&plan), &mut s);
        std::fs::remove_dir_all(&plan.output).unwrap();
        assert!(s.contains("| 5 | no record: "), "{s}");
        assert!(s.contains("| 10 | no record: "), "{s}");
        assert!(s.contains("no fits recorded"), "{s}");
        // Neither density has a train.csv: the cost table says so rather than omitting them.
        assert!(s.contains("| 5 | no record | no record | - |"), "{s}");
        assert!(s.contains("| 10 | no record | no record | - |"), "{s}");
    }
}
