//! The named sensor layouts ([`LayoutPreset`]: `front3`, `around6`, `fan6`, `fan12`,
//! `ring12`) by name, for files and front ends; with the `clap` feature a
//! `clap::ValueEnum` whose `--help` describes each one.

use crate::sensors::SensorLayout;

/// A named [`SensorLayout`] (every layout is 3 m of range).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[cfg_attr(feature = "clap", value(rename_all = "snake_case"))]
pub enum LayoutPreset {
    /// Three sensors fanned ahead (-45, 0, +45 degrees), each sweeping 45 degrees, 3 m: the paper's RL robot.
    Front3,
    /// Six sensors every 60 degrees all around, each sweeping 60 degrees, 3 m.
    Around6,
    /// Six sensors fanned ahead (+-20, +-60, +-100 degrees), each sweeping 40 degrees, 3 m:
    /// the supervised robot's default (two sensors straddle the heading).
    Fan6,
    /// Twelve sensors fanned ahead (every 20 degrees from +-10 to +-110), each sweeping 20
    /// degrees, 3 m: fan6's field of view at twice its bearing resolution.
    Fan12,
    /// Twelve sensors every 30 degrees all around, each sweeping 30 degrees, 3 m (no blind side).
    Ring12,
}

impl LayoutPreset {
    /// Every preset, in the order of [`SensorLayout::PRESET_NAMES`].
    pub const ALL: [Self; 5] = [
        Self::Front3,
        Self::Around6,
        Self::Fan6,
        Self::Fan12,
        Self::Ring12,
    ];

    /// The name (`front3`, ...), as in [`SensorLayout::PRESET_NAMES`].
    pub fn name(self) -> &'static str {
        SensorLayout::PRESET_NAMES[self as usize]
    }

    /// The layout.
    pub fn layout(self) -> SensorLayout {
        match self {
            Self::Front3 => SensorLayout::front3(),
            Self::Around6 => SensorLayout::around6(),
            Self::Fan6 => SensorLayout::fan6(),
            Self::Fan12 => SensorLayout::fan12(),
            Self::Ring12 => SensorLayout::ring12(),
        }
    }
}

/// A name that is none of the presets'.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown sensor layout `{0}`: allowed front3, around6, fan6, fan12, ring12")]
pub struct UnknownLayout(pub String);

impl std::str::FromStr for LayoutPreset {
    type Err = UnknownLayout;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| UnknownLayout(s.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_to_its_preset_and_layout() {
        for p in LayoutPreset::ALL {
            assert_eq!(p.name().parse::<LayoutPreset>(), Ok(p));
            assert_eq!(SensorLayout::preset(p.name()), Some(p.layout()));
        }
        let e = "fan7".parse::<LayoutPreset>().unwrap_err().to_string();
        assert!(e.contains("`fan7`") && e.contains("ring12"), "{e}");
        assert_eq!(SensorLayout::preset("fan7"), None);
    }

    #[cfg(feature = "clap")]
    #[test]
    fn clap_names_are_the_preset_names() {
        use clap::ValueEnum;
        for p in LayoutPreset::ALL {
            let v = p.to_possible_value().unwrap();
            assert_eq!(v.get_name(), p.name());
        }
    }
}
