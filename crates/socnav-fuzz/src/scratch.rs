//! Per-thread scratch folders under `std::env::temp_dir()`: loaders that only take a path
//! get the fuzzed bytes through a file written here. One folder per thread (the property
//! tests run targets on many threads at once), removed when the thread ends.

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static NEXT: AtomicU64 = AtomicU64::new(0);

/// A folder that is removed when dropped.
#[derive(Debug)]
pub struct Scratch {
    dir: PathBuf,
}

impl Scratch {
    /// A fresh folder `socnav-fuzz-<pid>-<n>` in the system's temp folder.
    pub fn new() -> std::io::Result<Self> {
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("socnav-fuzz-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir)?;
        Ok(Self { dir })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

thread_local! {
    static SCRATCH: RefCell<Option<Scratch>> = const { RefCell::new(None) };
}

/// This thread's scratch folder (created on first use).
pub fn thread_dir() -> PathBuf {
    SCRATCH.with(|s| {
        let mut s = s.borrow_mut();
        if s.is_none() {
            *s = Some(Scratch::new().expect("creating a scratch folder in the temp folder"));
        }
        s.as_ref()
            .map(|s| s.dir().to_path_buf())
            .unwrap_or_default()
    })
}

/// Writes `bytes` to `name` inside this thread's scratch folder (sub-folders created) and
/// returns the path.
pub fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let path = thread_dir().join(name);
    if let Some(parent) = path.parent() {
        let _ = std::fs::create_dir_all(parent);
    }
    std::fs::write(&path, bytes).expect("writing a scratch file");
    path
}

/// A fresh, empty sub-folder `name` of this thread's scratch folder.
pub fn fresh_dir(name: &str) -> PathBuf {
    let dir = thread_dir().join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("creating a scratch sub-folder");
    dir
}
