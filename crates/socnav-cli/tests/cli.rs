//! End-to-end tests of the `socnav` binary: each runs the real command in a temporary
//! directory and checks its files, output and exit code.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn socnav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_socnav"))
        .args(args)
        .output()
        .expect("socnav runs")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("socnav-cli-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
    fn path(&self, f: &str) -> PathBuf {
        self.0.join(f)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../socnav-orca/tests/data/rvo2-reference.json")
}

#[test]
fn eval_writes_metrics_csv_and_trajectories() {
    let dir = TempDir::new("eval");
    let out = dir.path("orca");
    let o = socnav(&[
        "eval",
        "--policy",
        "orca",
        "--humans",
        "5",
        "--scenario",
        "circle_crossing",
        "--phase",
        "test",
        "--episodes",
        "40",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("success rate") && t.contains("95 % interval") && t.contains("CrowdNav:"),
        "{t}"
    );

    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    for key in [
        "success_rate",
        "collision_rate",
        "timeout_rate",
        "nav_time",
        "discounted_reward",
        "discomfort_frequency",
        "min_separation_in_danger",
        "path_length",
        "spl",
        "min_distance",
        "jerk",
    ] {
        assert!(
            metrics.get(key).is_some() && metrics.get(format!("{key}_ci")).is_some(),
            "{key}"
        );
    }
    assert_eq!(metrics["episodes"], 40);

    let csv = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 41);
    assert!(lines[0].starts_with("case,seed,outcome,time"));
    assert!(lines[1].starts_with("0,1000,"));

    let logs = socnav_sim::read_jsonl(&out.join("episodes.jsonl")).unwrap();
    assert_eq!(logs.len(), 40);
    assert!(
        logs.iter()
            .all(|l| l.frames.len() == l.steps.len() + 1 && l.humans.len() == 5)
    );
    assert!(out.join("config.toml").exists() && out.join("run.json").exists());
    socnav_sim::EnvConfig::load(&out.join("config.toml")).unwrap();
}

#[test]
fn eval_with_two_threads_writes_the_same_files_as_one() {
    let dir = TempDir::new("threads");
    for t in ["1", "2"] {
        let out = dir.path(t);
        let o = socnav(&[
            "eval",
            "--policy",
            "orca",
            "--humans",
            "10",
            "--episodes",
            "60",
            "--threads",
            t,
            "--output",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", text(&o));
    }
    for f in ["metrics.json", "episodes.csv", "episodes.jsonl"] {
        assert_eq!(
            std::fs::read(dir.path("1").join(f)).unwrap(),
            std::fs::read(dir.path("2").join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn check_orca_passes_on_the_rvo2_golden_file() {
    let o = socnav(&["check", "orca", "--fixture", fixture().to_str().unwrap()]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("frames: 198") && t.contains("PASS"), "{t}");
}

#[test]
fn check_orca_fails_with_exit_1_when_reference_values_disagree() {
    let dir = TempDir::new("tampered");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture()).unwrap()).unwrap();
    let x = v["cases"][0]["frames"][0]["new_velocities"][1][0]
        .as_f64()
        .unwrap();
    v["cases"][0]["frames"][0]["new_velocities"][1][0] = serde_json::json!(x + 0.01);
    let path = dir.path("tampered.json");
    std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
    let o = socnav(&["check", "orca", "--fixture", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("FAIL"));
}

#[test]
fn check_orca_reports_a_broken_file_clearly() {
    let dir = TempDir::new("broken");
    let path = dir.path("broken.json");
    std::fs::write(&path, "{\"format_version\": 1, \"cases\": [").unwrap();
    let o = socnav(&["check", "orca", "--fixture", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("broken.json"), "{}", text(&o));
    let o = socnav(&["check", "orca", "--fixture", "/nonexistent/file.json"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn bench_sim_json_lists_rows_per_crowd_size() {
    let o = socnav(&[
        "bench",
        "sim",
        "--humans",
        "5,10",
        "--seconds",
        "0.05",
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let rows: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["humans"], 5);
    assert!(rows[1]["steps_per_second"].as_f64().unwrap() > 0.0);
    assert!(rows[1]["episodes_per_second"].as_f64().unwrap() > 0.0);
}

#[test]
fn bad_config_and_arguments_name_the_problem() {
    let dir = TempDir::new("badcfg");
    let cfg = dir.path("bad.toml");
    std::fs::write(&cfg, "[reward]\ndiscomfort_dist = -1.0\n").unwrap();
    let out = dir.path("out");
    let o = socnav(&[
        "eval",
        "--env-config",
        cfg.to_str().unwrap(),
        "--episodes",
        "2",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("reward.discomfort_dist") && text(&o).contains("allowed"),
        "{}",
        text(&o)
    );

    let o = socnav(&[
        "eval",
        "--episodes",
        "501",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("test_size"), "{}", text(&o));

    let o = socnav(&[
        "eval",
        "--policy",
        "teleport",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(text(&o).contains("orca"), "{}", text(&o));
}

#[test]
fn config_show_prints_a_loadable_config_and_check_tells_environment_from_training_configs() {
    let dir = TempDir::new("show");
    let o = socnav(&["config", "show", "--humans", "12", "--visible-robot"]);
    assert!(o.status.success());
    let path = dir.path("shown.toml");
    std::fs::write(&path, &o.stdout).unwrap();
    let c = socnav_sim::EnvConfig::load(&path).unwrap();
    assert_eq!(c.sim.human_num, 12);
    assert!(c.robot.visible);
    let presets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/crowdnav.toml");
    let train = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/train/crowdnav.toml");
    let o = socnav(&[
        "config",
        "check",
        presets.to_str().unwrap(),
        path.to_str().unwrap(),
        train.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("(environment config)") && text(&o).contains("(training config)"),
        "{}",
        text(&o)
    );
    let bad = dir.path("bad-train.toml");
    std::fs::write(&bad, "policy = \"sarl\"\ngamma = 2.0\n").unwrap();
    let o = socnav(&["config", "check", bad.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(text(&o).contains("gamma"), "{}", text(&o));
}

#[test]
fn help_teaches_the_main_commands() {
    let t = text(&socnav(&["--help"]));
    assert!(
        t.contains("socnav eval --policy orca") && t.contains("bench sim"),
        "{t}"
    );
    let t = text(&socnav(&["eval", "--help"]));
    assert!(
        t.contains("--safety-space") && t.contains("--episodes"),
        "{t}"
    );
}

/// Copies the files of `from` (one level deep, as a run directory has) into `to`.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

const TINY_TRAIN: &str = "test_episodes = 5\n[imitation]\nepisodes = 10\nepochs = 2\n[rl]\nepisodes = 6\nbatches_per_episode = 3\nevaluation_interval = 3\ncheckpoint_interval = 3\n";

/// CrowdNav's environment with 3 validation and 5 test cases: a validation of an untrained
/// robot (it stands still until the 25 s time limit) costs 3 episodes, not CrowdNav's 100.
const SMALL_ENV: &str = "[env]\nval_size = 3\ntest_size = 5\n";

/// The schedule of the experiment tests, which cannot shrink the validation (an experiment
/// trains on CrowdNav's environment, 100 validation cases): [`TINY_TRAIN`]'s 6 RL episodes
/// of 3 batches, validated once (at episode 0) rather than twice, after 20 demonstrations
/// x 10 epochs of imitation, enough for the robot to walk to its goal (a robot that
/// stands still plays every validation case to the time limit), and a predictor that fits
/// in a few dozen steps.
const EXPERIMENT_TRAIN: &str = "[imitation]\nepisodes = 20\nepochs = 10\n[rl]\nepisodes = 6\nbatches_per_episode = 3\nevaluation_interval = 6\ncheckpoint_interval = 3\n[reward.predictor]\nwarmup_steps = 20\nrefit_interval = 3\nrefit_steps = 5\naccuracy_pairs = 50\n";

#[test]
fn train_refuses_weights_or_order_that_its_reward_source_would_not_use() {
    let dir = TempDir::new("reward-flags");
    let out = dir.path("run");
    let o = socnav(&[
        "train",
        "--quick",
        "--weights",
        "collision=1,goal=2",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("--weights") && text(&o).contains("--reward weighted"),
        "{}",
        text(&o)
    );
    let o = socnav(&[
        "train",
        "--quick",
        "--reward",
        "weighted",
        "--weights",
        "collision=1,goal=2",
        "--order",
        "goal,collision",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("--order") && text(&o).contains("trains on weighted"),
        "{}",
        text(&o)
    );
    assert!(!out.exists(), "a refused run must not create its output");
}

#[test]
fn train_writes_a_run_directory_that_eval_can_load() {
    let dir = TempDir::new("train");
    let cfg = dir.path("tiny.toml");
    // Not CrowdNav's 0.9, to show that eval takes the model's own discount.
    std::fs::write(&cfg, format!("gamma = 0.95\n{TINY_TRAIN}")).unwrap();
    let env = dir.path("env.toml");
    std::fs::write(&env, SMALL_ENV).unwrap();
    let run = dir.path("run");
    let train = |cfg: &Path, run: &Path| {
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
    };
    let o = train(&cfg, &run);
    assert!(o.status.success(), "{}", text(&o));
    for f in [
        "model.safetensors",
        "checkpoint.safetensors",
        "train.csv",
        "train.log",
        "config.toml",
        "env.toml",
        "test/metrics.json",
    ] {
        assert!(run.join(f).exists(), "missing {f}");
    }
    let csv = std::fs::read_to_string(run.join("train.csv")).unwrap();
    assert!(csv.starts_with("stage,episode,outcome,time,discounted_return,epsilon,loss"));
    assert_eq!(csv.lines().filter(|l| l.starts_with("rl,")).count(), 6);
    assert_eq!(csv.lines().filter(|l| l.starts_with("val,")).count(), 2);

    // An existing run directory is refused without --resume / --force.
    let again = train(&cfg, &run);
    assert_eq!(again.status.code(), Some(2));
    assert!(
        text(&again).contains("--resume") && text(&again).contains("--force"),
        "{}",
        text(&again)
    );

    // A finished run extends: --extend-to must go above its episodes, and the extended
    // run ends with the weights of a run trained to that length in one go.
    let resume = |extra: &[&str]| {
        let mut a = vec!["train", "--resume", "--output", run.to_str().unwrap()];
        a.extend_from_slice(extra);
        socnav(&a)
    };
    let short = resume(&["--extend-to", "6"]);
    assert_eq!(short.status.code(), Some(2));
    assert!(text(&short).contains("rl.episodes (6)"), "{}", text(&short));
    // A resumed run trains on its own configs: flags that would be dropped are refused.
    let config_before_flags = std::fs::read_to_string(run.join("config.toml")).unwrap();
    let ignored = resume(&["--humans", "10", "--seed", "3"]);
    assert_eq!(ignored.status.code(), Some(2));
    assert!(
        text(&ignored).contains("--seed, --humans would be ignored"),
        "{}",
        text(&ignored)
    );
    assert_eq!(
        std::fs::read_to_string(run.join("config.toml")).unwrap(),
        config_before_flags
    );
    // A resume that cannot load its checkpoint fails without touching config.toml, so
    // the same --extend-to works once the checkpoint is back.
    let broken = dir.path("broken");
    copy_dir(&run, &broken);
    let good_checkpoint = std::fs::read(broken.join("checkpoint.safetensors")).unwrap();
    std::fs::write(broken.join("checkpoint.safetensors"), b"not a checkpoint").unwrap();
    let config_before = std::fs::read_to_string(broken.join("config.toml")).unwrap();
    let extend_broken = || {
        socnav(&[
            "train",
            "--resume",
            "--extend-to",
            "9",
            "--output",
            broken.to_str().unwrap(),
        ])
    };
    let failed = extend_broken();
    assert!(!failed.status.success(), "{}", text(&failed));
    assert_eq!(
        std::fs::read_to_string(broken.join("config.toml")).unwrap(),
        config_before,
        "a failed --extend-to changed config.toml"
    );
    std::fs::write(broken.join("checkpoint.safetensors"), good_checkpoint).unwrap();
    let retried = extend_broken();
    assert!(retried.status.success(), "{}", text(&retried));

    // A run whose checkpoint is lost goes on from its model (CrowdNav's resume): the
    // final test row is cut and written again at the new end.
    let refused = resume(&["--from-model"]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(
        text(&refused).contains("still has its checkpoint.safetensors"),
        "{}",
        text(&refused)
    );
    let no_flag = resume(&["--refill-episodes", "2"]);
    assert_eq!(no_flag.status.code(), Some(2), "{}", text(&no_flag));
    let lost = dir.path("lost");
    copy_dir(&run, &lost);
    std::fs::remove_file(lost.join("checkpoint.safetensors")).unwrap();
    let o = socnav(&[
        "train",
        "--resume",
        "--from-model",
        "--refill-episodes",
        "2",
        "--extend-to",
        "8",
        "--output",
        lost.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let csv = std::fs::read_to_string(lost.join("train.csv")).unwrap();
    let rl: Vec<&str> = csv
        .lines()
        .filter(|l| l.starts_with("rl,"))
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert_eq!(rl, ["0", "1", "2", "3", "4", "5", "6", "7"]);
    assert_eq!(csv.lines().filter(|l| l.starts_with("test,")).count(), 1);
    assert!(csv.lines().last().unwrap().starts_with("test,8,"), "{csv}");
    let log = std::fs::read_to_string(lost.join("train.log")).unwrap();
    assert!(log.contains("checkpoint rebuilt at RL episode 6"), "{log}");

    let extended = dir.path("extended");
    copy_dir(&run, &extended);
    let o = socnav(&[
        "train",
        "--resume",
        "--extend-to",
        "9",
        "--output",
        extended.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let csv = std::fs::read_to_string(extended.join("train.csv")).unwrap();
    assert_eq!(csv.lines().filter(|l| l.starts_with("rl,")).count(), 9);
    assert_eq!(csv.lines().filter(|l| l.starts_with("val,")).count(), 3);
    // Wall time counts on from the first run's rows.
    let walls: Vec<f64> = csv
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(12).and_then(|v| v.parse().ok()))
        .collect();
    assert!(walls.windows(2).all(|w| w[0] <= w[1]), "{walls:?}");
    let saved = std::fs::read_to_string(extended.join("config.toml")).unwrap();
    assert!(saved.contains("episodes = 9"), "{saved}");
    let direct_cfg = dir.path("tiny9.toml");
    std::fs::write(
        &direct_cfg,
        format!("gamma = 0.95\n{TINY_TRAIN}").replace("episodes = 6", "episodes = 9"),
    )
    .unwrap();
    let direct = dir.path("direct");
    let o = train(&direct_cfg, &direct);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        std::fs::read(direct.join("model.safetensors")).unwrap()
            == std::fs::read(extended.join("model.safetensors")).unwrap(),
        "extending 6 -> 9 episodes gave other weights than training 9"
    );

    let model = run.join("model.safetensors");
    let out = dir.path("eval");
    let o = socnav(&[
        "eval",
        "--policy",
        "sarl",
        "--model",
        model.to_str().unwrap(),
        "--episodes",
        "4",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let logs = socnav_sim::read_jsonl(&out.join("episodes.jsonl")).unwrap();
    let info = logs[0].steps[0]
        .policy_info
        .as_ref()
        .expect("SARL reports its decision");
    assert_eq!(info.attention.as_ref().map(Vec::len), Some(5));
    let run_info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(
        run_info["gamma"], 0.95,
        "eval plans with the model's training gamma"
    );
    // --gamma may confirm the model's discount but not change it.
    let o = socnav(&[
        "eval",
        "--policy",
        "sarl",
        "--model",
        model.to_str().unwrap(),
        "--gamma",
        "0.9",
        "--episodes",
        "2",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("trained with gamma 0.95"), "{}", text(&o));
    // A model trained on CrowdNav's reward refuses a reward model for its look-ahead.
    let o = socnav(&[
        "eval",
        "--policy",
        "sarl",
        "--model",
        model.to_str().unwrap(),
        "--reward-model",
        model.to_str().unwrap(),
        "--episodes",
        "2",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("trained on CrowdNav's reward")
            && text(&o).contains("drop --reward-model"),
        "{}",
        text(&o)
    );

    // The wrong family or a missing model is a clear error.
    let o = socnav(&[
        "eval",
        "--policy",
        "cadrl",
        "--model",
        model.to_str().unwrap(),
        "--episodes",
        "2",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("sarl"), "{}", text(&o));
    let o = socnav(&[
        "eval",
        "--policy",
        "sarl",
        "--episodes",
        "2",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(text(&o).contains("--model"), "{}", text(&o));
}

#[test]
fn bench_policy_json_has_act_rows_with_and_without_the_predictor_and_batch_rows() {
    let o = socnav(&[
        "bench",
        "policy",
        "--policies",
        "sarl",
        "--humans",
        "5",
        "--repeats",
        "2",
        "--json",
        "--with-predictor",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["act_ms"][0]["policy"], "sarl");
    assert_eq!(v["act_ms"][0]["humans"], 5);
    assert_eq!(v["act_ms"][0]["reward"], "crowdnav");
    assert_eq!(v["act_ms"][1]["reward"], "predictor");
    assert!(v["act_ms"][1]["ms"].as_f64().unwrap() > 0.0);
    assert_eq!(v["train_batch_ms"][0]["batch"], 100);
    assert!(v["train_batch_ms"][0]["ms"].as_f64().unwrap() > 0.0);
}

#[test]
fn eval_render_then_render_plot_and_report_write_their_files() {
    let dir = TempDir::new("render");
    let out = dir.path("linear");
    // The linear robot ignores humans: some of its 6 episodes collide.
    let o = socnav(
        &[
            "eval",
            "--policy",
            "linear",
            "--episodes",
            "6",
            "--threads",
            "1",
            "--render",
            "1",
            "--render-failures",
            "--output",
        ]
        .iter()
        .copied()
        .chain([out.to_str().unwrap()])
        .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", text(&o));
    let csv = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    let failures = csv
        .lines()
        .skip(1)
        .filter(|l| !l.contains("reach_goal"))
        .count();
    let gifs = std::fs::read_dir(out.join("renders")).unwrap().count();
    let first_failed = csv
        .lines()
        .nth(1)
        .is_some_and(|l| !l.contains("reach_goal"));
    assert_eq!(gifs, failures + usize::from(!first_failed), "{csv}");
    assert!(out.join("renders/case-0.gif").is_file());

    let jsonl = out.join("episodes.jsonl");
    let (j, svg) = (jsonl.to_str().unwrap(), dir.path("c1.svg"));
    let o = socnav(&[
        "render",
        j,
        "--case",
        "1",
        "--output",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success() && svg.is_file(), "{}", text(&o));
    let o = socnav(&[
        "render",
        j,
        "--case",
        "99",
        "--output",
        dir.path("x.gif").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("no episode with case 99") && text(&o).contains("0..=5"),
        "{}",
        text(&o)
    );

    let png = dir.path("bars.png");
    let o = socnav(&[
        "plot",
        "eval",
        out.to_str().unwrap(),
        "--output",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success() && png.is_file(), "{}", text(&o));
    let report = dir.path("report");
    let o = socnav(&[
        "report",
        out.to_str().unwrap(),
        "--output",
        report.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(
        md.contains("| linear | 6 |") && md.contains("renders/case-0.gif"),
        "{md}"
    );
}

#[test]
fn plot_train_reads_the_committed_run_and_rejects_an_empty_csv() {
    let dir = TempDir::new("plot-train");
    let results = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results");
    let png = dir.path("curves.png");
    let o = socnav(&[
        "plot",
        "train",
        results.join("sarl-5").to_str().unwrap(),
        results.join("cadrl-5").to_str().unwrap(),
        "--labels",
        "SARL,CADRL",
        "--output",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success() && png.is_file(), "{}", text(&o));
    std::fs::write(dir.path("train.csv"), "").unwrap();
    let o = socnav(&["plot", "train", dir.0.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(text(&o).contains("train.csv:1: empty file"), "{}", text(&o));
    let t = text(&socnav(&["render", "--help"]));
    assert!(
        t.contains("Examples:") && t.contains("--case 0 --output sarl-0.gif"),
        "{t}"
    );
}

#[test]
fn experiment_sarl_f_writes_matrix_report_renders_and_reuses_finished_stages() {
    let dir = TempDir::new("experiment");
    let cfg = dir.path("tiny.toml");
    std::fs::write(&cfg, EXPERIMENT_TRAIN).unwrap();
    let out = dir.path("exp");
    let args = [
        "experiment",
        "sarl-f",
        "--config",
        cfg.to_str().unwrap(),
        "--humans",
        "2,3",
        "--test-episodes",
        "4",
        "--output",
        out.to_str().unwrap(),
    ];
    let o = socnav(&args);
    assert!(o.status.success(), "{}", text(&o));
    // Every model at every density: 2 trained-at x 2 methods x 2 tested-at.
    let results_text = std::fs::read_to_string(out.join("results.json")).unwrap();
    let results: serde_json::Value = serde_json::from_str(&results_text).unwrap();
    let rows = results.as_array().unwrap();
    assert_eq!(rows.len(), 8);
    assert!(rows.iter().all(|r| r["metrics"]["episodes"] == 4));
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for section in [
        "## At the training density",
        "## Generalisation: success rate",
        "## Generalisation: discomfort frequency",
        "## The slides' claims, checked here",
        "## Reward predictor at the end of training",
        "## Training cost",
    ] {
        assert!(report.contains(section), "no {section:?} in\n{report}");
    }
    assert!(report.contains("6 RL episodes x 3 batches"), "{report}");
    for f in [
        "plots/h2-eval.png",
        "plots/h3-train.png",
        "plots/h3-probes.png",
        "train/h2-sarl_f/reward_model.safetensors",
        "train/h3-sarl/model.safetensors",
    ] {
        assert!(out.join(f).exists(), "missing {f}");
    }
    // Every render the report shows exists (a tiny training may give no differing case).
    for link in report.split("(renders/").skip(1) {
        let name = &link[..link.find(')').unwrap()];
        assert!(
            out.join("renders").join(name).exists(),
            "missing render {name}"
        );
    }
    // Re-running trains and evaluates nothing again, and writes the same results.
    let model = out.join("train/h2-sarl/model.safetensors");
    let before = std::fs::metadata(&model).unwrap().modified().unwrap();
    let again = socnav(&args);
    assert!(again.status.success(), "{}", text(&again));
    assert!(
        text(&again).contains("sarl_f at 3 humans: trained"),
        "{}",
        text(&again)
    );
    assert!(!text(&again).contains("evaluating"), "{}", text(&again));
    assert_eq!(
        std::fs::metadata(&model).unwrap().modified().unwrap(),
        before
    );
    assert_eq!(
        std::fs::read_to_string(out.join("results.json")).unwrap(),
        results_text
    );
}

#[test]
fn experiment_orders_trains_each_permutation_once_and_reuses_one_trained_by_sarl_f() {
    let dir = TempDir::new("orders");
    let cfg = dir.path("tiny.toml");
    std::fs::write(&cfg, EXPERIMENT_TRAIN).unwrap();
    let out = dir.path("orders");
    // One order trained beforehand the way a parallel process would train it (on the
    // same few test cases: it evaluates what it trained).
    let o = socnav(&[
        "experiment",
        "sarl-f",
        "--config",
        cfg.to_str().unwrap(),
        "--humans",
        "2",
        "--methods",
        "sarl_f",
        "--order",
        "goal,collision",
        "--test-episodes",
        "4",
        "--output",
        out.join("goal-collision").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let early = out.join("goal-collision/train/h2-sarl_f/model.safetensors");
    let before = std::fs::metadata(&early).unwrap().modified().unwrap();
    let o = socnav(&[
        "experiment",
        "orders",
        "--objectives",
        "collision,goal",
        "--humans",
        "2",
        "--config",
        cfg.to_str().unwrap(),
        "--test-episodes",
        "4",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        std::fs::metadata(&early).unwrap().modified().unwrap(),
        before
    );
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let orders: Vec<&str> = results
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["order"].as_str().unwrap())
        .collect();
    assert_eq!(orders, ["collision>goal", "goal>collision"]);
    for r in results.as_array().unwrap() {
        let wall = r["train_wall_seconds"].as_f64();
        assert!(
            wall.is_some_and(|w| w > 0.0),
            "each order's wall time comes from its train.csv: {r}"
        );
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for part in [
        "| collision>goal | ",
        "| goal>collision | ",
        "Highest success: ",
        "## Reward predictor at the end of training, and wall time",
        "plots/eval.png",
        "plots/train.png",
    ] {
        assert!(report.contains(part), "no {part:?} in\n{report}");
    }
    assert!(out.join("plots/eval.png").is_file() && out.join("plots/train.png").is_file());
    // A SARL_f model plans with its reward model: evaluating it without one is refused.
    let o = socnav(&[
        "eval",
        "--policy",
        "sarl",
        "--model",
        early.to_str().unwrap(),
        "--humans",
        "2",
        "--episodes",
        "2",
        "--output",
        dir.path("no-reward-model").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("trained on the learned reward") && text(&o).contains("--reward-model"),
        "{}",
        text(&o)
    );
}
#[path = "cli/faults.rs"]
mod faults;
#[path = "cli/goal_flags.rs"]
mod goal_flags;
#[path = "cli/goal_train.rs"]
mod goal_train;
#[path = "cli/hostile_args.rs"]
mod hostile_args;
#[path = "cli/hostile_goal.rs"]
mod hostile_goal;
#[path = "cli/hostile_render.rs"]
mod hostile_render;
#[path = "cli/view.rs"]
mod view;
