//! Names of the library's enums as text: the same snake_case names their serde forms and
//! config files use, parsed with `FromStr` so every front end (CLI flags, Python keywords,
//! ROS parameters) accepts exactly these spellings and reports the allowed ones.

/// A name that is none of an enum's.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{got}`: allowed {}", allowed.join(", "))]
pub struct UnknownName {
    /// What was being named (`scenario`, `kinematics`, ...).
    pub what: &'static str,
    /// The text given.
    pub got: String,
    /// The names allowed.
    pub allowed: Vec<&'static str>,
}

/// An enum whose values have names: what a front end needs to list the allowed values
/// (clap's possible values, a Python `Literal`) and parse them. Implemented by
/// [`impl_from_name!`](crate::impl_from_name).
pub trait Named: Sized + Copy + std::str::FromStr<Err = UnknownName> + 'static {
    /// Every value, in the order the allowed names are listed.
    fn all() -> &'static [Self];
    /// The value's name.
    fn name_of(self) -> &'static str;
}

/// Implements `FromStr` (error [`UnknownName`]) and [`Named`] for an enum with
/// `ALL: [Self; N]` and `fn name(self) -> &'static str`.
#[macro_export]
macro_rules! impl_from_name {
    ($ty:ty, $what:expr) => {
        impl ::std::str::FromStr for $ty {
            type Err = $crate::UnknownName;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                <$ty>::ALL
                    .iter()
                    .copied()
                    .find(|v| v.name() == s)
                    .ok_or_else(|| $crate::UnknownName {
                        what: $what,
                        got: s.to_string(),
                        allowed: <$ty>::ALL.iter().map(|v| v.name()).collect(),
                    })
            }
        }
        impl $crate::Named for $ty {
            fn all() -> &'static [Self] {
                &<$ty>::ALL
            }
            fn name_of(self) -> &'static str {
                <$ty>::name(self)
            }
        }
    };
}

/// With the `clap` feature, the value parser of a flag taking one of `T`'s names: clap
/// lists them (in `--help` and in the error for a wrong one) and parses them with `T`'s
/// own `FromStr`, so a command line accepts exactly the spellings the config files use.
#[cfg(feature = "clap")]
pub fn named_parser<T: Named + Clone + Send + Sync>()
-> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(T::all().iter().map(|v| PossibleValue::new(v.name_of())))
        .try_map(|s| s.parse::<T>())
}

#[cfg(test)]
mod tests {
    use crate::{HumanPolicyKind, Kinematics, Phase, ScenarioKind};

    /// Every name parses back to its value and is the serde name; others are refused
    /// with the allowed list.
    #[test]
    fn every_enum_name_round_trips_and_matches_its_serde_name() {
        fn check<T>(all: &[T], name: fn(&T) -> &'static str)
        where
            T: std::str::FromStr<Err = super::UnknownName>
                + serde::Serialize
                + PartialEq
                + std::fmt::Debug,
        {
            for v in all {
                assert_eq!(&name(v).parse::<T>().unwrap(), v);
                assert_eq!(
                    serde_json::to_string(v).unwrap(),
                    format!("\"{}\"", name(v))
                );
            }
            let e = "no_such".parse::<T>().unwrap_err();
            assert_eq!(e.allowed, all.iter().map(name).collect::<Vec<_>>());
        }
        check(&ScenarioKind::ALL, |v| v.name());
        check(&HumanPolicyKind::ALL, |v| v.name());
        check(&Kinematics::ALL, |v| v.name());
        check(&Phase::ALL, |v| v.name());
        let e = "spiral".parse::<ScenarioKind>().unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown scenario `spiral`: allowed circle_crossing, square_crossing, mixed"
        );
    }
}
