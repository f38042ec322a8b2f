//! Which environment a run uses ([`EnvSelection`]): a config file (or CrowdNav's defaults)
//! and the few overrides a command line gives on top, resolved and validated once by
//! [`EnvSelection::resolve`]. With the `clap` feature, the `--env-config`, `--humans`,
//! `--scenario`, `--visible-robot` and `--randomize-attributes` flags of `socnav eval`,
//! `train` and `config show` (the docs are their help).

use crate::config::{EnvConfig, ScenarioKind};
use crate::env::Phase;
use crate::error::ConfigError;
use std::path::PathBuf;

/// An environment config file and overrides of it.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct EnvSelection {
    /// Environment config (TOML). Without it, CrowdNav's defaults are used
    /// (see `socnav config show`). The flags below override the file.
    #[cfg_attr(feature = "clap", arg(long = "env-config", value_name = "FILE"))]
    pub env_config: Option<PathBuf>,
    /// Number of humans (overrides sim.human_num).
    #[cfg_attr(feature = "clap", arg(long))]
    pub humans: Option<u32>,
    /// Scenario of the evaluated phase (overrides sim.test_sim, or sim.train_val_sim for
    /// train/val).
    #[cfg_attr(feature = "clap", arg(long, value_parser = crate::names::named_parser::<ScenarioKind>()))]
    pub scenario: Option<ScenarioKind>,
    /// Make the robot visible to humans (overrides robot.visible).
    #[cfg_attr(feature = "clap", arg(long))]
    pub visible_robot: bool,
    /// Randomise human v_pref and radius (overrides env.randomize_attributes).
    #[cfg_attr(feature = "clap", arg(long))]
    pub randomize_attributes: bool,
}

/// Why a selection gives no environment (worded with the flags).
#[derive(Debug, thiserror::Error)]
pub enum EnvSelectionError {
    /// The config file could not be loaded.
    #[error("loading --env-config")]
    Load(#[source] ConfigError),
    /// The overrides make the configuration invalid.
    #[error("invalid environment configuration (after command-line overrides)")]
    Invalid(#[source] ConfigError),
}

impl EnvSelection {
    /// Loads the file (or takes CrowdNav's defaults), applies the overrides (the scenario
    /// to `phase`'s field) and validates once.
    pub fn resolve(&self, phase: Phase) -> Result<EnvConfig, EnvSelectionError> {
        let mut config = match &self.env_config {
            Some(path) => EnvConfig::load(path).map_err(EnvSelectionError::Load)?,
            None => EnvConfig::default(),
        };
        if let Some(n) = self.humans {
            config.sim.human_num = n;
        }
        if let Some(s) = self.scenario {
            match phase {
                Phase::Test => config.sim.test_sim = s,
                Phase::Train | Phase::Val => config.sim.train_val_sim = s,
            }
        }
        config.robot.visible |= self.visible_robot;
        config.env.randomize_attributes |= self.randomize_attributes;
        config.validate().map_err(EnvSelectionError::Invalid)?;
        Ok(config)
    }

    /// The overrides given (not the file), by field name, in field order.
    pub fn overrides_given(&self) -> Vec<&'static str> {
        [
            ("humans", self.humans.is_some()),
            ("scenario", self.scenario.is_some()),
            ("visible_robot", self.visible_robot),
            ("randomize_attributes", self.randomize_attributes),
        ]
        .into_iter()
        .filter_map(|(name, given)| given.then_some(name))
        .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_apply_to_the_phase_and_invalid_ones_are_refused() {
        let none = EnvSelection::default();
        assert_eq!(none.resolve(Phase::Test).unwrap(), EnvConfig::default());
        assert!(none.overrides_given().is_empty());
        let s = EnvSelection {
            humans: Some(7),
            scenario: Some(ScenarioKind::SquareCrossing),
            visible_robot: true,
            ..EnvSelection::default()
        };
        let test = s.resolve(Phase::Test).unwrap();
        assert_eq!(test.sim.human_num, 7);
        assert_eq!(test.sim.test_sim, ScenarioKind::SquareCrossing);
        assert!(test.robot.visible && !test.env.randomize_attributes);
        let train = s.resolve(Phase::Train).unwrap();
        assert_eq!(train.sim.train_val_sim, ScenarioKind::SquareCrossing);
        assert_eq!(train.sim.test_sim, EnvConfig::default().sim.test_sim);
        assert_eq!(s.overrides_given(), ["humans", "scenario", "visible_robot"]);
        let missing = EnvSelection {
            env_config: Some("/nonexistent/env.toml".into()),
            ..EnvSelection::default()
        };
        assert!(matches!(
            missing.resolve(Phase::Test),
            Err(EnvSelectionError::Load(_))
        ));
    }
}
