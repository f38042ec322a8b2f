//! Hostile input to the goal-seeking commands (issue 23): the bridge never commands
//! motion from an unusable message (end to end through `socnav goal bridge`), the
//! documented `--goal` forms parse, and nonsense arguments and map files are refused with
//! a message naming the flag or field.

use super::{TempDir, socnav, text};
use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn root_str(p: &str) -> String {
    root().join(p).display().to_string()
}

/// Runs `socnav goal bridge ARGS` with `input` on stdin; (stdout, stderr, success).
fn bridge(args: &[&str], input: &[u8]) -> (String, String, bool) {
    let model = root_str("models/goal-dqn.safetensors");
    let mut child = Command::new(env!("CARGO_BIN_EXE_socnav"))
        .args(["goal", "bridge", "--policy", "dqn", "--model", &model])
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("socnav runs");
    let mut stdin = child.stdin.take().unwrap();
    stdin.write_all(input).unwrap();
    drop(stdin);
    let o = child.wait_with_output().unwrap();
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        o.status.success(),
    )
}

const ODOM: &str = r#"{"op":"publish","topic":"/odom","msg":{"pose":{"pose":{"position":{"x":0,"y":0,"z":0},"orientation":{"x":0,"y":0,"z":0,"w":1}}}}}"#;

fn scan(angle_min: &str, inc: &str, range_max: &str, ranges: &str) -> String {
    format!(
        r#"{{"op":"publish","topic":"/scan","msg":{{"angle_min":{angle_min},"angle_increment":{inc},"range_min":0.0,"range_max":{range_max},"ranges":{ranges}}}}}"#
    )
}

/// (v, omega) of every Twist published on /cmd_vel.
fn twists(stdout: &str) -> Vec<(f64, f64)> {
    stdout
        .lines()
        .filter(|l| l.contains("\"/cmd_vel\"") && l.contains("\"publish\""))
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            (
                v["msg"]["linear"]["x"].as_f64().unwrap(),
                v["msg"]["angular"]["z"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn hostile_goal_bridge_stops_with_a_reason_on_every_bad_input_kind() {
    let all = |v: &str| format!("[{}]", vec![v; 360].join(","));
    let inc = "0.017453292519943295";
    #[rustfmt::skip]
    let rows: Vec<(Vec<u8>, &str)> = vec![
        (scan("-3.14159", inc, "10", &all("null")).into_bytes(), "no usable return among 360 beams"),
        (scan("-3.14159", inc, "10", "[]").into_bytes(), "no beams"),
        (scan("-3.14159", inc, "10", &all("-1.0")).into_bytes(), "no usable return among 360 beams"),
        (scan("-3.14159", inc, "-10", &all("2.0")).into_bytes(), "range_max -10.0"),
        (scan("1e300", inc, "10", &all("2.0")).into_bytes(), "angle_min 1e300"),
        (scan("-3.14159", "1e-300", "10", &all("2.0")).into_bytes(), "angle_increment 1e-300"),
        (scan("-3.14159", "0", "10", &all("2.0")).into_bytes(), "angle_increment 0.0"),
        (scan("NaN", inc, "10", &all("2.0")).into_bytes(), "angle_min NaN"),
        // A bad odometry stops and is forgotten: the scan after it stops too.
        (
            format!(
                "{}\n{}",
                ODOM.replace("\"x\":0,\"y\":0,\"z\":0}", "\"x\":1e308,\"y\":0,\"z\":0}"),
                scan("-3.14159", inc, "10", &all("2.0"))
            )
            .into_bytes(),
            "(1e308, 0.0)",
        ),
        (b"{\"op\":\"publish\",\"topic\":\"/scan\",\xff}".to_vec(), "not UTF-8"),
        (br#"{"op":"publish","topic":"/scan","msg":{"angle_min":"#.to_vec(), "bridge message line"),
        (scan("\"left\"", inc, "10", &all("2.0")).into_bytes(), "`msg.angle_min` = \"left\""),
    ];
    let mut input = Vec::new();
    for (line, _) in &rows {
        input.extend_from_slice(ODOM.as_bytes());
        input.push(b'\n');
        input.extend_from_slice(line);
        input.push(b'\n');
    }
    let (out, err, ok) = bridge(&["--goal", "5,0"], &input);
    assert!(ok, "{err}");
    let t = twists(&out);
    // One stop per row, and one more for the scan after the bad odometry.
    assert_eq!(t.len(), rows.len() + 1, "{out}\n{err}");
    assert!(t.iter().all(|&c| c == (0.0, 0.0)), "{t:?}");
    for want in rows.iter().map(|r| r.1).chain(["no odometry on /odom"]) {
        assert!(err.contains(want), "stderr does not name {want:?}:\n{err}");
    }
    // A good scan after all that drives again.
    let good = format!("{ODOM}\n{}\n", scan("-3.14159", inc, "10", &all("2.0")));
    let (out, err, ok) = bridge(&["--goal", "5,0"], good.as_bytes());
    assert!(ok && twists(&out).len() == 1, "{out}\n{err}");
}

#[test]
fn hostile_goal_bridge_accepts_the_documented_goal_forms_and_refuses_bad_ones() {
    for form in [
        &["--goal", "5,0"][..],
        &["--goal", "-1,2"],
        &["--goal=-1.5,2"],
        &["--goal", " 3 , -4 "],
        &["--goal", "-1, 2.5"],
    ] {
        let (_, err, ok) = bridge(form, b"");
        assert!(ok, "{form:?}: {err}");
    }
    for (form, want) in [
        (&["--goal", "5"][..], "expected X,Y"),
        (&["--goal", "1e308,0"], "out of range"),
        (&["--goal", "nan,0"], "out of range"),
        (&["--goal", "a,b"], "is not a number"),
        (&["--goal", "1,2,3"], "is not a number"),
    ] {
        let (_, err, ok) = bridge(form, b"");
        assert!(
            !ok && err.contains("--goal") && err.contains(want),
            "{form:?}: {err}"
        );
    }
    let help = text(&socnav(&["goal", "bridge", "--help"]));
    assert!(
        help.contains("--goal 5,0") && help.contains("--goal=-1.5,2"),
        "{help}"
    );
}

#[test]
fn hostile_goal_commands_refuse_zero_episodes_and_unknown_script_keys() {
    let dir = TempDir::new("hostile-goal");
    let map = root_str("maps/open.toml");
    let out = dir.path("x.jsonl");
    let out = out.to_str().unwrap();
    let model = root_str("models/goal-dqn.safetensors");
    let exp = dir.path("exp");
    for args in [
        vec![
            "goal",
            "eval",
            "--policy",
            "expert",
            "--map",
            &map,
            "--episodes",
            "0",
        ],
        vec!["demos", "--map", &map, "--episodes", "0", "--output", out],
        vec![
            "play",
            "--map",
            &map,
            "--episodes",
            "0",
            "--script",
            "q",
            "--output",
            out,
        ],
        vec![
            "experiment",
            "goal-seeking",
            "--episodes",
            "0",
            "--map",
            &map,
            "--output",
            exp.to_str().unwrap(),
        ],
        vec![
            "goal",
            "bridge",
            "--policy",
            "dqn",
            "--model",
            &model,
            "--loopback",
            &map,
            "--episodes",
            "0",
        ],
    ] {
        let o = socnav(&args);
        assert!(
            !o.status.success() && text(&o).contains("--episodes must be at least 1"),
            "{args:?}: {}",
            text(&o)
        );
    }
    let o = socnav(&["play", "--map", &map, "--script", "uu.xq", "--output", out]);
    let t = text(&o);
    assert!(
        !o.status.success()
            && t.contains("unknown key 'x' at position 4")
            && t.contains("u (up), d (down), l (left), r (right), s (stop), q (quit)"),
        "{t}"
    );
    assert!(
        !std::path::Path::new(out).exists(),
        "a refused script wrote {out}"
    );
}

#[test]
fn hostile_goal_check_map_refuses_dynamic_groups_that_cannot_fit() {
    let dir = TempDir::new("hostile-goal-map");
    let p = dir.path("crowded.toml");
    std::fs::write(
        &p,
        "name = \"crowded\"\n[bounds]\nmin = [0.0, 0.0]\nmax = [10.0, 10.0]\n[start]\nmin = [1.0, 1.0]\nmax = [2.0, 2.0]\n[goal]\nmin = [8.0, 8.0]\nmax = [9.0, 9.0]\n[[dynamic]]\nmotion = \"orca\"\ncount = 50\nradius = 0.5\nspeed = 0.5\nmin = [3.0, 3.0]\nmax = [7.0, 7.0]\n",
    )
    .unwrap();
    let o = socnav(&["goal", "check-map", p.to_str().unwrap()]);
    let t = text(&o);
    assert!(
        o.status.code() == Some(1)
            && t.contains("`dynamic[0].count` = 50")
            && t.contains("39.27 m²")
            && t.contains("25.00 m²"),
        "{t}"
    );
}
