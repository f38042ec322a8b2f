//! What an experiment is asked to do: the [`Method`]s compared, the shared training
//! [`Schedule`], the [`SarlFPlan`] of SARL vs SARL_f with its checks, and the directory
//! layout every stage reads and writes (`train/hN-METHOD`, `eval/METHOD-trainN-testM`).

use crate::error::{ExperimentError, Result};
use socnav_learn::RewardKind;
use socnav_learn::{NetKind, TrainConfig};
use socnav_sim::EnvConfig;
use std::path::{Path, PathBuf};

/// A compared method: SARL on CrowdNav's reward, or SARL_f on the reward predictor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Method {
    /// SARL trained on CrowdNav's reward.
    Sarl,
    /// SARL trained on the priority-based reward predictor (SARL_f).
    SarlF,
}

impl Method {
    /// Both, in report order.
    pub const ALL: [Method; 2] = [Method::Sarl, Method::SarlF];

    /// `sarl` or `sarl_f`, as in directory names, `results.json` and `--methods`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Sarl => "sarl",
            Method::SarlF => "sarl_f",
        }
    }

    /// The reward source it trains on.
    pub fn reward(self) -> RewardKind {
        match self {
            Method::Sarl => RewardKind::Crowdnav,
            Method::SarlF => RewardKind::Predictor,
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Method {
    type Err = ExperimentError;
    fn from_str(s: &str) -> Result<Self> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| ExperimentError::UnknownMethod { name: s.into() })
    }
}

/// RL episodes per training of SARL vs SARL_f when no schedule file or count is given: the
/// slides' 20,000.
pub const SARL_F_DEFAULT_EPISODES: usize = 20_000;

/// RL episodes per training of the objective-order study by default (10,000: its six
/// orders cost three times the SARL vs SARL_f trainings at one density).
pub const ORDERS_DEFAULT_EPISODES: usize = 10_000;

/// The training schedule both methods (or all orders) share, with where it came from.
#[derive(Clone, Debug)]
pub struct Schedule {
    /// RL episodes, imitation, predictor settings, `batch_parts`; policy, seed and reward
    /// source are set per training.
    pub config: TrainConfig,
    /// For the report: "CrowdNav's", "quick preset", or the file in backquotes.
    pub name: String,
}

impl Schedule {
    /// `file` (`--config`), the quick preset, or CrowdNav's with `default_episodes` RL
    /// episodes; `episodes` overrides the RL length, which must not be 0.
    pub fn resolve(
        quick: bool,
        file: Option<&Path>,
        episodes: Option<usize>,
        default_episodes: usize,
    ) -> Result<Self> {
        let (mut config, name) = match file {
            Some(path) => (
                TrainConfig::load(path).map_err(|source| ExperimentError::BaseConfig {
                    path: path.to_path_buf(),
                    source,
                })?,
                format!("`{}`", path.display()),
            ),
            None if quick => (TrainConfig::quick(), "quick preset".to_string()),
            None => {
                let mut c = TrainConfig::default();
                c.rl.episodes = default_episodes;
                (c, "CrowdNav's".to_string())
            }
        };
        if let Some(n) = episodes {
            config.rl.episodes = n;
        }
        if config.rl.episodes == 0 {
            return Err(ExperimentError::NoRlEpisodes { schedule: name });
        }
        config
            .validate()
            .map_err(|source| ExperimentError::Schedule { source })?;
        Ok(Self { config, name })
    }

    /// One line naming everything that sets a training's length and exploration.
    pub fn summary(&self) -> String {
        let c = &self.config;
        format!(
            "{} imitation demonstrations x {} epochs, {} RL episodes x {} batches of {}, \
             epsilon {} -> {} over {} episodes, target update every {} episodes, \
             gradient in {} part(s); SARL_f: predictor warm-up {} steps, refit every {} episodes",
            c.imitation.episodes,
            c.imitation.epochs,
            c.rl.episodes,
            c.rl.batches_per_episode,
            c.batch_size,
            c.rl.epsilon_start,
            c.rl.epsilon_end,
            c.rl.epsilon_decay,
            c.rl.target_update_interval,
            c.batch_parts,
            c.reward.predictor.warmup_steps,
            c.reward.predictor.refit_interval,
        )
    }
}

/// The objectives of a comma-separated order, trimmed (`"goal, collision"`).
pub fn parse_order(text: &str) -> Vec<String> {
    text.split(',').map(|s| s.trim().to_string()).collect()
}

/// SARL vs SARL_f (`spec/sarl-f.md` 6): what to train, test and where.
#[derive(Clone, Debug)]
pub struct SarlFPlan {
    /// Human counts, each trained and tested.
    pub humans: Vec<u32>,
    /// The shared schedule.
    pub schedule: Schedule,
    /// Test cases per evaluation.
    pub test_episodes: usize,
    /// Objective order of SARL_f, highest priority first (the schedule's when `None`).
    pub order: Option<Vec<String>>,
    /// Methods to train in this call; the evaluations and the report run once both are
    /// trained at every density.
    pub methods: Vec<Method>,
    /// Output directory.
    pub output: PathBuf,
    /// Seed of every training.
    pub seed: u64,
}

impl SarlFPlan {
    /// Checks the plan before any training starts, so a bad value fails in a second rather
    /// than after hours of training.
    pub fn validate(&self) -> Result<()> {
        if self.humans.is_empty() {
            return Err(ExperimentError::NoHumans);
        }
        check_inputs(self.test_episodes, &self.humans)
    }

    /// The config of one training: the shared schedule with SARL as the network, the
    /// plan's seed, the method's reward source and the plan's order; no final test (the
    /// experiment evaluates every model itself).
    pub fn training_config(&self, method: Method) -> TrainConfig {
        let mut config = self.schedule.config.clone();
        config.policy = NetKind::Sarl;
        config.seed = self.seed;
        config.test_episodes = 0;
        config.reward.source = method.reward();
        if let Some(order) = &self.order {
            config.reward.order = order.clone();
        }
        config
    }

    /// `OUTPUT/train/hN-METHOD`.
    pub fn train_dir(&self, humans: u32, method: Method) -> PathBuf {
        self.output
            .join("train")
            .join(format!("h{humans}-{}", method.name()))
    }

    /// `OUTPUT/eval/METHOD-trainN-testM`.
    pub fn eval_dir(&self, train: u32, method: Method, test: u32) -> PathBuf {
        self.output
            .join("eval")
            .join(format!("{}-train{train}-test{test}", method.name()))
    }
}

/// CrowdNav's environment with `humans` humans, checked.
pub(crate) fn env_for(humans: u32) -> Result<EnvConfig> {
    let mut env = EnvConfig::default();
    env.sim.human_num = humans;
    env.validate()
        .map_err(|source| ExperimentError::Humans { humans, source })?;
    Ok(env)
}

/// Checks the test-case count (1 to CrowdNav's test cases; 0 would give a table of zeros)
/// and every human count.
pub(crate) fn check_inputs(test_episodes: usize, humans: &[u32]) -> Result<()> {
    let cases = EnvConfig::default().env.test_size as usize;
    if test_episodes == 0 || test_episodes > cases {
        return Err(ExperimentError::TestEpisodes {
            test_episodes,
            cases,
        });
    }
    for &h in humans {
        env_for(h)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_inputs_are_checked_against_the_test_cases_and_the_human_range() {
        assert!(check_inputs(500, &[5, 10, 15, 20]).is_ok());
        assert!(check_inputs(1, &[0]).is_ok());
        for n in [0, 501] {
            let e = check_inputs(n, &[5]).unwrap_err().to_string();
            assert!(e.contains("--test-episodes must be in 1..=500"), "{e}");
        }
        let e = check_inputs(100, &[5, 5000]).unwrap_err().full_message();
        assert!(
            e.contains("--humans 5000") && e.contains("sim.human_num"),
            "{e}"
        );
    }

    #[test]
    fn methods_parse_from_their_names_only() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>().unwrap(), m);
        }
        assert!("sarl-f".parse::<Method>().is_err());
    }

    #[test]
    fn a_schedule_needs_an_rl_episode_and_takes_the_override() {
        let s = Schedule::resolve(false, None, None, 20_000).unwrap();
        assert_eq!(
            (s.config.rl.episodes, s.name.as_str()),
            (20_000, "CrowdNav's")
        );
        let s = Schedule::resolve(true, None, Some(7), 20_000).unwrap();
        assert_eq!((s.config.rl.episodes, s.name.as_str()), (7, "quick preset"));
        let e = Schedule::resolve(true, None, Some(0), 20_000).unwrap_err();
        assert!(e.to_string().contains("needs at least 1 RL episode"), "{e}");
        assert!(s.summary().contains("7 RL episodes"), "{}", s.summary());
        assert_eq!(parse_order("goal, collision"), ["goal", "collision"]);
    }
}
