//! The one atomic writer: `path` is written through a hidden temporary file in the same
//! folder (a rename within one file system is atomic), synced, then renamed, so a reader
//! never sees a half-written file and a killed process leaves the old file intact. What a
//! killed write leaves behind (`.NAME.PID.tmp`) is removed by [`remove_temp_files`].

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary file [`write_atomic`] writes before renaming it to `path`: a hidden file
/// in the same folder named after `path` and this process, so two processes writing the
/// same file do not share one. Writers that produce the file some other way (an external
/// encoder) use it for the same guarantee.
pub fn temp_path(path: &Path) -> PathBuf {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    dir.join(format!(".{name}.{}.tmp", std::process::id()))
}

/// Whether `name` is a [`temp_path`] file name (`.NAME.PID.tmp`).
pub fn is_temp_file_name(name: &str) -> bool {
    name.starts_with('.')
        && name
            .strip_suffix(".tmp")
            .and_then(|stem| stem.rsplit_once('.'))
            .is_some_and(|(_, pid)| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
}

/// A file being written atomically, for writers that stream (a demonstration recorder
/// appending episodes): everything goes to [`temp_path`], and [`AtomicFile::commit`]
/// flushes, syncs and renames it into place. Dropped uncommitted, the temporary file is
/// removed and `path` is left as it was.
#[derive(Debug)]
pub struct AtomicFile {
    out: Option<BufWriter<std::fs::File>>,
    tmp: PathBuf,
    path: PathBuf,
}

impl AtomicFile {
    /// Starts writing `path` (nothing appears there until [`AtomicFile::commit`]).
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let tmp = temp_path(path);
        let file = std::fs::File::create(&tmp)?;
        Ok(Self {
            out: Some(BufWriter::new(file)),
            tmp,
            path: path.to_path_buf(),
        })
    }

    /// The file it will become.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes, syncs and renames the temporary file to the path.
    pub fn commit(mut self) -> std::io::Result<()> {
        let out = self.out.take().expect("an uncommitted file has its writer");
        let result = (|| {
            let file = out.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            std::fs::rename(&self.tmp, &self.path)
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        result
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.as_mut().expect("uncommitted").write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.as_mut().expect("uncommitted").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `path` atomically with what `write` writes (buffered), through an
/// [`AtomicFile`].
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let mut file = AtomicFile::create(path)?;
    write(&mut file)?;
    file.commit()
}

/// Removes the temporary files of interrupted atomic writes in `dir` (not recursively);
/// returns how many. Call it only while no other process writes into `dir` (a run's
/// lock held).
pub fn remove_temp_files(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if is_temp_file_name(&name)
            && e.file_type().is_ok_and(|t| t.is_file())
            && std::fs::remove_file(e.path()).is_ok()
        {
            removed += 1;
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_streamed_file_appears_only_on_commit_and_a_dropped_one_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("socnav-atomic-stream-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("demos.jsonl");
        std::fs::write(&path, "old\n").unwrap();
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"new\n").unwrap();
        f.flush().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old\n");
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new\n");
        let mut g = AtomicFile::create(&path).unwrap();
        g.write_all(b"half").unwrap();
        drop(g);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new\n");
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            1,
            "no temporary file left"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn temp_files_are_hidden_siblings_named_after_the_file_and_process() {
        let tmp = temp_path(Path::new("runs/a/metrics.json"));
        assert_eq!(tmp.parent(), Some(Path::new("runs/a")));
        let name = tmp.file_name().unwrap().to_string_lossy().into_owned();
        assert_eq!(name, format!(".metrics.json.{}.tmp", std::process::id()));
        assert!(is_temp_file_name(&name));
        assert!(!is_temp_file_name("keep.tmp"));
        assert!(!is_temp_file_name(".hidden.tmp"));
        assert!(!is_temp_file_name(".a.b.x1.tmp"));
        assert_eq!(temp_path(Path::new("x.csv")).parent(), Some(Path::new(".")));
    }

    #[test]
    fn write_atomic_replaces_the_file_and_a_failed_write_keeps_the_old_one() {
        let dir = std::env::temp_dir().join(format!("socnav-records-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.txt");
        write_atomic(&path, |w| w.write_all(b"one")).unwrap();
        write_atomic(&path, |w| w.write_all(b"two")).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let failed = write_atomic(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("killed"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        std::fs::write(dir.join(".f.txt.999.tmp"), b"left by a kill").unwrap();
        assert_eq!(remove_temp_files(&dir), 1);
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("f.txt")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
