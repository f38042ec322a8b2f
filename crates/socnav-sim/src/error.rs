//! Error types of the simulator crate: configuration errors (named field, allowed range)
//! and scenario-sampling errors. Step functions are infallible; errors only arise at load
//! and at reset.

use std::path::Path;

/// A configuration that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is larger than any configuration ([`MAX_CONFIG_BYTES`]).
    #[error(
        "config file {path} is {bytes} bytes; a config file is at most {MAX_CONFIG_BYTES} bytes"
    )]
    TooLarge {
        /// The file.
        path: String,
        /// Its size.
        bytes: u64,
    },
    /// The text is not valid TOML for this schema (unknown key, wrong type, ...).
    #[error("not a valid config: {message}")]
    Parse {
        /// The parser's message, naming the key and line.
        message: String,
    },
    /// A value is outside its allowed range.
    #[error("invalid config value for `{field}`: {value} (allowed: {allowed})")]
    OutOfRange {
        /// Dotted field name, e.g. `env.time_step`.
        field: String,
        /// The offending value as written.
        value: String,
        /// The allowed range in words.
        allowed: String,
    },
    /// An error inside a named file.
    #[error("{path}: {inner}")]
    InFile {
        /// The file.
        path: String,
        /// What is wrong in it.
        inner: Box<ConfigError>,
    },
}

impl ConfigError {
    /// Attaches the file name to the error.
    pub fn in_file(self, path: &Path) -> Self {
        ConfigError::InFile {
            path: path.display().to_string(),
            inner: Box::new(self),
        }
    }
}

/// The largest configuration file read (1 MiB): every real config is a few KiB, and a
/// parser's message quotes the offending line, so a bound keeps errors readable.
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// Reads a configuration file of at most [`MAX_CONFIG_BYTES`] as UTF-8 text.
pub fn read_config_text(path: &Path) -> Result<String, ConfigError> {
    let io = |source| ConfigError::Io {
        path: path.display().to_string(),
        source,
    };
    let file = socnav_records::open_regular(path).map_err(io)?;
    let bytes = file.metadata().map_err(io)?.len();
    if bytes > MAX_CONFIG_BYTES {
        return Err(ConfigError::TooLarge {
            path: path.display().to_string(),
            bytes,
        });
    }
    socnav_records::read_bounded(file, MAX_CONFIG_BYTES)
        .and_then(socnav_records::utf8)
        .map_err(io)
}

/// A parser's message with every line cut to 200 characters (a value quoted in it may be
/// megabytes long) and at most 20 lines.
pub fn shorten_message(message: &str) -> String {
    const LINE: usize = 200;
    let mut out = String::new();
    for (i, line) in message.lines().enumerate() {
        if i == 20 {
            out.push_str("...\n");
            break;
        }
        let mut cut = line.len().min(LINE);
        while !line.is_char_boundary(cut) {
            cut -= 1;
        }
        out.push_str(&line[..cut]);
        if cut < line.len() {
            out.push_str(&format!("... ({} more bytes)", line.len() - cut));
        }
        out.push('\n');
    }
    out.truncate(out.trim_end().len());
    out
}

/// A scene that could not be sampled.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// Rejection sampling found no free place within the attempt budget.
    #[error(
        "{scenario}: no collision-free {what} for human {human} after {attempts} draws \
         (the scene is too crowded: lower sim.human_num, enlarge sim.circle_radius / sim.square_width, \
         or raise env.max_sampling_attempts)"
    )]
    Crowded {
        /// Scenario name.
        scenario: &'static str,
        /// Index of the human being placed.
        human: usize,
        /// "start" or "goal".
        what: &'static str,
        /// Draws made.
        attempts: u32,
    },
    /// A case index outside the phase's case range.
    #[error("case {case} is out of range for phase {phase} (allowed: 0..{size})")]
    CaseOutOfRange {
        /// Phase name.
        phase: &'static str,
        /// Requested case.
        case: u64,
        /// Number of cases of the phase.
        size: u64,
    },
}
