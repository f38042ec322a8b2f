//! Faults a real run meets: the process killed (SIGKILL) at random moments — in imitation
//! learning, in RL, in the middle of a checkpoint write — and resumed until it finishes,
//! which must end with the very bytes of an uninterrupted run; and a run directory whose
//! records no longer match its checkpoint, which a resume must refuse without touching it.

use super::{TempDir, socnav, text};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A schedule of a second or two with checkpoints in every stage: 20 demonstrations and 8
/// imitation epochs (a checkpoint after each), 8 RL episodes (one every 2).
const CHAOS_TRAIN: &str = "test_episodes = 3\n[imitation]\nepisodes = 20\nepochs = 8\ncheckpoint_interval = 1\n[rl]\nepisodes = 8\nbatches_per_episode = 5\nevaluation_interval = 4\ncheckpoint_interval = 2\n";
const CHAOS_PREDICTOR: &str = "[reward]\nsource = \"predictor\"\n[reward.predictor]\nwarmup_steps = 40\nrefit_interval = 4\nrefit_steps = 10\naccuracy_pairs = 50\n";
const SMALL_ENV: &str = "[env]\nval_size = 3\ntest_size = 5\n";

fn next(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The stage of the last row of `train.csv` (`-` without one).
fn last_stage(run: &Path) -> String {
    std::fs::read_to_string(run.join("train.csv"))
        .ok()
        .and_then(|t| {
            t.lines()
                .last()
                .map(|l| l.split(',').next().unwrap_or("").to_string())
        })
        .filter(|s| !s.is_empty() && s != "stage")
        .unwrap_or_else(|| "-".into())
}

/// Trains into `run`, killing the process after a random delay (growing, so the run always
/// gets through) and resuming, until a process finishes on its own. Returns where each kill
/// landed (the stage of the last row written).
fn train_with_kills(run: &Path, args: &[&str], seed: u64) -> Vec<String> {
    let mut rng = seed;
    let mut kills = Vec::new();
    loop {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_socnav"));
        if run.join("checkpoint.safetensors").exists() {
            cmd.args(["train", "--resume", "--output", run.to_str().unwrap()]);
        } else {
            cmd.args(args)
                .args(["--force", "--output", run.to_str().unwrap()]);
        }
        let log = run.with_extension("stderr");
        cmd.stdout(Stdio::null())
            .stderr(std::fs::File::create(&log).unwrap());
        let mut child = cmd.spawn().expect("socnav starts");
        let budget = 40.0 * 1.25f64.powi(kills.len() as i32);
        let delay = Duration::from_millis(15 + next(&mut rng) % budget as u64);
        let start = Instant::now();
        loop {
            if let Some(status) = child.try_wait().unwrap() {
                assert!(
                    status.success(),
                    "run after {} kills failed: {}",
                    kills.len(),
                    std::fs::read_to_string(&log).unwrap_or_default()
                );
                return kills;
            }
            if start.elapsed() >= delay {
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        child.kill().unwrap();
        child.wait().unwrap();
        kills.push(format!("{} ms: {}", delay.as_millis(), last_stage(run)));
        assert!(kills.len() < 80, "never finished: {kills:?}");
    }
}

/// `train.csv` without its timing columns (wall time and steps/s differ between runs).
fn rows_without_timing(run: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(run.join("train.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let timing: Vec<usize> = ["wall_seconds", "steps_per_second"]
        .iter()
        .filter_map(|c| header.iter().position(|h| h == c))
        .collect();
    lines
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| !timing.contains(i))
                .map(|(_, v)| v)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}

fn kills_then_resumes_end_with_the_bytes_of_an_uninterrupted_run(
    name: &str,
    extra: &str,
    seed: u64,
) {
    let dir = TempDir::new(&format!("chaos-{name}"));
    let cfg = dir.path("train.toml");
    std::fs::write(&cfg, format!("{CHAOS_TRAIN}{extra}")).unwrap();
    let env = dir.path("env.toml");
    std::fs::write(&env, SMALL_ENV).unwrap();
    let args = [
        "train",
        "--policy",
        "sarl",
        "--config",
        cfg.to_str().unwrap(),
        "--env-config",
        env.to_str().unwrap(),
    ];
    let reference = dir.path("reference");
    let mut a = args.to_vec();
    a.extend(["--output", reference.to_str().unwrap()]);
    let o = socnav(&a);
    assert!(o.status.success(), "{}", text(&o));

    let killed = dir.path("killed");
    let kills = train_with_kills(&killed, &args, seed);
    eprintln!("{name}: {} kills at {kills:?}", kills.len());
    assert!(
        kills.len() >= 3,
        "too few kills to prove anything: {kills:?}"
    );
    let mut files = vec!["model.safetensors", "test/metrics.json"];
    if !extra.is_empty() {
        files.push("reward_model.safetensors");
    }
    for f in files {
        assert!(
            std::fs::read(reference.join(f)).unwrap() == std::fs::read(killed.join(f)).unwrap(),
            "{name}: {f} differs from the uninterrupted run's after kills {kills:?}"
        );
    }
    assert_eq!(
        rows_without_timing(&reference),
        rows_without_timing(&killed)
    );
    let leftovers: Vec<String> = std::fs::read_dir(&killed)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn sarl_killed_at_random_points_and_resumed_ends_byte_identical() {
    kills_then_resumes_end_with_the_bytes_of_an_uninterrupted_run("sarl", "", 7);
}

#[test]
fn sarl_f_killed_at_random_points_and_resumed_ends_byte_identical() {
    kills_then_resumes_end_with_the_bytes_of_an_uninterrupted_run("sarl_f", CHAOS_PREDICTOR, 11);
}

/// `socnav train --policy sarl` with a training and an environment config into `run`.
fn train_sarl(cfg: &Path, env: &Path, run: &Path) -> std::process::Output {
    socnav(&[
        "train",
        "--policy",
        "sarl",
        "--config",
        cfg.to_str().unwrap(),
        "--env-config",
        env.to_str().unwrap(),
        "--output",
        run.to_str().unwrap(),
    ])
}

/// A finished tiny run in `dir/name`, for the resume-refusal tests.
fn finished_run(dir: &TempDir, name: &str, seed: &str) -> std::path::PathBuf {
    let cfg = dir.path(&format!("{name}.toml"));
    std::fs::write(&cfg, format!("seed = {seed}\n{}", super::TINY_TRAIN)).unwrap();
    let env = dir.path("small-env.toml");
    std::fs::write(&env, SMALL_ENV).unwrap();
    let run = dir.path(name);
    let o = train_sarl(&cfg, &env, &run);
    assert!(o.status.success(), "{}", text(&o));
    run
}

/// Every file of `run` but its lock file (which holds the last locker's process id), by
/// name and content.
fn snapshot(run: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(run)
        .unwrap()
        .flatten()
        .filter(|e| e.file_type().unwrap().is_file() && e.file_name() != "train.lock")
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

#[test]
fn resume_refuses_records_that_are_not_the_checkpoints_own_and_changes_nothing() {
    let dir = TempDir::new("resume-identity");
    let run = finished_run(&dir, "run", "0");
    let other = finished_run(&dir, "other", "1");
    let resume = |r: &Path| {
        socnav(&[
            "train",
            "--resume",
            "--extend-to",
            "9",
            "--output",
            r.to_str().unwrap(),
        ])
    };

    type Damage = fn(&Path, &Path);
    let cases: [(&str, Damage, &str); 6] = [
        (
            "train.csv truncated",
            |r, _| {
                let t = std::fs::read(r.join("train.csv")).unwrap();
                std::fs::write(r.join("train.csv"), &t[..t.len() / 2]).unwrap();
            },
            "the checkpoint was taken when it held",
        ),
        (
            "train.csv deleted",
            |r, _| std::fs::remove_file(r.join("train.csv")).unwrap(),
            "train.csv",
        ),
        (
            "train.csv edited",
            |r, _| {
                let t = std::fs::read_to_string(r.join("train.csv")).unwrap();
                std::fs::write(r.join("train.csv"), t.replacen("rl,0,", "rl,0 ,", 1)).unwrap();
            },
            "are not the ones the checkpoint recorded",
        ),
        (
            "checkpoint of another run",
            |r, o| {
                std::fs::copy(
                    o.join("checkpoint.safetensors"),
                    r.join("checkpoint.safetensors"),
                )
                .unwrap();
            },
            "config.toml differs from the checkpoint's in seed: 1 -> 0",
        ),
        (
            "env.toml edited",
            |r, _| {
                let t = std::fs::read_to_string(r.join("env.toml")).unwrap();
                std::fs::write(
                    r.join("env.toml"),
                    t.replace("human_num = 5", "human_num = 6"),
                )
                .unwrap();
            },
            "env.toml differs from the checkpoint's in sim.human_num: 5 -> 6",
        ),
        (
            "train.log truncated",
            |r, _| std::fs::write(r.join("train.log"), "").unwrap(),
            "train.log is 0 bytes",
        ),
    ];
    for (what, damage, expected) in cases {
        let victim = dir.path(&format!("victim-{}", what.replace(' ', "-")));
        super::copy_dir(&run, &victim);
        damage(&victim, &other);
        let before = snapshot(&victim);
        let o = resume(&victim);
        assert_eq!(o.status.code(), Some(2), "{what}: {}", text(&o));
        assert!(text(&o).contains(expected), "{what}: {}", text(&o));
        assert!(
            before == snapshot(&victim),
            "{what}: a refused resume changed files"
        );
    }
    // The undamaged copy resumes.
    let o = resume(&run);
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn a_second_writer_is_refused_while_a_run_holds_its_directory() {
    let dir = TempDir::new("lock");
    let run = finished_run(&dir, "run", "0");
    // Hold the lock the way a running trainer does, from another process.
    let mut holder = Command::new("flock")
        .args([
            "--no-fork",
            run.join("train.lock").to_str().unwrap(),
            "sleep",
            "30",
        ])
        .spawn();
    let Ok(child) = holder.as_mut() else {
        eprintln!("flock(1) not available: skipped the cross-process half");
        return;
    };
    std::thread::sleep(Duration::from_millis(300));
    for args in [
        vec!["train", "--resume", "--extend-to", "9"],
        vec!["train", "--policy", "sarl", "--quick", "--force"],
    ] {
        let mut a = args.clone();
        a.extend(["--output", run.to_str().unwrap()]);
        let o = socnav(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains("is in use by"), "{args:?}: {}", text(&o));
        assert!(
            run.join("model.safetensors").exists(),
            "--force cleared a locked run"
        );
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let o = socnav(&[
        "train",
        "--resume",
        "--extend-to",
        "9",
        "--output",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn a_diverging_training_stops_with_an_error_and_keeps_its_last_good_model() {
    let dir = TempDir::new("diverge");
    let cfg = dir.path("train.toml");
    // The largest learning rates allowed, heavy momentum and a reward a million times
    // CrowdNav's: the loss is NaN within the first epoch.
    std::fs::write(
        &cfg,
        "test_episodes = 5\nmomentum = 0.99\n[imitation]\nepisodes = 10\nepochs = 2\n\
         learning_rate = 1.0\n[rl]\nepisodes = 6\nlearning_rate = 1.0\n",
    )
    .unwrap();
    let env = dir.path("env.toml");
    std::fs::write(
        &env,
        format!(
            "{SMALL_ENV}[reward]\nsuccess_reward = 1000000.0\ncollision_penalty = -1000000.0\n"
        ),
    )
    .unwrap();
    let run = dir.path("run");
    let o = train_sarl(&cfg, &env, &run);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("training diverged"), "{}", text(&o));
    let model = std::fs::read(run.join("model.safetensors")).unwrap();
    let tensors = safetensors::SafeTensors::deserialize(&model).unwrap();
    for (name, t) in tensors.tensors() {
        assert!(
            t.data()
                .chunks_exact(4)
                .all(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]).is_finite()),
            "{name} holds non-finite weights"
        );
    }
}
