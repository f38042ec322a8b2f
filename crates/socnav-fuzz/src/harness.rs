//! Running one input safely: the target runs on a worker thread (8 MiB stack, like a
//! main thread) under `std::panic::catch_unwind`, a quiet panic hook records the panic's
//! message and location, and the caller waits at most a time bound. A panic or an input
//! that outlives the bound is a finding, saved as `DIR/<target>/crash-<hash>` or
//! `hang-<hash>` with a one-line description beside it (`.txt`). A hung thread cannot be
//! killed, so after a hang the caller reports and stops. The property tests use
//! [`run_bounded`] (a thread per input); the fuzzer runs inputs inline under a
//! [`Watchdog`].

use crate::targets::{Parsed, Target};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::{Arc, Mutex, Once};
use std::time::{Duration, Instant};

/// Stack of the threads inputs run on (what a main thread gets on Linux).
pub const STACK_BYTES: usize = 8 << 20;

/// What one input did.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// The parser returned.
    Returned {
        /// Ok or Err.
        parsed: Parsed,
        /// How long it took.
        elapsed: Duration,
    },
    /// The parser panicked.
    Panicked {
        /// `message at file:line:col`.
        message: String,
        /// How long it ran.
        elapsed: Duration,
    },
    /// The parser had not returned after `bound`.
    Hung {
        /// The bound it outlived.
        bound: Duration,
    },
}

impl Verdict {
    /// A panic or a hang.
    pub fn is_finding(&self) -> bool {
        !matches!(self, Verdict::Returned { .. })
    }

    /// One line saying what happened.
    pub fn describe(&self) -> String {
        match self {
            Verdict::Returned { parsed, elapsed } => {
                format!("returned {parsed:?} in {:.3} s", elapsed.as_secs_f64())
            }
            Verdict::Panicked { message, elapsed } => {
                format!("panicked after {:.3} s: {message}", elapsed.as_secs_f64())
            }
            Verdict::Hung { bound } => {
                format!("still running after {:.3} s (hang)", bound.as_secs_f64())
            }
        }
    }

    /// Where a panic happened (`file:line:col`), for grouping findings.
    pub fn location(&self) -> String {
        match self {
            Verdict::Panicked { message, .. } => message
                .rsplit_once(" at ")
                .map_or_else(|| message.clone(), |(_, loc)| loc.to_string()),
            Verdict::Hung { .. } => "hang".into(),
            Verdict::Returned { .. } => String::new(),
        }
    }
}

thread_local! {
    static CAPTURE: RefCell<Option<Option<String>>> = const { RefCell::new(None) };
}

/// Installs (once) a panic hook that, on threads running fuzz inputs, records the message
/// and location instead of printing them; other threads keep the default report.
pub fn install_panic_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let captured = CAPTURE.with(|c| {
                let mut c = c.borrow_mut();
                match c.as_mut() {
                    Some(slot) => {
                        let payload = info.payload();
                        let msg = payload
                            .downcast_ref::<&str>()
                            .map(|s| s.to_string())
                            .or_else(|| payload.downcast_ref::<String>().cloned())
                            .unwrap_or_else(|| "<non-string panic payload>".into());
                        let loc = info
                            .location()
                            .map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column()))
                            .unwrap_or_else(|| "<unknown location>".into());
                        *slot = Some(format!("{} at {loc}", msg.replace('\n', " ")));
                        true
                    }
                    None => false,
                }
            });
            if !captured {
                default(info);
            }
        }));
    });
}

/// Runs `target` on `input` on the current thread under `catch_unwind` (the hook must be
/// installed; a hang is not bounded here).
pub fn run_caught(target: &Target, input: &[u8]) -> Verdict {
    install_panic_hook();
    CAPTURE.with(|c| *c.borrow_mut() = Some(None));
    let start = Instant::now();
    let run = target.run;
    let result = std::panic::catch_unwind(|| run(input));
    let elapsed = start.elapsed();
    let captured = CAPTURE.with(|c| c.borrow_mut().take().flatten());
    match result {
        Ok(parsed) => Verdict::Returned { parsed, elapsed },
        Err(_) => Verdict::Panicked {
            message: captured.unwrap_or_else(|| "<panic without a message>".into()),
            elapsed,
        },
    }
}

/// Runs one input on a fresh thread and waits at most `bound` (the property tests: every
/// case its own thread, so a hang fails that case instead of blocking the binary).
pub fn run_bounded(target: &Target, input: &[u8], bound: Duration) -> Verdict {
    let (tx, rx) = mpsc::channel();
    let t = *target;
    let bytes = input.to_vec();
    let spawned = std::thread::Builder::new()
        .name(format!("fuzz-{}", target.name))
        .stack_size(STACK_BYTES)
        .spawn(move || {
            let _ = tx.send(run_caught(&t, &bytes));
        });
    if spawned.is_err() {
        return run_caught(target, input);
    }
    match rx.recv_timeout(bound) {
        Ok(v) => v,
        Err(_) => Verdict::Hung { bound },
    }
}

/// What the fuzzer's main thread is running, for the watchdog.
#[derive(Debug, Default)]
struct InFlight {
    job: Option<(Target, Arc<Vec<u8>>, String, Instant)>,
}

/// A watchdog for inputs run inline on the calling thread (no thread hand-off per input,
/// which on a loaded machine costs more than most parses): a second thread looks every
/// few milliseconds, and when an input has run longer than the bound it saves it as a
/// hang finding, reports it and ends the process with status 1 (the stuck thread cannot be
/// killed).
#[derive(Debug, Clone)]
pub struct Watchdog {
    state: Arc<Mutex<InFlight>>,
}

impl Watchdog {
    /// Starts the watchdog thread; findings go under `out`.
    pub fn start(bound: Duration, out: PathBuf) -> std::io::Result<Self> {
        let state = Arc::new(Mutex::new(InFlight::default()));
        let watched = Arc::clone(&state);
        let tick = (bound / 8).clamp(Duration::from_millis(1), Duration::from_millis(50));
        std::thread::Builder::new()
            .name("fuzz-watchdog".into())
            .spawn(move || {
                loop {
                    std::thread::sleep(tick);
                    let hung = {
                        let s = watched.lock().unwrap_or_else(|e| e.into_inner());
                        s.job
                            .as_ref()
                            .filter(|(.., started)| started.elapsed() > bound)
                            .cloned()
                    };
                    if let Some((t, input, origin, _)) = hung {
                        let v = Verdict::Hung { bound };
                        match save_finding(&out, &t, &v, &input, &origin) {
                            Ok(p) => {
                                eprintln!("FINDING {}: {} -> {}", t.name, v.describe(), p.display())
                            }
                            Err(e) => {
                                eprintln!("FINDING {} (not saved: {e}): {}", t.name, v.describe())
                            }
                        }
                        eprintln!("stopping: a hung input cannot be interrupted");
                        std::process::exit(1);
                    }
                }
            })?;
        Ok(Self { state })
    }

    /// Runs one input on this thread under `catch_unwind`, watched.
    pub fn run(&self, target: &Target, input: Arc<Vec<u8>>, origin: String) -> Verdict {
        self.set(Some((*target, Arc::clone(&input), origin, Instant::now())));
        let v = run_caught(target, &input);
        self.set(None);
        v
    }

    fn set(&self, job: Option<(Target, Arc<Vec<u8>>, String, Instant)>) {
        self.state.lock().unwrap_or_else(|e| e.into_inner()).job = job;
    }
}

/// Saves a finding's input as `dir/<target>/<crash|hang>-<hash>` and its one-line
/// description as the same name with `.txt`; returns the input's path.
pub fn save_finding(
    dir: &Path,
    target: &Target,
    verdict: &Verdict,
    input: &[u8],
    origin: &str,
) -> std::io::Result<PathBuf> {
    let kind = match verdict {
        Verdict::Hung { .. } => "hang",
        _ => "crash",
    };
    let folder = dir.join(target.name);
    std::fs::create_dir_all(&folder)?;
    let name = format!("{kind}-{:016x}", crate::rng::fnv1a(input));
    let path = folder.join(&name);
    std::fs::write(&path, input)?;
    let line = format!(
        "{} ({}): {} [{} bytes, from {origin}]\n",
        target.name,
        target.function,
        verdict.describe(),
        input.len()
    );
    std::fs::write(folder.join(format!("{name}.txt")), line)?;
    Ok(path)
}
