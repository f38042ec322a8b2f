//! File names of socnav's directories, defined once. A run directory (`socnav train`) holds
//! the [`run`] files, an evaluation output (`socnav eval`, a run's `test/`) the [`eval`]
//! files.

/// The files of a training run directory.
pub mod run {
    /// The resolved training configuration (TOML).
    pub const CONFIG_TOML: &str = "config.toml";
    /// The resolved environment configuration (TOML).
    pub const ENV_TOML: &str = "env.toml";
    /// One row per imitation episode, imitation epoch, RL episode, validation and test.
    pub const TRAIN_CSV: &str = "train.csv";
    /// Stage changes, validation and test results, as text.
    pub const TRAIN_LOG: &str = "train.log";
    /// Everything a killed run needs to continue bit for bit.
    pub const CHECKPOINT: &str = "checkpoint.safetensors";
    /// The value network's weights alone, with what using it needs in the metadata.
    pub const MODEL: &str = "model.safetensors";
    /// The reward predictor's model (SARL_f runs).
    pub const REWARD_MODEL: &str = "reward_model.safetensors";
    /// One row per reward-predictor fit (SARL_f runs).
    pub const PREDICTOR_CSV: &str = "predictor.csv";
    /// The writer's lock, held while a process trains into the directory.
    pub const LOCK: &str = "train.lock";
    /// The final test's evaluation directory (its files are the [`super::eval`] ones).
    pub const TEST_DIR: &str = "test";
}

/// The files of an evaluation output directory.
pub mod eval {
    /// The aggregate metrics with 95 % intervals (JSON).
    pub const METRICS_JSON: &str = "metrics.json";
    /// One row per case.
    pub const EPISODES_CSV: &str = "episodes.csv";
    /// One JSON line per episode: every agent's state per step.
    pub const EPISODES_JSONL: &str = "episodes.jsonl";
    /// The resolved environment configuration.
    pub const CONFIG_TOML: &str = "config.toml";
    /// The command, policy and thread count that made the directory.
    pub const RUN_JSON: &str = "run.json";
    /// Rendered episodes (`case-K.gif`).
    pub const RENDERS_DIR: &str = "renders";
}

/// `path` itself when it is a file, else the file `name` in the directory `path`: what a
/// command given either a run directory or one of its files reads.
pub fn file_or_in_dir(path: &std::path::Path, name: &str) -> std::path::PathBuf {
    if path.is_file() {
        path.to_path_buf()
    } else {
        path.join(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_is_itself_and_a_directory_names_its_file() {
        let dir = std::env::temp_dir().join(format!("socnav-names-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("mine.csv");
        std::fs::write(&file, "x").unwrap();
        assert_eq!(file_or_in_dir(&file, run::TRAIN_CSV), file);
        assert_eq!(file_or_in_dir(&dir, run::TRAIN_CSV), dir.join("train.csv"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
