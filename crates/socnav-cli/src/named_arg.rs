//! Flags whose values are a library enum's names: clap lists them (in `--help` and in the
//! error for a wrong one) and parses them with the enum's own `FromStr`, so the binary
//! keeps no mirror enums and accepts exactly the spellings the config files use.

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use socnav_sim::Named;

/// The value parser of a flag taking one of `T`'s names.
pub fn named<T: Named + Clone + Send + Sync>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(T::all().iter().map(|v| PossibleValue::new(v.name_of())))
        .try_map(|s| s.parse::<T>())
}
