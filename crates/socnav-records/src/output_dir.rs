//! The output directory of a job that writes a set of result files (an evaluation): new or
//! empty, or cleared when forced, so no file of an earlier run (an old render, a metrics
//! file of other cases) ever sits beside the new results. [`check_output_dir`] says
//! whether a directory may be used without touching it (a front end checks before it
//! loads models, so a refused job leaves the directory alone); [`prepare_output_dir`]
//! makes it an empty directory.

use std::path::{Path, PathBuf};

/// Why an output directory cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OutputDirError {
    /// The path exists and is a file (or anything but a directory).
    #[error("{} exists and is not a directory", path.display())]
    NotADirectory {
        /// The output path.
        path: PathBuf,
    },
    /// The directory holds files and clearing it was not asked for.
    #[error(
        "{} is not empty: its files would sit beside the new results (give a new or empty \
         directory, or force to replace its contents)",
        path.display()
    )]
    NotEmpty {
        /// The output directory.
        path: PathBuf,
    },
    /// Reading, clearing or creating the directory failed.
    #[error("{doing} {}: {source}", path.display())]
    Io {
        /// What was being done: `reading`, `clearing` or `creating output directory`.
        doing: &'static str,
        /// The output directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// Whether `dir` holds at least one entry (false when it does not exist).
fn is_non_empty(dir: &Path) -> Result<bool, OutputDirError> {
    if !dir.is_dir() {
        return Ok(false);
    }
    let mut entries = std::fs::read_dir(dir).map_err(|source| OutputDirError::Io {
        doing: "reading",
        path: dir.to_path_buf(),
        source,
    })?;
    Ok(entries.next().is_some())
}

/// Checks, without changing anything, that `dir` may become the output directory: it does
/// not exist, is an empty directory, or is a non-empty directory and `force` is given.
pub fn check_output_dir(dir: &Path, force: bool) -> Result<(), OutputDirError> {
    if dir.exists() && !dir.is_dir() {
        return Err(OutputDirError::NotADirectory {
            path: dir.to_path_buf(),
        });
    }
    if !force && is_non_empty(dir)? {
        return Err(OutputDirError::NotEmpty {
            path: dir.to_path_buf(),
        });
    }
    Ok(())
}

/// Makes `dir` an empty directory: creates it, or clears it when it holds files and
/// `force` is given; refuses a non-empty one otherwise ([`check_output_dir`]'s rule).
pub fn prepare_output_dir(dir: &Path, force: bool) -> Result<(), OutputDirError> {
    check_output_dir(dir, force)?;
    let io = |doing: &'static str| {
        move |source| OutputDirError::Io {
            doing,
            path: dir.to_path_buf(),
            source,
        }
    };
    if is_non_empty(dir)? {
        std::fs::remove_dir_all(dir).map_err(io("clearing"))?;
    }
    std::fs::create_dir_all(dir).map_err(io("creating output directory"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let p = std::env::temp_dir().join(format!(
            "socnav-records-outdir-{name}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&p);
        let _ = std::fs::remove_file(&p);
        p
    }

    #[test]
    fn a_new_directory_is_created_and_an_empty_one_kept() {
        let dir = temp("new");
        check_output_dir(&dir, false).unwrap();
        assert!(!dir.exists(), "the check changes nothing");
        prepare_output_dir(&dir, false).unwrap();
        assert!(dir.is_dir());
        prepare_output_dir(&dir, false).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_non_empty_directory_is_refused_unless_forced_then_cleared() {
        let dir = temp("used");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("old.gif"), b"GIF89a").unwrap();
        let e = prepare_output_dir(&dir, false).unwrap_err();
        assert!(matches!(e, OutputDirError::NotEmpty { .. }), "{e}");
        assert!(e.to_string().contains("is not empty"), "{e}");
        assert!(dir.join("old.gif").exists(), "a refusal leaves it alone");
        check_output_dir(&dir, true).unwrap();
        assert!(dir.join("old.gif").exists(), "the check changes nothing");
        prepare_output_dir(&dir, true).unwrap();
        assert!(dir.is_dir() && !dir.join("old.gif").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_file_is_not_a_directory_even_when_forced() {
        let path = temp("file");
        std::fs::write(&path, b"x").unwrap();
        let e = prepare_output_dir(&path, true).unwrap_err();
        assert!(matches!(e, OutputDirError::NotADirectory { .. }), "{e}");
        assert!(e.to_string().ends_with("exists and is not a directory"));
        std::fs::remove_file(&path).unwrap();
    }
}
