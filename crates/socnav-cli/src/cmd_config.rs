//! `socnav config show|check`: the resolved environment, and validation of environment
//! and training config files (told apart by their keys).

use anyhow::{Result, bail};
use socnav_learn::TrainConfig;
use socnav_sim::{EnvConfig, Phase};
use std::path::PathBuf;

/// Prints the resolved configuration.
pub fn show(env: &socnav_sim::EnvSelection) -> Result<()> {
    let config = env.resolve(Phase::Test)?;
    print!("{}", config.to_toml_string());
    Ok(())
}

/// Validates each file, as a training config or an environment config by its keys
/// ([`TrainConfig::is_train_config_file`]);
/// fails if any is invalid.
pub fn check(files: &[PathBuf]) -> Result<()> {
    let mut bad = 0;
    for f in files {
        let (kind, result) = if TrainConfig::is_train_config_file(f) {
            (
                "training config",
                TrainConfig::load(f).map(|_| ()).map_err(|e| e.to_string()),
            )
        } else {
            (
                "environment config",
                EnvConfig::load(f).map(|_| ()).map_err(|e| e.to_string()),
            )
        };
        match result {
            Ok(()) => println!("ok      {} ({kind})", f.display()),
            Err(e) => {
                bad += 1;
                println!("error   {e} ({kind})");
            }
        }
    }
    if bad > 0 {
        bail!("{bad} of {} config files are invalid", files.len());
    }
    Ok(())
}
