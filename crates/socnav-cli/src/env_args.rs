//! Turning `EnvArgs` (file + flag overrides) into one validated environment configuration.

use crate::cli::EnvArgs;
use anyhow::{Context, Result};
use socnav_sim::{EnvConfig, Phase};

/// Loads the config file (or CrowdNav's defaults), applies the flags, validates once.
pub fn resolve(args: &EnvArgs, phase: Phase) -> Result<EnvConfig> {
    let mut config = match &args.env_config {
        Some(path) => EnvConfig::load(path).context("loading --env-config")?,
        None => EnvConfig::default(),
    };
    if let Some(n) = args.humans {
        config.sim.human_num = n;
    }
    if let Some(s) = args.scenario {
        match phase {
            Phase::Test => config.sim.test_sim = s,
            Phase::Train | Phase::Val => config.sim.train_val_sim = s,
        }
    }
    if args.visible_robot {
        config.robot.visible = true;
    }
    if args.randomize_attributes {
        config.env.randomize_attributes = true;
    }
    config
        .validate()
        .context("invalid environment configuration (after command-line overrides)")?;
    Ok(config)
}
