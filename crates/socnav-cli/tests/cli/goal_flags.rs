//! The goal-seeking commands' flags through the binary: `socnav demos` records what its
//! expert flags say (and refuses out-of-range ones naming the flag, `--expert-samples VxW`
//! included), its seeds wrap past the largest, `socnav goal check-map` exits 1 on a bad
//! file, and `socnav goal bridge` refuses bad settings naming the flag (and range topics
//! for its loopback, which publishes a scan).

use super::{TempDir, socnav, text};
use socnav_goal::{Demos, SensorLayout};
use std::path::{Path, PathBuf};

fn root(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(p)
        .display()
        .to_string()
}

/// `socnav demos` on the open map, one episode unless `args` say otherwise.
fn demos(out: &Path, args: &[&str]) -> std::process::Output {
    let (map, out) = (root("maps/open.toml"), out.display().to_string());
    let mut all = vec!["demos", "--map", &map, "--output", &out];
    if !args.contains(&"--episodes") {
        all.extend_from_slice(&["--episodes", "1"]);
    }
    all.extend_from_slice(args);
    socnav(&all)
}

#[test]
fn goal_expert_flags_out_of_range_name_the_flag_and_careful_ones_are_recorded() {
    let dir = TempDir::new("goal-expert-flags");
    let out = dir.path("d.jsonl");
    for (args, want) in [
        (
            &["--expert-margin", "2"][..],
            "--expert-margin 2: allowed [0, 1]",
        ),
        (&["--expert-dynamic-gap", "NaN"], "--expert-dynamic-gap"),
        (
            &["--expert-min-speed=-0.1"],
            "--expert-min-speed -0.1: allowed [0, 1]",
        ),
        // VxW: v first, then omega, spaces allowed; bad parts are named.
        (&["--expert-samples", "611"], "expected VxW"),
        (&["--expert-samples", "6xq"], "\"q\" is not a count"),
        (
            &["--expert-samples", " 1 x 11 "],
            "--expert-samples: v samples 1: allowed 2..=50",
        ),
        (
            &["--expert-samples", "6x102"],
            "--expert-samples: omega samples 102: allowed 3..=101",
        ),
    ] {
        let o = demos(&out, args);
        assert!(
            !o.status.success() && text(&o).contains(want),
            "{args:?}: {}",
            text(&o)
        );
    }
    assert!(!out.exists());
    for samples in ["6x11", " 8 x 21 "] {
        let o = demos(&out, &["--expert-samples", samples, "--keep-failures"]);
        assert!(o.status.success(), "{samples:?}: {}", text(&o));
    }
    let o = demos(
        &out,
        &[
            "--layout",
            "ring12",
            "--keep-failures",
            "--expert-dynamic-gap",
            "0.6",
            "--expert-prediction",
            "range-rate",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let d = Demos::load(&out).unwrap();
    assert_eq!(
        d.header.source,
        "expert (margin 0.15 m, static gap 0.2 m, dynamic gap 0.6 m), \
         predicts only the range rate"
    );
    assert_eq!(d.header.layout, SensorLayout::ring12());
    assert_eq!(d.frames[0].observation.readings.len(), 12);
}

#[test]
fn goal_demos_seeds_wrap_past_the_largest_seed_and_check_map_exits_1_on_a_bad_file() {
    let dir = TempDir::new("goal-wrap");
    let out = dir.path("wrap.jsonl");
    let o = demos(
        &out,
        &[
            "--episodes",
            "2",
            "--seed",
            &u64::MAX.to_string(),
            "--keep-failures",
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    let t = std::fs::read_to_string(&out).unwrap();
    assert!(t.lines().count() > 2, "{t}");

    let bad: PathBuf = dir.path("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n").unwrap();
    let o = socnav(&[
        "goal",
        "check-map",
        &root("maps/open.toml"),
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        text(&o).contains("ok    ") && text(&o).contains("error "),
        "{}",
        text(&o)
    );
}

#[test]
fn goal_bad_bridge_arguments_name_the_flag() {
    let bridge = |policy: &str, model: &str, args: &[&str]| {
        let model = root(model);
        let mut all = vec!["goal", "bridge", "--policy", policy, "--model", &model];
        all.extend_from_slice(args);
        let o = socnav(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        let e = String::from_utf8_lossy(&o.stderr).trim().to_string();
        e.strip_prefix("error: ").unwrap_or(&e).to_string()
    };
    let dqn = "models/goal-dqn.safetensors";
    assert_eq!(
        bridge("dqn", dqn, &["--v-max", "0"]),
        "--v-max 0: allowed (0, 10]"
    );
    let e = bridge("dqn", dqn, &["--range-topics", "/s0"]);
    assert!(
        e.starts_with("--range-topics: 1 topics for a model with 3 sensors"),
        "{e}"
    );
    let e = bridge(
        "sl",
        "models/goal-sl.safetensors",
        &["--range-topics", "/s0,/s1,/s2,/s3,/s4,/s5"],
    );
    assert!(
        e.contains("--range-topics: the model's members read 2 different sensor layouts"),
        "{e}"
    );
    let e = bridge("expert", "x", &[]);
    assert!(
        e.starts_with("--policy expert plans on the map and cannot drive from sensors"),
        "{e}"
    );
    let map = root("maps/open.toml");
    assert_eq!(
        bridge("dqn", dqn, &["--loopback", &map, "--episodes", "0"]),
        "--episodes must be at least 1"
    );
    assert_eq!(
        bridge(
            "dqn",
            dqn,
            &["--loopback", &map, "--range-topics", "/s0,/s1,/s2"]
        ),
        "--loopback publishes a LaserScan; leave out --range-topics"
    );
}
