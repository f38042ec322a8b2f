//! What keeps a run directory whole across kills and resumes: its identity (the
//! configuration and environment it was started with and a hash of its records, stored in
//! every checkpoint and checked before a resume touches a file), the writer's lock
//! (`train.lock`: two processes never train into one directory), and the removal of the
//! temporary files a killed atomic write leaves behind.
//!
//! A resume that finds a mismatch refuses with a message that says what differs; nothing in
//! the directory has been changed by then.

use crate::train_error::TrainError;
use serde::{Deserialize, Serialize};
use socnav_records::names::run;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::Read;
use std::path::Path;

/// The lock file of a run directory.
pub const LOCK_FILE: &str = socnav_records::names::run::LOCK;

/// What a checkpoint records of the run it belongs to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunIdentity {
    /// The training configuration (TOML) the run was started with (`rl.episodes` aside,
    /// which `--extend-to` raises).
    pub config: String,
    /// The environment configuration (TOML).
    pub env: String,
    /// FNV-1a 64 of the first `csv_bytes` of `train.csv` (16 hex digits).
    pub csv_fnv: String,
    /// FNV-1a 64 of the first `log_bytes` of `train.log`.
    pub log_fnv: String,
}

/// FNV-1a, 64 bits: a fast, stable fingerprint of a byte stream (not a cryptographic hash:
/// it tells a run's own records from another run's, not from a forger's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fnv64(u64);

impl Default for Fnv64 {
    fn default() -> Self {
        Fnv64(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv64 {
    /// Feeds bytes.
    pub fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// The hash of `bytes`.
    pub fn of(bytes: &[u8]) -> Self {
        let mut h = Fnv64::default();
        h.update(bytes);
        h
    }

    /// The digest as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// Refuses a file shorter than `bytes` (its records were cut or replaced since the
/// checkpoint that recorded that length).
pub fn check_len(path: &Path, bytes: u64) -> Result<(), TrainError> {
    let name = path.display();
    let len = std::fs::metadata(path).map(|m| m.len()).map_err(|e| {
        TrainError::Resume(format!(
            "{name}: {e} (the checkpoint recorded {bytes} bytes of it)"
        ))
    })?;
    if len < bytes {
        return Err(TrainError::Resume(format!(
            "{name} is {len} bytes, but the checkpoint was taken when it held {bytes}: the \
             run's records were cut or replaced, and resuming would lose rows or pad the file; \
             restore the file, or start a new run in another --output"
        )));
    }
    Ok(())
}

/// The FNV-1a hash of the first `bytes` bytes of `path`; refuses a file shorter than that
/// ([`check_len`]).
pub fn prefix_hash(path: &Path, bytes: u64) -> Result<Fnv64, TrainError> {
    check_len(path, bytes)?;
    let resume = TrainError::Resume;
    let name = path.display();
    let mut f = File::open(path).map_err(|e| resume(format!("{name}: {e}")))?;
    let mut hash = Fnv64::default();
    let mut left = bytes;
    let mut buf = vec![0u8; 1 << 16];
    while left > 0 {
        let n = (buf.len() as u64).min(left) as usize;
        f.read_exact(&mut buf[..n])
            .map_err(|e| resume(format!("{name}: {e}")))?;
        hash.update(&buf[..n]);
        left -= n as u64;
    }
    Ok(hash)
}

/// The TOML documents as dotted key -> value text, for comparing two configurations.
fn flatten(text: &str) -> BTreeMap<String, String> {
    fn walk(prefix: &str, v: &toml::Value, out: &mut BTreeMap<String, String>) {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&key, v, out);
                }
            }
            other => {
                out.insert(prefix.to_string(), other.to_string());
            }
        }
    }
    let mut out = BTreeMap::new();
    match text.parse::<toml::Table>() {
        Ok(t) => walk("", &toml::Value::Table(t), &mut out),
        Err(_) => {
            out.insert("(unparsable)".into(), text.to_string());
        }
    }
    out
}

/// The keys whose values differ between two TOML documents (`ignore` left out), each as
/// `key: recorded -> now`, values cut to 60 characters.
pub fn toml_differences(recorded: &str, now: &str, ignore: &[&str]) -> Vec<String> {
    let (a, b) = (flatten(recorded), flatten(now));
    let short = |v: Option<&String>| match v {
        None => "(absent)".to_string(),
        Some(s) if s.chars().count() > 60 => {
            format!("{}...", s.chars().take(57).collect::<String>())
        }
        Some(s) => s.clone(),
    };
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter(|k| !ignore.contains(&k.as_str()) && a.get(*k) != b.get(*k))
        .map(|k| format!("{k}: {} -> {}", short(a.get(k)), short(b.get(k))))
        .collect()
}

/// Refuses a resume whose configuration is not the one the checkpoint was written with.
pub(crate) fn check_configs(
    identity: &RunIdentity,
    config_now: &str,
    env_now: &str,
) -> Result<(), TrainError> {
    let mut found = Vec::new();
    for (file, recorded, now, ignore) in [
        (
            run::CONFIG_TOML,
            &identity.config,
            config_now,
            &["rl.episodes"][..],
        ),
        (run::ENV_TOML, &identity.env, env_now, &[][..]),
    ] {
        let diff = toml_differences(recorded, now, ignore);
        if !diff.is_empty() {
            let shown: Vec<&String> = diff.iter().take(8).collect();
            let more = diff.len().saturating_sub(shown.len());
            found.push(format!(
                "{file} differs from the checkpoint's in {}{} (checkpoint -> now)",
                shown
                    .iter()
                    .map(|s| s.as_str())
                    .collect::<Vec<_>>()
                    .join("; "),
                if more > 0 {
                    format!(" and {more} more")
                } else {
                    String::new()
                }
            ));
        }
    }
    if found.is_empty() {
        Ok(())
    } else {
        Err(TrainError::Resume(format!(
            "{}: the checkpoint belongs to another run, or the run's files were edited since; \
             restore them, or start a new run in another --output (only --extend-to changes a \
             resumed run)",
            found.join("; ")
        )))
    }
}

/// The exclusive writer's lock of a run directory, held while the value lives (the OS
/// releases it when the process dies, so a killed run never leaves a stale lock).
#[derive(Debug)]
pub struct RunLock {
    _file: File,
}

impl RunLock {
    /// Takes the lock of `dir` (which must exist), or refuses if another process holds it.
    /// Then removes the temporary files a killed write left in `dir` and `dir/test`.
    pub fn acquire(dir: &Path) -> Result<RunLock, TrainError> {
        let path = dir.join(LOCK_FILE);
        let io = |e: std::io::Error| TrainError::Io {
            what: format!("opening {}", path.display()),
            source: e,
        };
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(&path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                return Err(TrainError::Locked {
                    dir: dir.display().to_string(),
                    holder: if holder.is_empty() {
                        "another process".into()
                    } else {
                        format!("process {holder}")
                    },
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
        }
        use std::io::{Seek, Write};
        file.set_len(0).map_err(io)?;
        file.seek(std::io::SeekFrom::Start(0)).map_err(io)?;
        write!(file, "{}", std::process::id()).map_err(io)?;
        remove_temp_files(dir);
        remove_temp_files(&dir.join(socnav_records::names::run::TEST_DIR));
        Ok(RunLock { _file: file })
    }
}

pub use socnav_records::remove_temp_files;

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("socnav-guard-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn fnv64_matches_the_published_test_vectors() {
        let h = |s: &str| {
            let mut f = Fnv64::default();
            f.update(s.as_bytes());
            f.hex()
        };
        assert_eq!(h(""), "cbf29ce484222325");
        assert_eq!(h("a"), "af63dc4c8601ec8c");
        assert_eq!(h("foobar"), "85944171f73967e8");
    }

    #[test]
    fn prefix_hash_refuses_a_file_shorter_than_recorded_and_hashes_only_the_prefix() {
        let d = temp("prefix");
        let p = d.join(socnav_records::names::run::TRAIN_CSV);
        std::fs::write(&p, "header\nrow1\nrow2\n").unwrap();
        let mut want = Fnv64::default();
        want.update(b"header\n");
        assert_eq!(prefix_hash(&p, 7).unwrap(), want);
        let e = prefix_hash(&p, 1000).unwrap_err().to_string();
        assert!(e.contains("is 17 bytes") && e.contains("held 1000"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn toml_differences_name_each_changed_key_and_skip_ignored_ones() {
        let a = "[sim]\nhuman_num = 5\n[rl]\nepisodes = 10\n";
        let b = "[sim]\nhuman_num = 10\n[rl]\nepisodes = 20\n[new]\nx = 1\n";
        let d = toml_differences(a, b, &["rl.episodes"]);
        assert_eq!(d, vec!["new.x: (absent) -> 1", "sim.human_num: 5 -> 10"]);
        assert!(toml_differences(a, a, &[]).is_empty());
    }

    #[test]
    fn a_second_lock_on_one_directory_is_refused_until_the_first_is_dropped() {
        let d = temp("lock");
        std::fs::write(d.join(".model.safetensors.123.tmp"), b"half").unwrap();
        std::fs::write(d.join("keep.tmp"), b"not ours").unwrap();
        let first = RunLock::acquire(&d).unwrap();
        assert!(!d.join(".model.safetensors.123.tmp").exists());
        assert!(d.join("keep.tmp").exists());
        let e = RunLock::acquire(&d).unwrap_err().to_string();
        assert!(
            e.contains("is in use") && e.contains(&std::process::id().to_string()),
            "{e}"
        );
        drop(first);
        RunLock::acquire(&d).unwrap();
        std::fs::remove_dir_all(&d).unwrap();
    }
}
