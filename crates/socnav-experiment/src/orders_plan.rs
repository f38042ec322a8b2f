//! The objective-order study's plan ([`OrdersPlan`]): the objectives whose every order is
//! trained, and the SARL vs SARL_f plan each order trains and tests as
//! ([`OrdersPlan::order_plan`]).

use crate::error::{ExperimentError, Result};
use crate::plan::{Method, SarlFPlan, Schedule, check_inputs};
use std::path::PathBuf;

/// The objective-order study: what to train and test, and where.
#[derive(Clone, Debug)]
pub struct OrdersPlan {
    /// The objectives whose permutations are trained.
    pub objectives: Vec<String>,
    /// Human count.
    pub humans: u32,
    /// The shared training schedule (as in [`SarlFPlan::schedule`]).
    pub schedule: Schedule,
    /// Test cases per evaluation.
    pub test_episodes: usize,
    /// Output directory.
    pub output: PathBuf,
    /// Seed of every training.
    pub seed: u64,
}

impl OrdersPlan {
    /// Checks the plan before any training starts: 1 to 4 known objectives, the test-case
    /// count and the human count.
    pub fn validate(&self) -> Result<()> {
        if self.objectives.is_empty() || self.objectives.len() > 4 {
            return Err(ExperimentError::ObjectiveCount {
                count: self.objectives.len(),
            });
        }
        socnav_mo::ObjectiveOrder::from_names(&self.objectives)?;
        check_inputs(self.test_episodes, &[self.humans])
    }

    /// Every order of the objectives, the input order first.
    pub fn orders(&self) -> Vec<Vec<String>> {
        permutations(&self.objectives)
    }

    /// The SARL vs SARL_f plan whose SARL_f training is `order`'s: `OUTPUT/A-B-C`, exactly
    /// what `experiment sarl-f --methods sarl_f --order A,B,C --output OUTPUT/A-B-C` runs.
    pub fn order_plan(&self, order: &[String]) -> SarlFPlan {
        SarlFPlan {
            humans: vec![self.humans],
            schedule: self.schedule.clone(),
            test_episodes: self.test_episodes,
            order: Some(order.to_vec()),
            methods: vec![Method::SarlF],
            output: self.output.join(order.join("-")),
            seed: self.seed,
        }
    }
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
    fn an_order_trains_where_sarl_f_with_that_order_would() {
        let plan = OrdersPlan {
            objectives: names(&["collision", "goal"]),
            humans: 2,
            schedule: Schedule::resolve(true, None, None, 10).unwrap(),
            test_episodes: 4,
            output: "out".into(),
            seed: 3,
        };
        plan.validate().unwrap();
        let sub = plan.order_plan(&names(&["goal", "collision"]));
        assert_eq!(
            sub.train_dir(2, Method::SarlF),
            std::path::Path::new("out/goal-collision/train/h2-sarl_f")
        );
        let config = sub.training_config(Method::SarlF);
        assert_eq!(
            (config.reward.order.join(","), config.seed),
            ("goal,collision".into(), 3)
        );
        for bad in [
            vec![],
            names(&["a", "b", "c", "d", "e"]),
            names(&["nonsense"]),
        ] {
            let plan = OrdersPlan {
                objectives: bad,
                ..plan.clone()
            };
            assert!(plan.validate().is_err());
        }
    }
}
