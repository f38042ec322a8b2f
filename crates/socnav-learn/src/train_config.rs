//! The training configuration: CrowdNav's `train.config` schedule, typed, read from TOML and
//! validated once. `TrainConfig::default()` is CrowdNav's schedule; the `quick` preset is a
//! few-minute run for smoke tests.

use crate::network::NetKind;
use crate::reward_config::RewardConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub use crate::train_config_error::TrainConfigError;

/// What a front end may change of a loaded [`TrainConfig`] (the `socnav train` flags, a
/// Python keyword, a Ray trial's parameters); `None` keeps the file's value. With the
/// `clap` feature, the flags of `socnav train` (the docs are their help).
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct TrainOverrides {
    /// Value network to train (overrides `policy` in the train config).
    #[cfg_attr(feature = "clap", arg(long, value_parser = socnav_sim::named_parser::<NetKind>()))]
    pub policy: Option<NetKind>,
    /// Seed of initialisation and batch sampling (overrides the train config).
    #[cfg_attr(feature = "clap", arg(long))]
    pub seed: Option<u64>,
    /// Training reward (overrides `[reward] source`): CrowdNav's scalar, a weighted sum of
    /// the reward vector (--weights), or the learned predictor fitted to --order
    /// (`--policy sarl --reward predictor` trains SARL_f).
    #[cfg_attr(feature = "clap", arg(long, value_parser = socnav_sim::named_parser::<crate::reward_config::RewardKind>()))]
    pub reward: Option<crate::reward_config::RewardKind>,
    /// Objective order for the predictor, highest priority first, e.g.
    /// `collision,discomfort,goal` (overrides `[reward] order`; clears its tolerances).
    #[cfg_attr(feature = "clap", arg(long, value_name = "LIST"))]
    pub order: Option<String>,
    /// Weights for `--reward weighted`, e.g. `collision=1,discomfort=2,goal=1`.
    #[cfg_attr(feature = "clap", arg(long, value_name = "TERMS"))]
    pub weights: Option<String>,
}

impl TrainOverrides {
    /// Applies the overrides and validates the result. `--weights` and `--order` configure
    /// their own reward source only: given with another, they would change nothing, so that
    /// is refused (naming the source the run trains on).
    pub fn apply(&self, config: &mut TrainConfig) -> Result<(), TrainConfigError> {
        use crate::reward_config::RewardKind;
        if let Some(p) = self.policy {
            config.policy = p;
        }
        if let Some(s) = self.seed {
            config.seed = s;
        }
        if let Some(r) = self.reward {
            config.reward.source = r;
        }
        if let Some(order) = &self.order {
            config.reward.order = order
                .split(',')
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect();
            config.reward.tolerances.clear();
        }
        if let Some(w) = &self.weights {
            config.reward.weights = w.clone();
        }
        let source = config.reward.source;
        let unused = |field: &'static str, needs: RewardKind| TrainConfigError::UnusedOverride {
            field,
            trains_on: source.name(),
            needs: needs.name(),
        };
        if self.weights.is_some() && source != RewardKind::Weighted {
            return Err(unused("reward.weights", RewardKind::Weighted));
        }
        if self.order.is_some() && source != RewardKind::Predictor {
            return Err(unused("reward.order", RewardKind::Predictor));
        }
        config.validate()
    }
}

/// The whole training configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Value network. Default: sarl.
    pub policy: NetKind,
    /// Seed of weight initialisation and batch sampling. Default 0.
    pub seed: u64,
    /// Discount factor per second of travel at v_pref (CrowdNav: 0.9).
    pub gamma: f64,
    /// Samples per batch (CrowdNav: 100).
    pub batch_size: usize,
    /// SGD momentum (CrowdNav: 0.9).
    pub momentum: f64,
    /// Replay memory capacity (CrowdNav: 100,000).
    pub capacity: usize,
    /// Each batch's gradient is computed in this many equal parts on their own threads
    /// and summed in a fixed order: the result depends on this number, not on the cores.
    /// Default 2 (the machine's two cores).
    pub batch_parts: usize,
    /// Imitation learning from the ORCA demonstrator.
    pub imitation: ImitationConfig,
    /// TD reinforcement learning.
    pub rl: RlConfig,
    /// Test cases evaluated after training (CrowdNav: all 500; 0 skips the test).
    pub test_episodes: usize,
    /// The training reward (CrowdNav's by default).
    pub reward: RewardConfig,
}

/// `[imitation]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImitationConfig {
    /// Demonstration episodes (CrowdNav: 3000); only successes and collisions are stored.
    pub episodes: usize,
    /// Epochs over the memory (CrowdNav: 50).
    pub epochs: usize,
    /// Learning rate (CrowdNav: 0.01).
    pub learning_rate: f64,
    /// Demonstrator safety space when the robot is invisible (CrowdNav: 0.15; 0 when visible).
    pub safety_space: f64,
    /// Checkpoint every this many imitation epochs (and always once the demonstrations are
    /// stored), so a run killed in imitation learning loses at most this many epochs.
    /// CrowdNav keeps nothing until imitation ends; default 5 (at 20 humans a checkpoint
    /// holds a replay memory of about 100 MB, an epoch takes tens of seconds).
    pub checkpoint_interval: usize,
}

/// `[rl]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RlConfig {
    /// Training episodes (CrowdNav: 10,000).
    pub episodes: usize,
    /// Learning rate (CrowdNav: 0.001).
    pub learning_rate: f64,
    /// Batches after each exploration round (CrowdNav: 100).
    pub batches_per_episode: usize,
    /// Exploration episodes per round (CrowdNav: 1).
    pub sample_episodes: usize,
    /// Epsilon at episode 0 (CrowdNav: 0.5).
    pub epsilon_start: f64,
    /// Epsilon after the decay (CrowdNav: 0.1).
    pub epsilon_end: f64,
    /// Episodes of linear decay (CrowdNav: 4000).
    pub epsilon_decay: usize,
    /// Target network copied every this many episodes (CrowdNav: 50).
    pub target_update_interval: usize,
    /// Validation on the val cases every this many episodes, from episode 0 (CrowdNav: 1000).
    pub evaluation_interval: usize,
    /// Checkpoint every this many episodes (CrowdNav: 1000).
    pub checkpoint_interval: usize,
    /// Also store the episodes that time out, every step's target bootstrapped from the
    /// next state (the last one from the state the time limit cut at). CrowdNav stores
    /// only successes and collisions (default false), which is harmless when standing
    /// still costs nothing, as with its reward; under a reward that charges every
    /// uneventful step (SARL_f's anchored map) it hides the cost of waiting from the
    /// value network, which then sees waiting only in episodes that later succeed.
    pub store_timeouts: bool,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            policy: NetKind::Sarl,
            seed: 0,
            gamma: 0.9,
            batch_size: 100,
            momentum: 0.9,
            capacity: 100_000,
            batch_parts: 2,
            imitation: ImitationConfig::default(),
            rl: RlConfig::default(),
            test_episodes: 500,
            reward: RewardConfig::default(),
        }
    }
}

impl Default for ImitationConfig {
    fn default() -> Self {
        Self {
            episodes: 3000,
            epochs: 50,
            learning_rate: 0.01,
            safety_space: 0.15,
            checkpoint_interval: 5,
        }
    }
}

impl Default for RlConfig {
    fn default() -> Self {
        Self {
            episodes: 10_000,
            learning_rate: 0.001,
            batches_per_episode: 100,
            sample_episodes: 1,
            epsilon_start: 0.5,
            epsilon_end: 0.1,
            epsilon_decay: 4000,
            target_update_interval: 50,
            evaluation_interval: 1000,
            checkpoint_interval: 1000,
            store_timeouts: false,
        }
    }
}

fn check(
    ok: bool,
    field: &str,
    value: impl std::fmt::Display,
    allowed: &str,
) -> Result<(), TrainConfigError> {
    if ok {
        Ok(())
    } else {
        Err(TrainConfigError::OutOfRange {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        })
    }
}

impl TrainConfig {
    /// A run of a few minutes on two cores: 300 demonstrations and 100 epochs (imitation
    /// needs tens of thousands of SGD steps before the value ranks states usefully), 500
    /// RL episodes with 50 batches each, validation every 100 episodes, 200 test cases.
    pub fn quick() -> Self {
        Self {
            imitation: ImitationConfig {
                episodes: 300,
                epochs: 100,
                ..Default::default()
            },
            rl: RlConfig {
                episodes: 500,
                batches_per_episode: 50,
                epsilon_decay: 200,
                target_update_interval: 25,
                evaluation_interval: 100,
                checkpoint_interval: 100,
                ..Default::default()
            },
            test_episodes: 200,
            ..Default::default()
        }
    }

    /// Parses and validates TOML.
    pub fn from_toml_str(text: &str) -> Result<Self, TrainConfigError> {
        let c: TrainConfig = toml::from_str(text)
            .map_err(|e| TrainConfigError::Parse(socnav_sim::shorten_message(&e.to_string())))?;
        c.validate()?;
        Ok(c)
    }

    /// Top-level keys only a training config has (`configs/train/*.toml`); a file with
    /// none of them is an environment config (`configs/*.toml`).
    pub const OWN_KEYS: [&'static str; 6] = [
        "policy",
        "imitation",
        "rl",
        "batch_size",
        "batch_parts",
        "gamma",
    ];

    /// Whether `path` reads as a training config rather than an environment config: a
    /// TOML table with one of [`TrainConfig::OWN_KEYS`] (a file that cannot be read or
    /// parsed does not).
    pub fn is_train_config_file(path: &Path) -> bool {
        socnav_sim::read_config_text(path)
            .ok()
            .and_then(|t| t.parse::<toml::Table>().ok())
            .is_some_and(|t| Self::OWN_KEYS.iter().any(|k| t.contains_key(*k)))
    }

    /// Reads, parses and validates a file.
    pub fn load(path: &Path) -> Result<Self, TrainConfigError> {
        let text = socnav_sim::read_config_text(path).map_err(|e| match e {
            socnav_sim::ConfigError::TooLarge { path, bytes } => {
                TrainConfigError::TooLarge { path, bytes }
            }
            socnav_sim::ConfigError::Io { path, source } => TrainConfigError::Io { path, source },
            other => TrainConfigError::Parse(other.to_string()),
        })?;
        Self::from_toml_str(&text).map_err(|inner| TrainConfigError::InFile {
            path: path.display().to_string(),
            inner: Box::new(inner),
        })
    }

    /// The TOML text of this configuration.
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# unserialisable: {e}\n"))
    }

    /// The exploration rate of RL episode `episode`.
    pub fn epsilon(&self, episode: usize) -> f64 {
        let r = &self.rl;
        if episode < r.epsilon_decay {
            r.epsilon_start
                + (r.epsilon_end - r.epsilon_start) / r.epsilon_decay as f64 * episode as f64
        } else {
            r.epsilon_end
        }
    }

    /// Checks every value; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), TrainConfigError> {
        check(
            self.gamma > 0.0 && self.gamma <= 1.0,
            "gamma",
            self.gamma,
            "(0, 1]",
        )?;
        check(
            (1..=100_000).contains(&self.batch_size),
            "batch_size",
            self.batch_size,
            "1..=100000",
        )?;
        check(
            (0.0..1.0).contains(&self.momentum),
            "momentum",
            self.momentum,
            "[0, 1)",
        )?;
        check(
            self.capacity >= 1 && self.capacity <= 10_000_000,
            "capacity",
            self.capacity,
            "1..=10000000",
        )?;
        check(
            (1..=16).contains(&self.batch_parts),
            "batch_parts",
            self.batch_parts,
            "1..=16",
        )?;
        check(
            self.batch_parts <= self.batch_size,
            "batch_parts",
            self.batch_parts,
            "at most batch_size",
        )?;
        let i = &self.imitation;
        check(
            i.learning_rate.is_finite() && i.learning_rate > 0.0 && i.learning_rate <= 1.0,
            "imitation.learning_rate",
            i.learning_rate,
            "a number in (0, 1] (CrowdNav: 0.01)",
        )?;
        check(
            i.safety_space.is_finite() && (0.0..=10.0).contains(&i.safety_space),
            "imitation.safety_space",
            i.safety_space,
            "a number in [0, 10] m",
        )?;
        check(
            i.checkpoint_interval >= 1,
            "imitation.checkpoint_interval",
            i.checkpoint_interval,
            ">= 1",
        )?;
        check(
            i.episodes == 0 || i.epochs >= 1,
            "imitation.epochs",
            i.epochs,
            ">= 1 when imitation.episodes > 0",
        )?;
        let r = &self.rl;
        check(
            r.learning_rate.is_finite() && r.learning_rate > 0.0 && r.learning_rate <= 1.0,
            "rl.learning_rate",
            r.learning_rate,
            "a number in (0, 1] (CrowdNav: 0.001)",
        )?;
        check(
            (0.0..=1.0).contains(&r.epsilon_start),
            "rl.epsilon_start",
            r.epsilon_start,
            "[0, 1]",
        )?;
        check(
            (0.0..=1.0).contains(&r.epsilon_end),
            "rl.epsilon_end",
            r.epsilon_end,
            "[0, 1]",
        )?;
        check(
            r.epsilon_decay >= 1,
            "rl.epsilon_decay",
            r.epsilon_decay,
            ">= 1",
        )?;
        check(
            r.sample_episodes >= 1,
            "rl.sample_episodes",
            r.sample_episodes,
            ">= 1",
        )?;
        check(
            r.target_update_interval >= 1,
            "rl.target_update_interval",
            r.target_update_interval,
            ">= 1",
        )?;
        check(
            r.evaluation_interval >= 1,
            "rl.evaluation_interval",
            r.evaluation_interval,
            ">= 1",
        )?;
        check(
            r.checkpoint_interval >= 1,
            "rl.checkpoint_interval",
            r.checkpoint_interval,
            ">= 1",
        )?;
        self.reward.validate()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_crowdnavs_schedule() {
        let c = TrainConfig::default();
        c.validate().unwrap();
        assert_eq!(
            (
                c.imitation.episodes,
                c.rl.episodes,
                c.rl.batches_per_episode
            ),
            (3000, 10_000, 100)
        );
        assert_eq!(c.epsilon(0), 0.5);
        assert!((c.epsilon(2000) - 0.3).abs() < 1e-12);
        assert_eq!(c.epsilon(5000), 0.1);
        assert_eq!(TrainConfig::from_toml_str(&c.to_toml_string()).unwrap(), c);
        TrainConfig::quick().validate().unwrap();
    }

    #[test]
    fn bad_values_name_their_field() {
        for (text, field) in [
            ("gamma = 1.5", "gamma"),
            ("[rl]\nlearning_rate = -1.0", "rl.learning_rate"),
            ("[imitation]\nsafety_space = -0.1", "imitation.safety_space"),
            ("batch_parts = 0", "batch_parts"),
            ("[rl]\nepsilon_end = 2.0", "rl.epsilon_end"),
            ("polcy = \"sarl\"", "polcy"),
            ("policy = \"dqn\"", "policy"),
        ] {
            let err = TrainConfig::from_toml_str(text).unwrap_err().to_string();
            assert!(err.contains(field), "{text}: {err}");
        }
    }

    #[test]
    fn training_configs_are_told_from_environment_configs_by_their_keys() {
        let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        for train in [
            "train/quick.toml",
            "train/crowdnav.toml",
            "train/sarl-f.toml",
        ] {
            assert!(
                TrainConfig::is_train_config_file(&configs.join(train)),
                "{train}"
            );
        }
        for env in ["crowdnav.toml", "unicycle.toml", "train/missing.toml"] {
            assert!(
                !TrainConfig::is_train_config_file(&configs.join(env)),
                "{env}"
            );
        }
    }
}
