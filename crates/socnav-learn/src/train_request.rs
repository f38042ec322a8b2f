//! What a front end gives to start a training run besides its directory
//! ([`NewRunSettings`]: a config file or the quick schedule, [`TrainOverrides`], the
//! environment it chose, whether to clear the directory), turned into the run's
//! [`TrainConfig`] by [`NewRunSettings::train_config`]; and the resume rule, one for every
//! front end: a resumed run trains on its own `config.toml` and `env.toml`, so a new run's
//! setting given with a resume is refused ([`NewRunSettings::check_resume`]) rather than
//! silently dropped (only `extend_to` changes a resumed run).

use crate::train_config::{TrainConfig, TrainConfigError, TrainOverrides};
use std::path::PathBuf;

/// A new run's setting, which a resumed run does not take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewRunSetting {
    /// A training config file.
    Config,
    /// The quick schedule.
    Quick,
    /// [`TrainOverrides::policy`].
    Policy,
    /// [`TrainOverrides::seed`].
    Seed,
    /// [`TrainOverrides::reward`].
    Reward,
    /// [`TrainOverrides::order`].
    Order,
    /// [`TrainOverrides::weights`].
    Weights,
    /// An environment config file.
    EnvConfig,
    /// An environment override, by the front end's name of it (`humans`, `scenario`, ...).
    Env(&'static str),
    /// Clearing the run directory.
    Force,
}

impl NewRunSetting {
    /// The setting's name in snake_case (`config`, `env_config`, an override's own name):
    /// a Python keyword, or a flag once dashed (`--env-config`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Config => "config",
            Self::Quick => "quick",
            Self::Policy => "policy",
            Self::Seed => "seed",
            Self::Reward => "reward",
            Self::Order => "order",
            Self::Weights => "weights",
            Self::EnvConfig => "env_config",
            Self::Env(name) => name,
            Self::Force => "force",
        }
    }
}

/// New-run settings given with a resume ([`NewRunSettings::check_resume`]).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "a resumed run goes on with its own config.toml and env.toml, so {} would be ignored",
    names(ignored)
)]
pub struct ResumeConflict {
    /// The settings given, in the order of [`NewRunSettings::given`].
    pub ignored: Vec<NewRunSetting>,
}

fn names(settings: &[NewRunSetting]) -> String {
    let names: Vec<&str> = settings.iter().map(|s| s.name()).collect();
    names.join(", ")
}

/// Why a new run's settings give no training config.
#[derive(Debug, thiserror::Error)]
pub enum NewRunError {
    /// Both a config file and the quick schedule.
    #[error("give either a config file or the quick schedule, not both")]
    ConfigAndQuick,
    /// The config file could not be loaded.
    #[error("loading the training config")]
    Load(#[source] TrainConfigError),
    /// The overrides were refused ([`TrainOverrides::apply`]).
    #[error(transparent)]
    Overrides(TrainConfigError),
}

/// A new training run's settings as a front end was given them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NewRunSettings {
    /// A training config file (None: CrowdNav's schedule, or the quick one).
    pub config: Option<PathBuf>,
    /// The few-minute schedule ([`TrainConfig::quick`]) instead of CrowdNav's.
    pub quick: bool,
    /// Values over the config.
    pub overrides: TrainOverrides,
    /// An environment config file was given.
    pub env_config: bool,
    /// The environment overrides given, by the front end's names of them.
    pub env_overrides: Vec<&'static str>,
    /// Clear a non-empty run directory.
    pub force: bool,
}

impl NewRunSettings {
    /// The settings given, in this order: config, quick, policy, seed, reward, order,
    /// weights, environment config, environment overrides (as listed), force.
    pub fn given(&self) -> Vec<NewRunSetting> {
        let o = &self.overrides;
        let fixed = [
            (NewRunSetting::Config, self.config.is_some()),
            (NewRunSetting::Quick, self.quick),
            (NewRunSetting::Policy, o.policy.is_some()),
            (NewRunSetting::Seed, o.seed.is_some()),
            (NewRunSetting::Reward, o.reward.is_some()),
            (NewRunSetting::Order, o.order.is_some()),
            (NewRunSetting::Weights, o.weights.is_some()),
            (NewRunSetting::EnvConfig, self.env_config),
        ];
        let env = self
            .env_overrides
            .iter()
            .map(|n| (NewRunSetting::Env(n), true));
        fixed
            .into_iter()
            .chain(env)
            .chain([(NewRunSetting::Force, self.force)])
            .filter_map(|(s, given)| given.then_some(s))
            .collect()
    }

    /// The resume rule: with a resume none of these settings may be given (the run goes
    /// on with its own configs); the error lists those that were.
    pub fn check_resume(&self) -> Result<(), ResumeConflict> {
        let ignored = self.given();
        if ignored.is_empty() {
            Ok(())
        } else {
            Err(ResumeConflict { ignored })
        }
    }

    /// The new run's training config: the file, the quick schedule or CrowdNav's, with the
    /// overrides applied and the result validated.
    pub fn train_config(&self) -> Result<TrainConfig, NewRunError> {
        let mut config = match (&self.config, self.quick) {
            (Some(_), true) => return Err(NewRunError::ConfigAndQuick),
            (Some(path), false) => TrainConfig::load(path).map_err(NewRunError::Load)?,
            (None, true) => TrainConfig::quick(),
            (None, false) => TrainConfig::default(),
        };
        self.overrides
            .apply(&mut config)
            .map_err(NewRunError::Overrides)?;
        Ok(config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::NetKind;
    use crate::reward_config::RewardKind;

    #[test]
    fn nothing_given_resumes_and_every_setting_given_is_listed_in_order() {
        let none = NewRunSettings::default();
        assert_eq!(none.check_resume(), Ok(()));
        let some = NewRunSettings {
            force: true,
            env_overrides: vec!["humans", "visible_robot"],
            overrides: TrainOverrides {
                seed: Some(3),
                policy: Some(NetKind::Cadrl),
                ..TrainOverrides::default()
            },
            quick: true,
            ..NewRunSettings::default()
        };
        let e = some.check_resume().unwrap_err();
        use NewRunSetting::*;
        assert_eq!(
            e.ignored,
            [
                Quick,
                Policy,
                Seed,
                Env("humans"),
                Env("visible_robot"),
                Force
            ]
        );
        assert_eq!(
            e.to_string(),
            "a resumed run goes on with its own config.toml and env.toml, so quick, policy, \
             seed, humans, visible_robot, force would be ignored"
        );
        let all = NewRunSettings {
            config: Some("c.toml".into()),
            env_config: true,
            overrides: TrainOverrides {
                reward: Some(RewardKind::Predictor),
                order: Some("goal".into()),
                weights: Some("goal=1".into()),
                ..TrainOverrides::default()
            },
            ..NewRunSettings::default()
        };
        assert_eq!(all.given(), [Config, Reward, Order, Weights, EnvConfig]);
    }

    #[test]
    fn the_config_is_the_schedule_with_the_overrides_applied() {
        assert_eq!(
            NewRunSettings::default().train_config().unwrap(),
            TrainConfig::default()
        );
        let quick = NewRunSettings {
            quick: true,
            overrides: TrainOverrides {
                seed: Some(9),
                ..TrainOverrides::default()
            },
            ..NewRunSettings::default()
        };
        let c = quick.train_config().unwrap();
        assert_eq!(
            (c.rl.episodes, c.seed),
            (TrainConfig::quick().rl.episodes, 9)
        );
        let both = NewRunSettings {
            config: Some("c.toml".into()),
            quick: true,
            ..NewRunSettings::default()
        };
        assert!(matches!(
            both.train_config(),
            Err(NewRunError::ConfigAndQuick)
        ));
        let missing = NewRunSettings {
            config: Some("/nonexistent/train.toml".into()),
            ..NewRunSettings::default()
        };
        assert!(matches!(missing.train_config(), Err(NewRunError::Load(_))));
        let unused = NewRunSettings {
            overrides: TrainOverrides {
                weights: Some("goal=1".into()),
                ..TrainOverrides::default()
            },
            ..NewRunSettings::default()
        };
        assert!(matches!(
            unused.train_config(),
            Err(NewRunError::Overrides(
                TrainConfigError::UnusedOverride { .. }
            ))
        ));
    }
}
