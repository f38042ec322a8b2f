//! [`TrainConfigError`], why a training configuration (or its `[reward]` section) cannot be
//! used: its own module so that `train_config` and `reward_config` both use it without
//! importing each other in a circle.

/// A configuration that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum TrainConfigError {
    /// The file could not be read.
    #[error("cannot read train config {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// Not valid TOML for the schema (unknown key, wrong type).
    #[error("not a valid train config: {0}")]
    Parse(String),
    /// The file is larger than any configuration (1 MiB).
    #[error("train config {path} is {bytes} bytes; a config file is at most {max} bytes", max = socnav_sim::MAX_CONFIG_BYTES)]
    TooLarge {
        /// The file.
        path: String,
        /// Its size.
        bytes: u64,
    },
    /// An error inside a named file.
    #[error("{path}: {inner}")]
    InFile {
        /// The file.
        path: String,
        /// What is wrong in it.
        inner: Box<TrainConfigError>,
    },
    /// An override that the run's reward source would not use (weights without the
    /// weighted reward, an order without the predictor).
    #[error(
        "{field} is used by the {needs} reward only, and this run trains on {trains_on}: set \
         reward.source = \"{needs}\", or drop {field}"
    )]
    UnusedOverride {
        /// The overridden field (`reward.weights`, `reward.order`).
        field: &'static str,
        /// The reward source the run trains on.
        trains_on: &'static str,
        /// The source that would use it.
        needs: &'static str,
    },
    /// A value out of range.
    #[error("invalid train config value for `{field}`: {value} (allowed: {allowed})")]
    OutOfRange {
        /// Dotted field name.
        field: String,
        /// The value.
        value: String,
        /// The allowed range.
        allowed: String,
    },
}
