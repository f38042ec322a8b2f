//! Reading a controller model's metadata (the safetensors header's string map written by
//! `save`): every accessor names the file and the key in its error, so a wrong or old
//! model file says exactly what is missing or malformed. Shared by the SL and DQN loaders.

use crate::error::LearnError;
use serde::de::DeserializeOwned;
use socnav_goal::SensorLayout;
use std::collections::BTreeMap;
use std::path::Path;
use std::str::FromStr;

/// Largest `distance_scale` a model may carry, metres (it is a map's diagonal).
pub const MAX_DISTANCE_SCALE: f64 = 1e6;
/// Largest `v_max` a model may carry, m/s (as a map's `robot.v_max`).
pub const MAX_V: f64 = 5.0;
/// Largest `omega_max` a model may carry, rad/s (as a map's `robot.omega_max`).
pub const MAX_OMEGA: f64 = 10.0;

/// A model file's metadata and its path.
pub struct ModelMeta {
    path: String,
    map: BTreeMap<String, String>,
}

impl ModelMeta {
    /// The metadata `map` read from `path`.
    pub fn new(path: &Path, map: BTreeMap<String, String>) -> Self {
        Self {
            path: path.display().to_string(),
            map,
        }
    }

    /// The error for `field` of this file.
    pub fn error(&self, field: &'static str, problem: impl Into<String>) -> LearnError {
        LearnError::Metadata {
            path: self.path.clone(),
            field,
            problem: problem.into(),
        }
    }

    /// The value of `field`, which must be present.
    pub fn get(&self, field: &'static str) -> Result<&str, LearnError> {
        self.map
            .get(field)
            .map(String::as_str)
            .ok_or_else(|| self.error(field, "missing"))
    }

    /// The value of `field` if present (keys added after a model format was first written).
    pub fn optional(&self, field: &str) -> Option<&str> {
        self.map.get(field).map(String::as_str)
    }

    /// Whether `field` is present and `true` (absent: false).
    pub fn flag(&self, field: &str) -> bool {
        self.optional(field) == Some("true")
    }

    /// `field` parsed as a number.
    pub fn number<T: FromStr>(&self, field: &'static str) -> Result<T, LearnError> {
        self.get(field)?
            .parse()
            .map_err(|_| self.error(field, "not a number"))
    }

    /// `field` as a finite number in `(0, max]`: a scale or a speed limit, which the
    /// controller divides by or clamps to, so 0, a negative or NaN would poison every
    /// command silently.
    pub fn positive(&self, field: &'static str, max: f64) -> Result<f64, LearnError> {
        let v: f64 = self.number(field)?;
        if v.is_finite() && v > 0.0 && v <= max {
            Ok(v)
        } else {
            Err(self.error(field, format!("{v}, allowed (0, {max}]")))
        }
    }

    /// The sensor layout in `layout`, checked as a map file's sensors are (angles, range,
    /// sweep, goal cone).
    pub fn layout(&self) -> Result<SensorLayout, LearnError> {
        let layout: SensorLayout = self.json("layout")?;
        layout.validate().map_err(|e| self.error("layout", e))?;
        Ok(layout)
    }

    /// `field` parsed as JSON.
    pub fn json<T: DeserializeOwned>(&self, field: &'static str) -> Result<T, LearnError> {
        serde_json::from_str(self.get(field)?).map_err(|e| self.error(field, e.to_string()))
    }

    /// Refuses a file whose `kind` is not `kind` (`what` says what that kind is).
    pub fn expect_kind(&self, kind: &str, what: &str) -> Result<(), LearnError> {
        let found = self.get("kind")?;
        if found == kind {
            Ok(())
        } else {
            Err(self.error("kind", format!("`{found}`, expected `{kind}` ({what})")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meta(pairs: &[(&str, &str)]) -> ModelMeta {
        ModelMeta::new(
            Path::new("m.safetensors"),
            pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        )
    }

    #[test]
    fn accessors_name_the_file_and_key_of_what_is_missing_or_malformed() {
        let m = meta(&[("kind", "dqn"), ("v_max", "x"), ("history", "true")]);
        let e = m.get("layout").unwrap_err().to_string();
        assert!(
            e.contains("m.safetensors") && e.contains("`layout`") && e.contains("missing"),
            "{e}"
        );
        let e = m.number::<f64>("v_max").unwrap_err().to_string();
        assert!(e.contains("`v_max`: not a number"), "{e}");
        let e = m
            .expect_kind("sl", "a supervised model")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`dqn`, expected `sl` (a supervised model)"),
            "{e}"
        );
        assert!(m.flag("history") && !m.flag("odometry"));
        assert_eq!(m.optional("joint"), None);
        assert!(m.json::<Vec<f64>>("kind").is_err());
    }

    #[test]
    fn limits_and_layouts_outside_their_range_are_refused_with_the_range() {
        let m = meta(&[
            ("a", "0"),
            ("b", "-1"),
            ("c", "NaN"),
            ("d", "7"),
            ("e", "2.5"),
        ]);
        for k in ["a", "b", "c", "d"] {
            let e = m.positive(k, 5.0).unwrap_err().to_string();
            assert!(e.contains("allowed (0, 5]"), "{k}: {e}");
        }
        assert_eq!(m.positive("e", 5.0).unwrap(), 2.5);
        let good = serde_json::to_string(&SensorLayout::front3()).unwrap();
        assert!(meta(&[("layout", &good)]).layout().is_ok());
        let bad = good.replace("\"range\":", "\"range\":-1.0,\"x\":");
        let e = meta(&[("layout", &bad)]).layout().unwrap_err().to_string();
        assert!(e.contains("`layout`") && e.contains("range"), "{e}");
    }
}
