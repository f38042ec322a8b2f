//! The environment of `EnvSelection` (`--env-config` and the flags over it), its errors
//! naming the flags.

use anyhow::Result;
use socnav_sim::{EnvConfig, EnvSelection, EnvSelectionError, Phase};

/// The validated environment of the flags for `phase`.
pub fn resolve(args: &EnvSelection, phase: Phase) -> Result<EnvConfig> {
    args.resolve(phase).map_err(|e| match e {
        EnvSelectionError::Load(e) => anyhow::Error::new(e).context("loading --env-config"),
        EnvSelectionError::Invalid(e) => anyhow::Error::new(e)
            .context("invalid environment configuration (after command-line overrides)"),
    })
}
