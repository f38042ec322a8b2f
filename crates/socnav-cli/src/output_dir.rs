//! The output directory of a command that writes a set of result files (`eval`): new or
//! empty, or cleared with `--force`, so no file of an earlier run (an old render, a
//! metrics file of other cases) ever sits beside the new results.

use anyhow::{Context, Result, bail};
use std::path::Path;

/// Makes `dir` an empty directory: creates it, or clears it when it holds files and
/// `force` is given; refuses a non-empty one otherwise.
pub fn prepare(dir: &Path, force: bool) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        bail!("--output {} exists and is not a directory", dir.display());
    }
    let non_empty = dir.is_dir()
        && std::fs::read_dir(dir)
            .with_context(|| format!("reading {}", dir.display()))?
            .next()
            .is_some();
    if non_empty {
        if !force {
            bail!(
                "--output {} is not empty: its files would sit beside the new results; give \
                 --force to replace its contents, or choose another --output",
                dir.display()
            );
        }
        std::fs::remove_dir_all(dir).with_context(|| format!("clearing {}", dir.display()))?;
    }
    std::fs::create_dir_all(dir)
        .with_context(|| format!("creating output directory {}", dir.display()))
}
