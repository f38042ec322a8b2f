//! The scripted expert's settings as a recipe section and as a front end's overrides
//! ([`ExpertSettings`]): every field of [`ExpertParams`] optional, a missing one keeping
//! its value (in the end [`ExpertParams::default`]'s, the one place the defaults are
//! written). A recipe's `[expert]` table is one; a front end's flags are another, laid
//! over it with [`ExpertSettings::over`] (flags arrive as [`ExpertOverrides`]). Checked where used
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

/// A front end's expert overrides, shaped as flags ([`ExpertOverrides::settings`] turns
/// them into [`ExpertSettings`] over a recipe's): a switch only switches on, and the two
/// sample counts are one `VxW` value. With the `clap` feature these are the `--*-expert` /
/// `--expert-*` flags of `socnav demos`, `goal train` and `goal eval` (the docs are their
/// help).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct ExpertOverrides {
    /// The expert plans only locally (straight-line cost, no path over the map): easier
    /// to imitate from the sensors, trapped by walls between it and the goal.
    #[cfg_attr(feature = "clap", arg(long))]
    pub local_expert: bool,
    /// The expert perceives like the robot (72 ray hits, taken as static) and plans
    /// locally: the easiest expert to imitate.
    #[cfg_attr(feature = "clap", arg(long))]
    pub sensed_expert: bool,
    /// How the expert predicts moving obstacles over its rollouts: `full` (their true
    /// velocity), `range-rate` (only the part along the line from the robot, which range
    /// sensors measure: a teacher that decides on what its student can see), `still`
    /// (held where they are: purely reactive) or `simulated` (the world's own motion
    /// models stepped forward, bounces and ORCA steering included: a privileged teacher).
    /// Default full.
    #[cfg_attr(feature = "clap", arg(long, value_name = "HOW", value_parser = prediction_parser()))]
    pub expert_prediction: Option<PredictionSetting>,
    /// Extra clearance of the expert's planned path from static obstacles, metres, in [0, 1].
    /// Default 0.15.
    #[cfg_attr(feature = "clap", arg(long, value_name = "M"))]
    pub expert_margin: Option<f64>,
    /// Distance from static obstacles the expert keeps while following its path, metres,
    /// in [0, 1] (its obstacle-avoiding search keeps 0.6 of it). Default 0.2.
    #[cfg_attr(feature = "clap", arg(long, value_name = "M"))]
    pub expert_static_gap: Option<f64>,
    /// Distance from moving obstacles the expert keeps while following its path, metres,
    /// in [0, 2] (its search keeps 0.625 of it). Larger: a more careful driver. Default 0.4.
    #[cfg_attr(feature = "clap", arg(long, value_name = "M"))]
    pub expert_dynamic_gap: Option<f64>,
    /// Lowest speed the expert drives at, m/s, in [0, 1] (capped at the robot's v_max): with
    /// 0.2, like the DQN's slowest action, it steers around moving obstacles instead of
    /// waiting for them. Default 0.
    #[cfg_attr(feature = "clap", arg(long, value_name = "M/S"))]
    pub expert_min_speed: Option<f64>,
    /// How far ahead the expert's obstacle-avoiding search rolls out its candidate
    /// commands against obstacles moving at constant velocity, seconds, in (0, 10].
    /// Default 1.6.
    #[cfg_attr(feature = "clap", arg(long, value_name = "S"))]
    pub expert_horizon: Option<f64>,
    /// How far ahead that search (and the path-following check) keeps the gap to moving
    /// obstacles, seconds, in (0, 10]; beyond it only static obstacles count. With
    /// `--expert-prediction simulated` use the horizon (1.6): 97.6 % on cluttered against
    /// 94.9 % at the default 1 s.
    #[cfg_attr(feature = "clap", arg(long, value_name = "S"))]
    pub expert_dynamic_horizon: Option<f64>,
    /// Linear x angular velocity samples of that search, e.g. 6x11 (v in 2..=50, omega in
    /// 3..=101). Default 6x11.
    #[cfg_attr(feature = "clap", arg(long, value_name = "VxW", value_parser = parse_samples))]
    pub expert_samples: Option<(usize, usize)>,
}

impl ExpertOverrides {
    /// The overrides as settings (each one given replaces a recipe's or the default).
    pub fn settings(&self) -> ExpertSettings {
        ExpertSettings {
            local: self.local_expert.then_some(true),
            sensed: self.sensed_expert.then_some(true),
            prediction: self.expert_prediction,
            margin: self.expert_margin,
            static_gap: self.expert_static_gap,
            dynamic_gap: self.expert_dynamic_gap,
            min_speed: self.expert_min_speed,
            horizon: self.expert_horizon,
            dynamic_horizon: self.expert_dynamic_horizon,
            v_samples: self.expert_samples.map(|s| s.0),
            omega_samples: self.expert_samples.map(|s| s.1),
        }
    }

    /// The flag of an [`ExpertParams`] field named in a range error, with the error's
    /// subject: `margin` -> `--expert-margin`, `v_samples` -> `--expert-samples: v samples`.
    pub fn flag_of(field: &str) -> String {
        match field {
            "v_samples" => "--expert-samples: v samples".to_string(),
            "omega_samples" => "--expert-samples: omega samples".to_string(),
            _ => format!("--expert-{}", field.replace('_', "-")),
        }
    }
}

/// The parser of `--expert-prediction`: the names of [`PredictionSetting`], listed in
/// `--help`.
#[cfg(feature = "clap")]
fn prediction_parser() -> impl clap::builder::TypedValueParser<Value = PredictionSetting> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(PredictionSetting::ALL.map(PredictionSetting::name))
        .try_map(|s| s.parse::<PredictionSetting>())
}

/// A `VxW` sample count that does not read as two counts.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{given:?}: {problem}")]
pub struct SamplesError {
    /// The text given.
    pub given: String,
    /// What is wrong with it.
    pub problem: String,
}

/// `VxW` (e.g. `6x11`): linear x angular velocity sample counts (ranges are checked by
/// [`ExpertParams::validate`]).
pub fn parse_samples(s: &str) -> Result<(usize, usize), SamplesError> {
    let error = |problem: String| SamplesError {
        given: s.to_string(),
        problem,
    };
    let (v, w) = s
        .split_once('x')
        .ok_or_else(|| error("expected VxW, e.g. 6x11".to_string()))?;
    let n = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|e| error(format!("{t:?} is not a count ({e})")))
    };
    Ok((n(v)?, n(w)?))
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

    #[test]
    fn overrides_switch_on_and_split_the_samples_and_their_flags_are_named() {
        assert_eq!(
            ExpertOverrides::default().settings(),
            ExpertSettings::default()
        );
        let o = ExpertOverrides {
            sensed_expert: true,
            expert_margin: Some(0.3),
            expert_samples: Some((8, 13)),
            ..ExpertOverrides::default()
        };
        let s = o.settings();
        assert_eq!(
            (s.local, s.sensed, s.margin, s.v_samples, s.omega_samples),
            (None, Some(true), Some(0.3), Some(8), Some(13))
        );
        assert_eq!(parse_samples(" 6x11"), Ok((6, 11)));
        let e = parse_samples("6-11").unwrap_err().to_string();
        assert_eq!(e, "\"6-11\": expected VxW, e.g. 6x11");
        let e = parse_samples("6xk").unwrap_err().to_string();
        assert!(e.starts_with("\"6xk\": \"k\" is not a count ("), "{e}");
        assert_eq!(
            ExpertOverrides::flag_of("static_gap"),
            "--expert-static-gap"
        );
        assert_eq!(
            ExpertOverrides::flag_of("omega_samples"),
            "--expert-samples: omega samples"
        );
    }
}
