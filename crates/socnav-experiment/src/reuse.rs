//! Stage reuse: whether an experiment may reuse (or continue) a training directory, only
//! when the directory was trained with the very settings the experiment would train with
//! now, and whether a training is finished ([`trained`]).
//!
//! `socnav experiment` resumes whatever a previous call finished. Without this check a
//! second call with another `--config` (or `--episodes`, seed, order) into the same
//! `--output` would silently mix two schedules in one table. The saved `config.toml` and
//! `env.toml` of the run are loaded as a resume would load them (a field added to the
//! settings after the run was written takes its default, the value that reproduces the
//! old behaviour) and compared with the planned ones field by field; a difference is an
//! error that names the fields, with both values.
//!
//! Two kinds of field cannot change the trained weights and are not compared:
//! `test_episodes` (the test after training; experiments test separately), and
//! `reward.predictor.*` when neither run trains on the predictor (a SARL run on CrowdNav's
//! reward is the same run whatever the predictor settings say), so an experiment with a
//! new predictor setting reuses the SARL runs of another.

use crate::error::{ExperimentError, Result};
use crate::plan::Method;
use socnav_learn::RewardKind;
use socnav_learn::TrainConfig;
use socnav_records::names::run;
use socnav_sim::EnvConfig;
use std::path::Path;

/// The marker file of a finished training.
pub(crate) const DONE: &str = "done";

/// Whether `dir` holds a finished training of `method`: its model, its `done` marker and,
/// for SARL_f, its reward model.
pub fn trained(dir: &Path, method: Method) -> bool {
    dir.join(run::MODEL).exists()
        && dir.join(DONE).exists()
        && (method.reward() != RewardKind::Predictor || dir.join(run::REWARD_MODEL).exists())
}

/// Fails when `dir` holds a run whose saved settings differ from `config` / `env`
/// ([`ExperimentError::SettingsDiffer`], naming every differing field with both values); a
/// directory without saved settings (nothing trained yet) passes.
pub fn check_same_settings(dir: &Path, config: &TrainConfig, env: &EnvConfig) -> Result<()> {
    let mut differences = Vec::new();
    let (config_path, env_path) = (dir.join(run::CONFIG_TOML), dir.join(run::ENV_TOML));
    if config_path.exists() {
        let saved = TrainConfig::load(&config_path)?;
        // The fields that cannot change the weights take the saved run's values.
        let mut planned = config.clone();
        planned.test_episodes = saved.test_episodes;
        if saved.reward.source != RewardKind::Predictor
            && planned.reward.source != RewardKind::Predictor
        {
            planned.reward.predictor = saved.reward.predictor.clone();
        }
        compare(
            &saved.to_toml_string(),
            &planned.to_toml_string(),
            "",
            &mut differences,
        )?;
    }
    if env_path.exists() {
        let saved = EnvConfig::load(&env_path)?.to_toml_string();
        compare(&saved, &env.to_toml_string(), "env", &mut differences)?;
    }
    if differences.is_empty() {
        return Ok(());
    }
    Err(ExperimentError::SettingsDiffer {
        dir: dir.to_path_buf(),
        differences,
    })
}

fn compare(saved: &str, planned: &str, prefix: &str, diffs: &mut Vec<String>) -> Result<()> {
    let parse = |text: &str| -> Result<toml::Value> {
        toml::from_str(text).map_err(|e| ExperimentError::Unparsable {
            message: e.to_string(),
        })
    };
    differences(&parse(saved)?, &parse(planned)?, prefix, diffs);
    Ok(())
}

/// Dotted paths (with both values) where `saved` and `planned` differ.
fn differences(saved: &toml::Value, planned: &toml::Value, path: &str, out: &mut Vec<String>) {
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match (saved, planned) {
        (toml::Value::Table(a), toml::Value::Table(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                match (a.get(k), b.get(k)) {
                    (Some(x), Some(y)) => differences(x, y, &join(k), out),
                    (Some(x), None) => out.push(format!("{}: {x} in the run, absent now", join(k))),
                    (None, Some(y)) => out.push(format!("{}: absent in the run, {y} now", join(k))),
                    (None, None) => {}
                }
            }
        }
        (a, b) if a != b => out.push(format!("{path}: {a} in the run, {b} now")),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("socnav-reuse-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn saved_run(name: &str, config: &TrainConfig, env: &EnvConfig) -> std::path::PathBuf {
        let dir = scratch(name);
        std::fs::write(dir.join(run::CONFIG_TOML), config.to_toml_string()).unwrap();
        std::fs::write(dir.join(run::ENV_TOML), env.to_toml_string()).unwrap();
        dir
    }

    #[test]
    fn a_run_with_the_planned_settings_or_no_settings_yet_may_be_reused() {
        let (config, env) = (TrainConfig::default(), EnvConfig::default());
        let dir = saved_run("same", &config, &env);
        check_same_settings(&dir, &config, &env).unwrap();
        check_same_settings(&scratch("empty"), &config, &env).unwrap();
    }

    #[test]
    fn another_schedule_or_density_is_refused_naming_the_fields_and_both_values() {
        let (config, env) = (TrainConfig::default(), EnvConfig::default());
        let dir = saved_run("other", &config, &env);
        let mut other = config.clone();
        other.seed += 1;
        let err = check_same_settings(&dir, &other, &env)
            .unwrap_err()
            .to_string();
        assert!(err.contains("seed: 0 in the run, 1 now"), "{err}");
        assert!(err.contains("another --output"), "{err}");
        let mut denser = env.clone();
        denser.sim.human_num += 5;
        let err = check_same_settings(&dir, &config, &denser)
            .unwrap_err()
            .to_string();
        assert!(err.contains("env.sim.human_num"), "{err}");
    }

    #[test]
    fn test_episodes_and_an_unused_predictor_setting_do_not_block_reuse() {
        let (config, env) = (TrainConfig::default(), EnvConfig::default());
        assert_ne!(config.reward.source, RewardKind::Predictor);
        let dir = saved_run("unused", &config, &env);
        let mut planned = config.clone();
        planned.test_episodes += 100;
        planned.reward.predictor.nonterminal_max = Some(0.0);
        check_same_settings(&dir, &planned, &env).unwrap();
        // On the predictor, its settings are the reward: a change is refused.
        let mut sarl_f = config.clone();
        sarl_f.reward.source = RewardKind::Predictor;
        let dir = saved_run("used", &sarl_f, &env);
        let mut planned = sarl_f.clone();
        planned.reward.predictor.nonterminal_max = Some(0.0);
        let err = check_same_settings(&dir, &planned, &env)
            .unwrap_err()
            .to_string();
        assert!(err.contains("reward.predictor.nonterminal_max"), "{err}");
        // Another schedule still is.
        planned.reward.predictor.nonterminal_max = None;
        planned.rl.episodes += 1;
        let err = check_same_settings(&dir, &planned, &env)
            .unwrap_err()
            .to_string();
        assert!(err.contains("rl.episodes"), "{err}");
    }

    #[test]
    fn a_field_missing_from_an_older_run_counts_as_its_default() {
        let (config, env) = (TrainConfig::default(), EnvConfig::default());
        let dir = saved_run("older", &config, &env);
        let text = std::fs::read_to_string(dir.join(run::CONFIG_TOML)).unwrap();
        let key = "normalisation = \"anchored\"\n";
        assert!(text.contains(key), "{text}");
        std::fs::write(dir.join(run::CONFIG_TOML), text.replace(key, "")).unwrap();
        check_same_settings(&dir, &config, &env).unwrap();
    }
}
