//! The scripted expert's settings as a recipe section and as a front end's overrides
//! ([`ExpertSettings`]): every field of [`ExpertParams`] optional, a missing one keeping
//! its value (in the end [`ExpertParams::default`]'s, the one place the defaults are
//! written). A recipe's `[expert]` table is one; a front end's flags are another, laid
//! over it with [`ExpertSettings::over`]. Checked where used
//! ([`ExpertParams::validate`], whose errors name the field).

use serde::{Deserialize, Serialize};
use socnav_goal::{ExpertParams, MotionPrediction};

/// How the expert predicts moving obstacles, by name (`full`, `range-rate`, `still`,
/// `simulated`; see [`MotionPrediction`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PredictionSetting {
    /// [`MotionPrediction::Full`].
    Full,
    /// [`MotionPrediction::RangeRate`].
    RangeRate,
    /// [`MotionPrediction::Still`].
    Still,
    /// [`MotionPrediction::Simulated`].
    Simulated,
}

impl PredictionSetting {
    /// Every value, in the order the names are listed.
    pub const ALL: [Self; 4] = [Self::Full, Self::RangeRate, Self::Still, Self::Simulated];

    /// The name (as in recipe files and on the command line).
    pub fn name(self) -> &'static str {
        match self {
            Self::Full => "full",
            Self::RangeRate => "range-rate",
            Self::Still => "still",
            Self::Simulated => "simulated",
        }
    }
}

/// A name that is none of [`PredictionSetting`]'s.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown expert prediction `{0}`: allowed full, range-rate, still, simulated")]
pub struct UnknownPrediction(pub String);

impl std::str::FromStr for PredictionSetting {
    type Err = UnknownPrediction;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| UnknownPrediction(s.to_string()))
    }
}

impl From<PredictionSetting> for MotionPrediction {
    fn from(p: PredictionSetting) -> Self {
        match p {
            PredictionSetting::Full => Self::Full,
            PredictionSetting::RangeRate => Self::RangeRate,
            PredictionSetting::Still => Self::Still,
            PredictionSetting::Simulated => Self::Simulated,
        }
    }
}

/// Expert settings, each optional (the fields of [`ExpertParams`], whose docs give the
/// meanings, ranges and defaults).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExpertSettings {
    /// Plan only locally (no path over the map). Default false.
    pub local: Option<bool>,
    /// Perceive like the robot (72 ray hits, static) and plan locally. Default false.
    pub sensed: Option<bool>,
    /// How moving obstacles are predicted over the rollouts. Default `full`.
    pub prediction: Option<PredictionSetting>,
    /// Extra clearance of the path from static obstacles, metres, in [0, 1]. Default 0.15.
    pub margin: Option<f64>,
    /// Distance kept from static obstacles, metres, in [0, 1]. Default 0.2.
    pub static_gap: Option<f64>,
    /// Distance kept from moving obstacles, metres, in [0, 2]. Default 0.4.
    pub dynamic_gap: Option<f64>,
    /// Lowest speed commanded, m/s, in [0, 1]. Default 0.
    pub min_speed: Option<f64>,
    /// Look-ahead of the rollouts, seconds, in (0, 10]. Default 1.6.
    pub horizon: Option<f64>,
    /// How far ahead the gap to moving obstacles is kept, seconds, in (0, 10]. Default 1.
    pub dynamic_horizon: Option<f64>,
    /// Linear velocity samples, in 2..=50. Default 6.
    pub v_samples: Option<usize>,
    /// Angular velocity samples, in 3..=101. Default 11.
    pub omega_samples: Option<usize>,
}

impl ExpertSettings {
    /// These settings laid over `base`: each field given here replaces `base`'s.
    pub fn over(&self, base: &ExpertSettings) -> ExpertSettings {
        ExpertSettings {
            local: self.local.or(base.local),
            sensed: self.sensed.or(base.sensed),
            prediction: self.prediction.or(base.prediction),
            margin: self.margin.or(base.margin),
            static_gap: self.static_gap.or(base.static_gap),
            dynamic_gap: self.dynamic_gap.or(base.dynamic_gap),
            min_speed: self.min_speed.or(base.min_speed),
            horizon: self.horizon.or(base.horizon),
            dynamic_horizon: self.dynamic_horizon.or(base.dynamic_horizon),
            v_samples: self.v_samples.or(base.v_samples),
            omega_samples: self.omega_samples.or(base.omega_samples),
        }
    }

    /// The expert's parameters: [`ExpertParams::default`] with each given field replaced
    /// (not checked).
    pub fn params(&self) -> ExpertParams {
        let d = ExpertParams::default();
        ExpertParams {
            local: self.local.unwrap_or(d.local),
            sensed: self.sensed.unwrap_or(d.sensed),
            prediction: self.prediction.map_or(d.prediction, Into::into),
            margin: self.margin.unwrap_or(d.margin),
            static_gap: self.static_gap.unwrap_or(d.static_gap),
            dynamic_gap: self.dynamic_gap.unwrap_or(d.dynamic_gap),
            min_speed: self.min_speed.unwrap_or(d.min_speed),
            horizon: self.horizon.unwrap_or(d.horizon),
            dynamic_horizon: self.dynamic_horizon.unwrap_or(d.dynamic_horizon),
            v_samples: self.v_samples.unwrap_or(d.v_samples),
            omega_samples: self.omega_samples.unwrap_or(d.omega_samples),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_given_is_the_defaults_and_a_given_field_wins_over_its_base() {
        assert_eq!(ExpertSettings::default().params(), ExpertParams::default());
        let file: ExpertSettings =
            toml::from_str("margin = 0.3\nprediction = \"range-rate\"\nv_samples = 8\n").unwrap();
        let flags = ExpertSettings {
            margin: Some(0.1),
            sensed: Some(true),
            ..ExpertSettings::default()
        };
        let p = flags.over(&file).params();
        assert_eq!(
            (p.margin, p.prediction, p.v_samples, p.sensed, p.horizon),
            (0.1, MotionPrediction::RangeRate, 8, true, 1.6)
        );
        for p in PredictionSetting::ALL {
            assert_eq!(p.name().parse::<PredictionSetting>().unwrap(), p);
            assert_eq!(
                serde_json::to_string(&p).unwrap(),
                format!("\"{}\"", p.name())
            );
        }
        assert!("range_rate".parse::<PredictionSetting>().is_err());
        let e = toml::from_str::<ExpertSettings>("marg = 1").unwrap_err();
        assert!(e.to_string().contains("unknown field `marg`"), "{e}");
    }
}
