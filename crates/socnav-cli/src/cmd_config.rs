//! `socnav config show|check`.

use crate::cli::EnvArgs;
use crate::env_args;
use anyhow::{Result, bail};
use socnav_sim::{EnvConfig, Phase};
use std::path::PathBuf;

/// Prints the resolved configuration.
pub fn show(env: &EnvArgs) -> Result<()> {
    let config = env_args::resolve(env, Phase::Test)?;
    print!("{}", config.to_toml_string());
    Ok(())
}

/// Validates each file; fails if any is invalid.
pub fn check(files: &[PathBuf]) -> Result<()> {
    let mut bad = 0;
    for f in files {
        match EnvConfig::load(f) {
            Ok(_) => println!("ok      {}", f.display()),
            Err(e) => {
                bad += 1;
                println!("invalid {e}");
            }
        }
    }
    if bad > 0 {
        bail!("{bad} of {} config files are invalid", files.len());
    }
    Ok(())
}
