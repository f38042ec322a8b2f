//! `socnav config show|check`: the resolved environment, and validation of environment
//! and training config files (told apart by their keys).

use crate::env_args;
use anyhow::{Result, bail};
use socnav_learn::TrainConfig;
use socnav_sim::{EnvConfig, Phase};
use std::path::{Path, PathBuf};

/// Prints the resolved configuration.
pub fn show(env: &socnav_sim::EnvSelection) -> Result<()> {
    let config = env_args::resolve(env, Phase::Test)?;
    print!("{}", config.to_toml_string());
    Ok(())
}

/// Top-level keys only a training config has (`configs/train/*.toml`); a file with none
/// of them is checked as an environment config (`configs/*.toml`).
const TRAIN_KEYS: [&str; 6] = [
    "policy",
    "imitation",
    "rl",
    "batch_size",
    "batch_parts",
    "gamma",
];

/// Whether `path` reads as a training config (see [`TRAIN_KEYS`]).
fn is_train_config(path: &Path) -> bool {
    socnav_sim::read_config_text(path)
        .ok()
        .and_then(|t| t.parse::<toml::Table>().ok())
        .is_some_and(|t| TRAIN_KEYS.iter().any(|k| t.contains_key(*k)))
}

/// Validates each file, as a training config or an environment config by its keys;
/// fails if any is invalid.
pub fn check(files: &[PathBuf]) -> Result<()> {
    let mut bad = 0;
    for f in files {
        let (kind, result) = if is_train_config(f) {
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
