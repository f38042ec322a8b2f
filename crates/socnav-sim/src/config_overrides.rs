//! Setting configuration values by name, for front ends that take keywords instead of a
//! file: Python's `gymnasium.make("socnav/CrowdNav-v0", humans=10, time_limit=30)`, ROS 2
//! parameters, a Ray trial's config dict. Every key of the TOML file can be set, named
//! three ways:
//!
//! - dotted, as in the file: `robot.kinematics`, `env.time_limit`;
//! - with the section joined by `_` (keywords cannot hold dots): `robot_kinematics`,
//!   `env_time_limit`, `robot_visible`;
//! - by the bare key when only one section has it: `time_limit`, `kinematics`,
//!   `human_num`, `test_sim` (`visible`, `radius`, `v_pref` need their section);
//!
//! plus two short names: `humans` (`sim.human_num`) and `scenario` (both `sim.test_sim` and
//! `sim.train_val_sim`). Values are typed as in the file (an integer is accepted where a
//! float is expected); the result is validated like a loaded file, so a bad value gets the
//! same error naming the field and its allowed range, and an unknown key lists the keys.

use crate::config::EnvConfig;
use crate::error::{ConfigError, shorten_message};
use toml::Value;

/// The short names and the dotted keys they set.
const ALIASES: [(&str, &[&str]); 2] = [
    ("humans", &["sim.human_num"]),
    ("scenario", &["sim.test_sim", "sim.train_val_sim"]),
];

/// The dotted names of every settable key (`section.key`), in file order.
pub fn override_keys() -> Vec<String> {
    let table = config_table(&EnvConfig::default());
    let mut keys = Vec::new();
    for (section, value) in &table {
        if let Value::Table(t) = value {
            keys.extend(t.keys().map(|k| format!("{section}.{k}")));
        } else {
            keys.push(section.clone());
        }
    }
    keys
}

fn config_table(config: &EnvConfig) -> toml::Table {
    // A config always serialises (plain numbers, strings, booleans and arrays).
    toml::Table::try_from(config).unwrap_or_default()
}

/// The dotted keys `name` sets, or an error listing what is allowed.
pub fn resolve_key(name: &str) -> Result<Vec<String>, ConfigError> {
    if let Some((_, keys)) = ALIASES.iter().find(|(a, _)| *a == name) {
        return Ok(keys.iter().map(|k| k.to_string()).collect());
    }
    let keys = override_keys();
    if keys.iter().any(|k| k == name) {
        return Ok(vec![name.to_string()]);
    }
    if let Some(k) = keys.iter().find(|k| k.replacen('.', "_", 1) == name) {
        return Ok(vec![k.clone()]);
    }
    let bare: Vec<&String> = keys
        .iter()
        .filter(|k| k.split_once('.').is_some_and(|(_, key)| key == name))
        .collect();
    match bare.as_slice() {
        [one] => Ok(vec![(*one).clone()]),
        [] => Err(ConfigError::OutOfRange {
            field: name.to_string(),
            value: "(unknown key)".into(),
            allowed: format!(
                "humans, scenario, or a config key, dotted, joined by `_` or bare when \
                 unique: {}",
                keys.join(", ")
            ),
        }),
        many => Err(ConfigError::OutOfRange {
            field: name.to_string(),
            value: "(ambiguous key)".into(),
            allowed: format!(
                "one of {} (or joined by `_`)",
                many.iter()
                    .map(|k| k.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }),
    }
}

/// `config` with each `(name, value)` set, then validated. Later pairs win.
pub fn with_overrides(
    config: &EnvConfig,
    overrides: &[(String, Value)],
) -> Result<EnvConfig, ConfigError> {
    let mut table = config_table(config);
    for (name, value) in overrides {
        for key in resolve_key(name)? {
            set(&mut table, &key, value.clone())?;
        }
    }
    let config: EnvConfig = Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| ConfigError::Parse {
            message: shorten_message(&e.to_string()),
        })?;
    config.validate()?;
    Ok(config)
}

fn set(table: &mut toml::Table, key: &str, value: Value) -> Result<(), ConfigError> {
    let (section, leaf) = match key.split_once('.') {
        Some((s, l)) => (s, Some(l)),
        None => (key, None),
    };
    let slot = match (table.get_mut(section), leaf) {
        (Some(Value::Table(t)), Some(leaf)) => t.get_mut(leaf),
        (slot, None) => slot,
        _ => None,
    };
    let Some(slot) = slot else {
        return Err(ConfigError::OutOfRange {
            field: key.to_string(),
            value: "(unknown key)".into(),
            allowed: override_keys().join(", "),
        });
    };
    let value = match (&*slot, value) {
        (Value::Float(_), Value::Integer(i)) => Value::Float(i as f64),
        (old, new) if std::mem::discriminant(old) == std::mem::discriminant(&new) => new,
        (old, new) => {
            return Err(ConfigError::OutOfRange {
                field: key.to_string(),
                value: new.to_string(),
                allowed: format!("a {} like the default {old}", old.type_str()),
            });
        }
    };
    *slot = value;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Kinematics, ScenarioKind};

    fn set(pairs: &[(&str, Value)]) -> Result<EnvConfig, ConfigError> {
        let pairs: Vec<(String, Value)> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect();
        with_overrides(&EnvConfig::default(), &pairs)
    }

    #[test]
    fn keys_resolve_dotted_joined_bare_and_by_alias() {
        let c = set(&[
            ("humans", Value::Integer(10)),
            ("scenario", Value::String("square_crossing".into())),
            ("robot_visible", Value::Boolean(true)),
            ("kinematics", Value::String("unicycle".into())),
            ("env.time_limit", Value::Integer(30)),
            ("humans_v_pref", Value::Float(0.8)),
        ])
        .unwrap();
        assert_eq!(c.sim.human_num, 10);
        assert_eq!(c.sim.test_sim, ScenarioKind::SquareCrossing);
        assert_eq!(c.sim.train_val_sim, ScenarioKind::SquareCrossing);
        assert!(c.robot.visible);
        assert_eq!(c.robot.kinematics, Kinematics::Unicycle);
        assert_eq!(c.env.time_limit, 30.0);
        assert_eq!(c.humans.v_pref, 0.8);
    }

    #[test]
    fn unknown_ambiguous_mistyped_and_out_of_range_values_name_the_key() {
        let e = |pairs: &[(&str, Value)]| set(pairs).unwrap_err().to_string();
        let m = e(&[("speed", Value::Integer(1))]);
        assert!(m.contains("`speed`") && m.contains("env.time_limit"), "{m}");
        let m = e(&[("visible", Value::Boolean(true))]);
        assert!(m.contains("humans.visible, robot.visible"), "{m}");
        let m = e(&[("humans", Value::String("ten".into()))]);
        assert!(
            m.contains("`sim.human_num`") && m.contains("integer"),
            "{m}"
        );
        let m = e(&[("time_step", Value::Float(-1.0))]);
        assert!(m.contains("env.time_step"), "{m}");
        let m = e(&[("scenario", Value::String("spiral".into()))]);
        assert!(m.contains("spiral"), "{m}");
    }
}
