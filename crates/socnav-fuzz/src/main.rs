//! `socnav-fuzz`: runs the fuzz targets for a fixed time each and saves findings.
//!
//! ```text
//! socnav-fuzz [--target NAME|all] [--seconds N] [--seed S] [--out DIR] [--bound SECONDS]
//! socnav-fuzz --replay FILE --target NAME [--bound SECONDS]
//! socnav-fuzz --list
//! ```
//!
//! Each target first runs its seed corpus as is, then generated inputs until its time is
//! up. A panic is saved to `DIR/<target>/crash-<hash>` (one input per distinct panic
//! location) and the run goes on; an input still running after the bound is saved as
//! `hang-<hash>` by the watchdog, which then ends the process with status 1 (the thread
//! cannot be killed; one that returned late is saved the same way and the run goes on). While an input runs it
//! is also in `DIR/<target>/.current`, so an abort (stack overflow, out of memory) leaves
//! it behind for `scripts/fuzz.sh` to keep. The exit status is 1 when anything was found.

use socnav_fuzz::harness::{Verdict, Watchdog, save_finding};
use socnav_fuzz::rng::Rng;
use socnav_fuzz::{Parsed, TARGETS, Target, corpus, mutate};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};

const USAGE: &str = "usage: socnav-fuzz [--target NAME|all] [--seconds N per target] [--seed S] [--out DIR] [--bound SECONDS]
       socnav-fuzz --replay FILE --target NAME [--bound SECONDS]
       socnav-fuzz --list";

struct Args {
    target: String,
    seconds: f64,
    seed: u64,
    out: PathBuf,
    bound: Duration,
    replay: Option<PathBuf>,
    list: bool,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        target: "all".into(),
        seconds: 10.0,
        seed: 1,
        out: PathBuf::from("fuzz-findings"),
        bound: Duration::from_secs(2),
        replay: None,
        list: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--target" => a.target = value()?,
            "--seconds" => {
                a.seconds = value()?
                    .parse()
                    .ok()
                    .filter(|s: &f64| s.is_finite() && *s >= 0.0)
                    .ok_or("--seconds: a number >= 0")?;
            }
            "--seed" => a.seed = value()?.parse().map_err(|_| "--seed: an integer")?,
            "--out" => a.out = PathBuf::from(value()?),
            "--bound" => {
                let s: f64 = value()?
                    .parse()
                    .ok()
                    .filter(|s: &f64| s.is_finite() && *s > 0.0)
                    .ok_or("--bound: a number of seconds > 0")?;
                a.bound = Duration::from_secs_f64(s);
            }
            "--replay" => a.replay = Some(PathBuf::from(value()?)),
            "--list" => a.list = true,
            "-h" | "--help" => return Err(String::new()),
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    Ok(a)
}

/// One target's tally.
#[derive(Default)]
struct Tally {
    inputs: u64,
    ok: u64,
    err: u64,
    crashes: u64,
    hangs: u64,
    distinct: BTreeMap<String, u64>,
    seconds: f64,
}

fn out() -> std::io::StdoutLock<'static> {
    std::io::stdout().lock()
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            if !e.is_empty() {
                eprintln!("socnav-fuzz: {e}");
            }
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    if args.list {
        for t in TARGETS {
            let _ = writeln!(out(), "{:<30} {}", t.name, t.function);
        }
        return ExitCode::SUCCESS;
    }
    let targets: Vec<&Target> = if args.target == "all" {
        TARGETS.iter().collect()
    } else {
        match socnav_fuzz::targets::find(&args.target) {
            Some(t) => vec![t],
            None => {
                eprintln!("socnav-fuzz: no target `{}` (see --list)", args.target);
                return ExitCode::from(2);
            }
        }
    };
    if let Some(file) = &args.replay {
        if args.target == "all" {
            eprintln!("socnav-fuzz: --replay needs --target NAME");
            return ExitCode::from(2);
        }
        return replay(targets[0], file, args.bound);
    }
    socnav_fuzz::harness::install_panic_hook();
    let watchdog = match Watchdog::start(args.bound, args.out.clone()) {
        Ok(w) => w,
        Err(e) => {
            eprintln!("socnav-fuzz: starting the watchdog thread: {e}");
            return ExitCode::from(2);
        }
    };
    let mut rng = Rng::new(args.seed);
    let mut rows: Vec<(&Target, Tally)> = Vec::new();
    for t in targets {
        let tally = fuzz_target(&watchdog, t, &args, &mut rng);
        rows.push((t, tally));
    }
    summary(&rows);
    let findings: u64 = rows.iter().map(|(_, t)| t.crashes + t.hangs).sum();
    if findings > 0 {
        let _ = writeln!(out(), "{findings} finding(s) under {}", args.out.display());
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Fuzzes one target for its time.
fn fuzz_target(watchdog: &Watchdog, t: &Target, args: &Args, rng: &mut Rng) -> Tally {
    let seeds = corpus::seeds(t);
    let seed_bytes: Vec<Vec<u8>> = seeds.iter().map(|s| s.bytes.clone()).collect();
    let folder = args.out.join(t.name);
    let current = folder.join(".current");
    let _ = std::fs::create_dir_all(&folder);
    let mut tally = Tally::default();
    let start = Instant::now();
    let deadline = Duration::from_secs_f64(args.seconds);
    let mut k = 0usize;
    loop {
        let (input, origin) = if k < seeds.len() {
            (seed_bytes[k].clone(), format!("seed {}", seeds[k].name))
        } else if start.elapsed() < deadline {
            (
                mutate::next_input(rng, t.format, &seed_bytes),
                format!("generated, --seed {}, input {k}", args.seed),
            )
        } else {
            break;
        };
        k += 1;
        let _ = std::fs::write(&current, &input);
        let input = Arc::new(input);
        let verdict = match watchdog.run(t, Arc::clone(&input), origin.clone()) {
            // Returned, but after the bound (before the watchdog looked): slow is a finding.
            Verdict::Returned { elapsed, .. } if elapsed > args.bound => {
                Verdict::Hung { bound: args.bound }
            }
            v => v,
        };
        tally.inputs += 1;
        match &verdict {
            Verdict::Returned {
                parsed: Parsed::Ok, ..
            } => tally.ok += 1,
            Verdict::Returned {
                parsed: Parsed::Err,
                ..
            } => tally.err += 1,
            Verdict::Panicked { .. } | Verdict::Hung { .. } => {
                if matches!(verdict, Verdict::Hung { .. }) {
                    tally.hangs += 1;
                } else {
                    tally.crashes += 1;
                }
                let seen = tally.distinct.entry(verdict.location()).or_insert(0);
                *seen += 1;
                if *seen == 1 {
                    match save_finding(&args.out, t, &verdict, &input, &origin) {
                        Ok(p) => eprintln!(
                            "FINDING {}: {} -> {}",
                            t.name,
                            verdict.describe(),
                            p.display()
                        ),
                        Err(e) => eprintln!(
                            "FINDING {} (not saved: {e}): {}",
                            t.name,
                            verdict.describe()
                        ),
                    }
                }
            }
        }
    }
    let _ = std::fs::remove_file(&current);
    if std::fs::read_dir(&folder).is_ok_and(|mut d| d.next().is_none()) {
        let _ = std::fs::remove_dir(&folder);
    }
    tally.seconds = start.elapsed().as_secs_f64();
    tally
}

fn summary(rows: &[(&Target, Tally)]) {
    let mut o = out();
    let _ = writeln!(
        o,
        "{:<30} {:>9} {:>8} {:>9} {:>7} {:>5} {:>9} {:>8}",
        "target", "inputs", "ok", "err", "crashes", "hangs", "inputs/s", "distinct"
    );
    for (t, r) in rows {
        let _ = writeln!(
            o,
            "{:<30} {:>9} {:>8} {:>9} {:>7} {:>5} {:>9.0} {:>8}",
            t.name,
            r.inputs,
            r.ok,
            r.err,
            r.crashes,
            r.hangs,
            r.inputs as f64 / r.seconds.max(1e-9),
            r.distinct.len()
        );
        for (loc, n) in &r.distinct {
            let _ = writeln!(o, "    {n} x {loc}");
        }
    }
}

fn replay(t: &Target, file: &std::path::Path, bound: Duration) -> ExitCode {
    let input = match std::fs::read(file) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("socnav-fuzz: reading {}: {e}", file.display());
            return ExitCode::from(2);
        }
    };
    let verdict = socnav_fuzz::run_bounded(t, &input, bound);
    let _ = writeln!(
        out(),
        "{} ({}) on {} ({} bytes): {}",
        t.name,
        t.function,
        file.display(),
        input.len(),
        verdict.describe()
    );
    if verdict.is_finding() {
        let _ = out().flush();
        // A hung thread would keep the process alive.
        std::process::exit(1);
    }
    ExitCode::SUCCESS
}
