//! Hostile command lines and files for the crowd commands (`eval`, `check orca`, `config
//! check`, `train`): each row is a bad input that used to be accepted silently (issue 23)
//! and must now fail with exit code 2 and a message naming the flag or field.

use super::{TempDir, socnav, text};
use std::path::Path;

fn models(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn bad_crowd_arguments_and_files_fail_naming_the_flag_or_field() {
    let dir = TempDir::new("hostile-args");
    let out = |name: &str| dir.path(name).display().to_string();
    let write = |name: &str, body: &str| {
        let p = dir.path(name);
        std::fs::write(&p, body).unwrap();
        p.display().to_string()
    };
    let neighbors = write("neighbors.toml", "[orca]\nmax_neighbors = 0\n");
    let penalty = write("penalty.toml", "[reward]\ncollision_penalty = 1e308\n");
    let vpref = write("vpref.toml", "[humans]\nv_pref = 0.0\n");
    let fixture = std::fs::read_to_string(super::fixture()).unwrap();
    let mut empty: serde_json::Value = serde_json::from_str(&fixture).unwrap();
    empty["cases"] = serde_json::json!([]);
    let empty_fixture = write("empty-fixture.json", &empty.to_string());
    let mut step: serde_json::Value = serde_json::from_str(&fixture).unwrap();
    step["cases"][0]["time_step"] = serde_json::json!(-0.25);
    let step_fixture = write("step-fixture.json", &step.to_string());
    let used = out("used");
    std::fs::create_dir_all(&used).unwrap();
    std::fs::write(dir.path("used/old.gif"), b"GIF89a").unwrap();
    let sarl = models("sarl.safetensors");

    let rows: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "eval",
                "--policy",
                "orca",
                "--env-config",
                &neighbors,
                "--episodes",
                "1",
            ],
            "orca.max_neighbors",
        ),
        (
            vec![
                "eval",
                "--policy",
                "orca",
                "--env-config",
                &penalty,
                "--episodes",
                "1",
            ],
            "reward.collision_penalty",
        ),
        (
            vec![
                "eval",
                "--policy",
                "orca",
                "--env-config",
                &vpref,
                "--episodes",
                "1",
            ],
            "humans.v_pref",
        ),
        (
            vec![
                "eval",
                "--policy",
                "orca",
                "--threads",
                "100000",
                "--episodes",
                "1",
            ],
            "--threads 100000: allowed 1..=1024",
        ),
        (
            vec!["eval", "--policy", "orca", "--episodes", "0"],
            "--episodes must be at least 1",
        ),
        (
            vec![
                "eval",
                "--policy",
                "orca",
                "--safety-space",
                "NaN",
                "--episodes",
                "1",
            ],
            "--safety-space: NaN: allowed a number in [0, 10] m",
        ),
        (
            vec![
                "eval",
                "--policy",
                "sarl",
                "--model",
                &sarl,
                "--gamma",
                "0.5",
                "--episodes",
                "1",
            ],
            "was trained with gamma 0.9, and its look-ahead must discount as in training",
        ),
        (
            vec![
                "eval",
                "--policy",
                "orca",
                "--lookahead-order",
                "crowdnav",
                "--episodes",
                "1",
            ],
            "--lookahead-order: only used by learned policies",
        ),
        (
            vec![
                "eval",
                "--policy",
                "lstm_rl",
                "--model",
                &sarl,
                "--lookahead-order",
                "sorted",
                "--episodes",
                "1",
            ],
            "invalid value 'sorted' for '--lookahead-order <ORDER>'",
        ),
        (
            vec![
                "eval",
                "--policy",
                "orca",
                "--episodes",
                "1",
                "--output",
                &used,
            ],
            "is not empty",
        ),
        (
            vec!["experiment", "sarl-f", "--humans", "5", "--episodes", "0"],
            "needs at least 1 RL episode",
        ),
        (
            vec!["experiment", "orders", "--episodes", "0"],
            "needs at least 1 RL episode",
        ),
        (
            vec!["check", "orca", "--fixture", &empty_fixture],
            "`cases` is empty",
        ),
        (
            vec!["check", "orca", "--fixture", &step_fixture],
            "`time_step` is -0.25",
        ),
        (
            vec!["train", "--policy", "sarl", "--quick", "--humans", "0"],
            "sim.human_num = 0",
        ),
        (
            vec![
                "eval",
                "--policy",
                "sarl",
                "--model",
                &sarl,
                "--humans",
                "0",
                "--episodes",
                "1",
            ],
            "sim.human_num = 0",
        ),
    ];
    for (args, expected) in rows {
        let mut a = args.clone();
        if !a.contains(&"--output") && matches!(a[0], "eval" | "train" | "experiment") {
            a.extend(["--output", "/nonexistent-socnav-output/never-written"]);
        }
        let o = socnav(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(expected), "{args:?}: {}", text(&o));
    }
    assert!(
        dir.path("used/old.gif").exists(),
        "a refused eval must leave its --output alone"
    );
    // With --force the old files go and only this evaluation's are there.
    let o = socnav(&[
        "eval",
        "--policy",
        "orca",
        "--episodes",
        "2",
        "--force",
        "--output",
        &used,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(!dir.path("used/old.gif").exists());
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path("used/run.json")).unwrap()).unwrap();
    assert_eq!(
        run["threads"].as_u64().unwrap(),
        run["threads"].as_u64().unwrap().min(2)
    );
}

#[test]
fn config_check_names_the_file_once_and_never_echoes_a_huge_value() {
    let dir = TempDir::new("hostile-config");
    let train = dir.path("train.toml");
    std::fs::write(&train, "gamma = \"high\"\n[rl]\nepisodes = 10\n").unwrap();
    let huge = dir.path("huge.toml");
    std::fs::write(
        &huge,
        format!("[env]\ntime_step = \"{}\"\n", "9".repeat(3 << 20)),
    )
    .unwrap();
    let long = dir.path("long.toml");
    std::fs::write(
        &long,
        format!("[env]\ntime_step = \"{}\"\n", "9".repeat(500_000)),
    )
    .unwrap();
    let o = socnav(&[
        "config",
        "check",
        train.to_str().unwrap(),
        huge.to_str().unwrap(),
        long.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(t.len() < 5_000, "{} bytes of output", t.len());
    assert!(!t.contains("invalid invalid"), "{t}");
    assert!(
        t.contains(&format!("{}: not a valid train config", train.display())),
        "{t}"
    );
    assert!(t.contains("a config file is at most 1048576 bytes"), "{t}");
    assert!(t.contains("more bytes"), "{t}");
}
