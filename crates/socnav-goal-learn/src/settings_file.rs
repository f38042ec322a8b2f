//! Reading a training settings file ([`read_settings`]): TOML, or JSON when the name
//! ends in `.json`, into any of the settings types ([`SlConfig`](crate::SlConfig),
//! [`DqnConfig`](crate::DqnConfig), [`DaggerSettings`](crate::DaggerSettings)); no file
//! gives the defaults. Every error names the file, and the parser's message names the line
//! and the field. Its own module so that every front end reads settings the same way.

use serde::de::DeserializeOwned;
use std::path::Path;

/// A settings file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    /// The file could not be read.
    #[error("reading {path}: {error}")]
    Read {
        /// The file.
        path: String,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The file is not valid TOML / JSON or has a field the settings do not know.
    #[error("{path}: settings: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message (it names the line and the field).
        message: String,
    },
}

/// The settings in `path` (every field optional: the rest are the defaults), or the
/// defaults without a file. Not checked: the caller applies its overrides and validates.
pub fn read_settings<T: DeserializeOwned + Default>(
    path: Option<&Path>,
) -> Result<T, SettingsError> {
    path.map_or_else(|| Ok(T::default()), read_file)
}

/// The contents of the settings file `path` (TOML, or JSON when the name ends in
/// `.json`), for types with required fields too (a recipe names its policy).
pub fn read_file<T: DeserializeOwned>(p: &Path) -> Result<T, SettingsError> {
    let text = std::fs::read_to_string(p).map_err(|error| SettingsError::Read {
        path: p.display().to_string(),
        error,
    })?;
    let parse = |message: String| SettingsError::Parse {
        path: p.display().to_string(),
        message,
    };
    if p.extension().is_some_and(|e| e == "json") {
        serde_json::from_str(&text).map_err(|e| parse(e.to_string()))
    } else {
        toml::from_str(&text).map_err(|e| parse(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DaggerSettings, SlConfig};

    fn temp(name: &str, text: &str) -> std::path::PathBuf {
        let p = std::env::temp_dir().join(format!(
            "socnav-goal-learn-settings-{}-{name}",
            std::process::id()
        ));
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn toml_and_json_files_load_and_errors_name_the_file_and_field() {
        assert_eq!(
            read_settings::<SlConfig>(None).unwrap(),
            SlConfig::default()
        );
        let t = temp("sl.toml", "epochs = 3\n");
        assert_eq!(read_settings::<SlConfig>(Some(&t)).unwrap().epochs, 3);
        let j = temp("sl.json", "{\"epochs\": 4}");
        assert_eq!(read_settings::<SlConfig>(Some(&j)).unwrap().epochs, 4);
        let bad = temp("bad.toml", "dagger_round = 3\n");
        let e = read_settings::<DaggerSettings>(Some(&bad))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(&format!("{}: settings: ", bad.display()))
                && e.contains("unknown field `dagger_round`"),
            "{e}"
        );
        let missing = std::env::temp_dir().join("socnav-goal-learn-no-such-settings.toml");
        let e = read_settings::<SlConfig>(Some(&missing))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(&format!("reading {}", missing.display())),
            "{e}"
        );
        for p in [t, j, bad] {
            let _ = std::fs::remove_file(p);
        }
    }
}
