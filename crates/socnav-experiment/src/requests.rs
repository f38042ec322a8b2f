//! A front end's raw inputs of the two crowd experiments ([`SarlFRequest`],
//! [`OrdersRequest`]: the schedule still as a file, the quick flag and an RL length), made
//! plans by [`SarlFRequest::plan`] / [`OrdersRequest::plan`]. With the `clap` feature, the
//! flags of `socnav experiment sarl-f` and `socnav experiment orders` (the docs are their
//! help).

use crate::error::Result;
use crate::orders_plan::OrdersPlan;
use crate::plan::{
    ORDERS_DEFAULT_EPISODES, SARL_F_DEFAULT_EPISODES, SarlFPlan, Schedule, parse_order,
};
use std::path::PathBuf;

/// `socnav experiment sarl-f`: SARL vs SARL_f per human count.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct SarlFRequest {
    /// Human counts to train and test at, comma-separated.
    #[cfg_attr(
        feature = "clap",
        arg(long, value_delimiter = ',', default_value = "5,10,15,20")
    )]
    pub humans: Vec<u32>,
    /// RL episodes per training (default: the slides' 20,000; with --quick, 500; with
    /// --config, the file's).
    #[cfg_attr(feature = "clap", arg(long))]
    pub episodes: Option<usize>,
    /// Start from the few-minute schedule (CI, smoke runs).
    #[cfg_attr(feature = "clap", arg(long, conflicts_with = "config"))]
    pub quick: bool,
    /// Start from this training config (imitation, RL schedule, [reward.predictor],
    /// batch_parts); policy, seed and reward source are set per training.
    #[cfg_attr(feature = "clap", arg(long, value_name = "FILE"))]
    pub config: Option<PathBuf>,
    /// CrowdNav test cases per evaluation (>= 500 separates the methods; 100 gives
    /// +/- 0.06 on a success rate near 0.9).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 500))]
    pub test_episodes: usize,
    /// SARL_f's objective order, highest priority first.
    #[cfg_attr(feature = "clap", arg(long, value_name = "LIST"))]
    pub order: Option<String>,
    /// Methods to train in this call (e.g. `--methods sarl` trains the baselines first;
    /// the evaluations and the report run once both are trained at every density).
    #[cfg_attr(feature = "clap", arg(long, value_delimiter = ',', default_value = "sarl,sarl_f",
        value_parser = ["sarl", "sarl_f"]))]
    pub methods: Vec<String>,
    /// Seed of every training.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 0))]
    pub seed: u64,
    /// Output directory (train/, eval/, plots/, renders/, results.json, report.md).
    #[cfg_attr(feature = "clap", arg(long, value_name = "DIR"))]
    pub output: PathBuf,
}

impl SarlFRequest {
    /// The plan: the schedule resolved ([`Schedule::resolve`], default
    /// [`SARL_F_DEFAULT_EPISODES`]), the order split, the methods parsed (not yet
    /// validated: the run does that).
    pub fn plan(self) -> Result<SarlFPlan> {
        let schedule = Schedule::resolve(
            self.quick,
            self.config.as_deref(),
            self.episodes,
            SARL_F_DEFAULT_EPISODES,
        )?;
        Ok(SarlFPlan {
            humans: self.humans,
            schedule,
            test_episodes: self.test_episodes,
            order: self.order.as_deref().map(parse_order),
            methods: self
                .methods
                .iter()
                .map(|m| m.parse())
                .collect::<Result<_>>()?,
            output: self.output,
            seed: self.seed,
        })
    }
}

/// `socnav experiment orders`: SARL_f trained with every permutation of the objectives.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct OrdersRequest {
    /// Objectives to permute (1 to 4; 3 give 6 trainings, 4 give 24), comma-separated.
    #[cfg_attr(
        feature = "clap",
        arg(
            long,
            value_delimiter = ',',
            default_value = "collision,discomfort,goal"
        )
    )]
    pub objectives: Vec<String>,
    /// Human count.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 5))]
    pub humans: u32,
    /// RL episodes per training (default 10,000; with --quick, 500; with --config, the
    /// file's).
    #[cfg_attr(feature = "clap", arg(long))]
    pub episodes: Option<usize>,
    /// Start from the few-minute schedule.
    #[cfg_attr(feature = "clap", arg(long, conflicts_with = "config"))]
    pub quick: bool,
    /// Start from this training config (see `experiment sarl-f --config`).
    #[cfg_attr(feature = "clap", arg(long, value_name = "FILE"))]
    pub config: Option<PathBuf>,
    /// CrowdNav test cases per evaluation.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 500))]
    pub test_episodes: usize,
    /// Seed of every training.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 0))]
    pub seed: u64,
    /// Output directory (one sub-directory per order, results.json, report.md).
    #[cfg_attr(feature = "clap", arg(long, value_name = "DIR"))]
    pub output: PathBuf,
}

impl OrdersRequest {
    /// The plan, the schedule resolved ([`Schedule::resolve`], default
    /// [`ORDERS_DEFAULT_EPISODES`]).
    pub fn plan(self) -> Result<OrdersPlan> {
        let schedule = Schedule::resolve(
            self.quick,
            self.config.as_deref(),
            self.episodes,
            ORDERS_DEFAULT_EPISODES,
        )?;
        Ok(OrdersPlan {
            objectives: self.objectives,
            humans: self.humans,
            schedule,
            test_episodes: self.test_episodes,
            output: self.output,
            seed: self.seed,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::Method;

    #[test]
    fn a_request_becomes_its_plan() {
        let r = SarlFRequest {
            humans: vec![5, 10],
            episodes: Some(7),
            quick: true,
            config: None,
            test_episodes: 20,
            order: Some("collision, goal".into()),
            methods: vec!["sarl_f".into()],
            seed: 3,
            output: "out".into(),
        };
        let p = r.clone().plan().unwrap();
        assert_eq!(p.schedule.config.rl.episodes, 7);
        assert_eq!(p.order, Some(vec!["collision".into(), "goal".into()]));
        assert_eq!(p.methods, [Method::SarlF]);
        assert_eq!((p.humans, p.test_episodes, p.seed), (vec![5, 10], 20, 3));
        let bad = SarlFRequest {
            methods: vec!["dqn".into()],
            ..r
        };
        assert!(bad.plan().is_err());
        let o = OrdersRequest {
            objectives: vec!["goal".into()],
            humans: 5,
            episodes: None,
            quick: true,
            config: None,
            test_episodes: 10,
            seed: 0,
            output: "o".into(),
        }
        .plan()
        .unwrap();
        assert_eq!(o.schedule.config.rl.episodes, 500);
    }
}
