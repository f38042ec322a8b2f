//! Faults a real run meets: the process killed (SIGKILL) at random moments — in imitation
//! learning, in RL, in the middle of a checkpoint write — and resumed until it finishes,
//! which must end with the very bytes of an uninterrupted run; and a run directory whose
//! records no longer match its checkpoint, which a resume must refuse without touching it.

use super::{SMALL_ENV, TempDir, socnav, text};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A schedule of a few seconds with checkpoints in every stage: 20 demonstrations and 8
/// imitation epochs (a checkpoint after each), 8 RL episodes (one every 2).
const CHAOS_TRAIN: &str = "test_episodes = 3\n[imitation]\nepisodes = 20\nepochs = 8\ncheckpoint_interval = 1\n[rl]\nepisodes = 8\nbatches_per_episode = 5\nevaluation_interval = 4\ncheckpoint_interval = 2\n";
const CHAOS_PREDICTOR: &str = "[reward]\nsource = \"predictor\"\n[reward.predictor]\nwarmup_steps = 40\nrefit_interval = 4\nrefit_steps = 10\naccuracy_pairs = 50\n";

fn next(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform draw from [0, 1).
fn unit(state: &mut u64) -> f64 {
    (next(state) >> 11) as f64 / (1u64 << 53) as f64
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

/// Complete rows of `train.csv` (the header and a line still being written not counted).
fn rows_written(run: &Path) -> usize {
    std::fs::read(run.join("train.csv")).map_or(0, |t| {
        t.iter().filter(|&&b| b == b'\n').count().saturating_sub(1)
    })
}

/// Whether process `pid` is writing `run`'s checkpoint: its temporary file is there.
fn writing_checkpoint(run: &Path, pid: u32) -> bool {
    run.join(format!(".checkpoint.safetensors.{pid}.tmp"))
        .exists()
}

/// When an uninterrupted run wrote each row of `train.csv` (`rows[i]`: row `i + 1`), and
/// when it ended, from its process start.
struct Timeline {
    rows: Vec<Duration>,
    end: Duration,
}

/// Runs `socnav ARGS --output RUN` to the end, noting when each row of `train.csv` appears.
fn run_watched(run: &Path, args: &[&str]) -> Timeline {
    let log = run.with_extension("stderr");
    let mut child = Command::new(env!("CARGO_BIN_EXE_socnav"))
        .args(args)
        .args(["--output", run.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).unwrap())
        .spawn()
        .expect("socnav starts");
    let start = Instant::now();
    let mut rows = Vec::new();
    let status = loop {
        let n = rows_written(run);
        while rows.len() < n {
            rows.push(start.elapsed());
        }
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        std::thread::sleep(Duration::from_millis(1));
    };
    let end = start.elapsed();
    assert!(
        status.success(),
        "{}",
        std::fs::read_to_string(&log).unwrap_or_default()
    );
    rows.resize(rows_written(run), end);
    Timeline { rows, end }
}

/// Where a kill lands, anchored to the run's progress (a resumed process skips what its
/// checkpoint holds, so a kill at a fixed time after its start would land elsewhere).
#[derive(Clone, Copy, Debug)]
enum Moment {
    /// `after` past the moment `row` rows of `train.csv` are written (0: the process
    /// start), or the moment the next row is written, whichever comes first.
    Between { row: usize, after: Duration },
    /// As soon as the process starts writing a checkpoint with `row` rows written (its
    /// temporary file appears): in the middle of the write.
    CheckpointWrite { row: usize },
}

impl Moment {
    fn row(self) -> usize {
        match self {
            Moment::Between { row, .. } | Moment::CheckpointWrite { row } => row,
        }
    }
}

/// Kill moments drawn over the uninterrupted run's timeline `t`: one at a random time in
/// each fifth of its training up to its last RL row (demonstrations and the predictor's
/// warm-up fit, imitation epochs, validation, RL episodes and predictor refits), the second
/// and the fourth waiting from there for the next checkpoint write, and one after the last
/// RL row (the final checkpoint, the model files and the test).
fn kill_plan(t: &Timeline, seed: u64) -> Vec<Moment> {
    const SLICES: u32 = 5;
    let mut rng = seed;
    let last_rl = t.rows.len() - 1; // rows before the test row
    let row_time = |rows: usize| rows.checked_sub(1).map_or(0.0, |r| t.rows[r].as_secs_f64());
    let span = row_time(last_rl) / f64::from(SLICES);
    let mut plan: Vec<Moment> = (0..SLICES)
        .map(|i| {
            let at = span * (f64::from(i) + unit(&mut rng));
            let row = t.rows.iter().filter(|r| r.as_secs_f64() <= at).count();
            if i % 2 == 1 {
                Moment::CheckpointWrite { row }
            } else {
                Moment::Between {
                    row,
                    after: Duration::from_secs_f64((at - row_time(row)).max(0.0)),
                }
            }
        })
        .collect();
    // In the first half of that stretch, so that a resumed process a little faster than
    // the uninterrupted one is still in it.
    let last = row_time(last_rl + 1) - row_time(last_rl);
    plan.push(Moment::Between {
        row: last_rl,
        after: Duration::from_secs_f64(0.5 * last * unit(&mut rng)),
    });
    plan
}

/// Waits until `moment` in `child`'s run; `false` if the process ended first.
fn wait_for(child: &mut Child, run: &Path, moment: Moment) -> bool {
    let pid = child.id();
    let mut reached: Option<Instant> = None;
    loop {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        match moment {
            Moment::Between { row, after } => {
                let rows = rows_written(run);
                if rows > row {
                    return true;
                }
                if rows == row {
                    let since = *reached.get_or_insert_with(Instant::now);
                    if since.elapsed() >= after {
                        return true;
                    }
                }
                std::thread::sleep(Duration::from_millis(1));
            }
            Moment::CheckpointWrite { row } => {
                if writing_checkpoint(run, pid) && rows_written(run) >= row {
                    return true;
                }
                std::thread::sleep(Duration::from_micros(100));
            }
        }
    }
}

/// Where a kill landed.
#[derive(Debug)]
struct Kill {
    #[expect(dead_code, reason = "printed with the kills")]
    moment: Moment,
    /// Rows of `train.csv` written.
    rows: usize,
    /// The stage of the last of them (`-` without one).
    stage: String,
    /// Whether the process was writing a checkpoint (its temporary file is left).
    in_checkpoint_write: bool,
}

/// Trains into `run`, killing the process at each moment of `plan` the run has not yet
/// passed and resuming, then lets the last process finish. Returns where each kill landed.
fn train_with_kills(run: &Path, args: &[&str], plan: &[Moment]) -> Vec<Kill> {
    let mut kills: Vec<Kill> = Vec::new();
    let mut plan = plan.iter().copied();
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
        let pid = child.id();
        // Only moments past the last kill: a resumed process first rewrites rows the
        // killed one had written, and a moment among them would kill it near its start.
        let frontier = kills.last().map(|k| k.rows);
        let moment = plan
            .by_ref()
            .find(|m| frontier.is_none_or(|f| m.row() > f || m.row() == 0 && f == 0));
        let Some(moment) = moment.filter(|&m| wait_for(&mut child, run, m)) else {
            let status = child.wait().unwrap();
            assert!(
                status.success(),
                "run after {} kills failed: {}",
                kills.len(),
                std::fs::read_to_string(&log).unwrap_or_default()
            );
            return kills;
        };
        child.kill().unwrap();
        child.wait().unwrap();
        kills.push(Kill {
            moment,
            rows: rows_written(run),
            stage: last_stage(run),
            in_checkpoint_write: writing_checkpoint(run, pid),
        });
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
    let timeline = run_watched(&reference, &args);

    let killed = dir.path("killed");
    let kills = train_with_kills(&killed, &args, &kill_plan(&timeline, seed));
    eprintln!(
        "{name}: uninterrupted run {:?}, first row at {:?}; {} kills at {kills:#?}",
        timeline.end,
        timeline.rows.first(),
        kills.len()
    );
    assert!(
        kills.len() >= 3,
        "too few kills to prove anything: {kills:?}"
    );
    let landed = |stages: &[&str]| kills.iter().any(|k| stages.contains(&k.stage.as_str()));
    assert!(
        landed(&["-", "il", "il_epoch"]) && landed(&["val", "rl"]),
        "no kill in imitation or none in RL: {kills:?}"
    );
    assert!(
        kills.iter().any(|k| k.in_checkpoint_write),
        "no kill in the middle of a checkpoint write: {kills:?}"
    );
    assert!(
        kills.iter().any(|k| k.rows == timeline.rows.len() - 1),
        "no kill after the last RL row (final checkpoint, model files, test): {kills:?}"
    );
    // SARL_f fits its predictor before it writes a row (the demonstrations before the fit
    // take milliseconds): the kill drawn in the first fifth lands in that fit.
    assert!(
        extra.is_empty() || landed(&["-"]),
        "no kill in the predictor's warm-up fit: {kills:?}"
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
