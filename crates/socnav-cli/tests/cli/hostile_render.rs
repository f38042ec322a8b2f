//! Hostile input to `socnav render`, `plot` and `report` (issue 23): each exits non-zero
//! within seconds with a message naming the file, line, case and field, or the flag and
//! its range; values at the accepted bounds still render, fast.

use super::{TempDir, socnav, text};
use std::path::Path;
use std::time::{Duration, Instant};

/// One real episode log (`socnav eval`, ORCA, 2 episodes) as JSON values, one per line.
fn eval_log(dir: &TempDir) -> Vec<serde_json::Value> {
    let out = dir.path("eval");
    let o = socnav(&[
        "eval",
        "--policy",
        "orca",
        "--episodes",
        "2",
        "--threads",
        "1",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    std::fs::read_to_string(out.join("episodes.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn write(path: &Path, records: &[serde_json::Value]) {
    let text: String = records.iter().map(|r| format!("{r}\n")).collect();
    std::fs::write(path, text).unwrap();
}

/// Runs `socnav ARGS`, asserting it fails within `secs` with every one of `parts`.
fn refused(args: &[&str], parts: &[&str], secs: u64) {
    let start = Instant::now();
    let o = socnav(args);
    let took = start.elapsed();
    let t = text(&o);
    assert!(!o.status.success(), "{args:?} succeeded: {t}");
    assert!(!t.contains("panicked"), "{args:?} panicked: {t}");
    for p in parts {
        assert!(t.contains(p), "{args:?}: `{p}` not in: {t}");
    }
    assert!(took < Duration::from_secs(secs), "{args:?} took {took:?}");
}

#[test]
fn hostile_render_inputs_exit_non_zero_fast_naming_the_problem() {
    let dir = TempDir::new("hostile-render");
    let good = eval_log(&dir);
    let gif = dir.path("out.gif");
    let g = gif.to_str().unwrap();

    // A human one frame out at 1e6 m: refused at load, naming line, case, frame and field.
    let mut far = good.clone();
    far[1]["frames"][3]["humans"][0][0] = serde_json::json!(1e6);
    let p = dir.path("far.jsonl");
    write(&p, &far);
    let j = p.to_str().unwrap();
    for out in [g, dir.path("out.png").to_str().unwrap()] {
        refused(
            &["render", j, "--case", "0", "--output", out],
            &[
                "far.jsonl line 2 (case 1)",
                "frames[3].humans[0].px = 1e6",
                "[-100000, 100000] m",
            ],
            30,
        );
    }

    // A radius of 1e6, a zero time step, a repeated case.
    let mut big = good.clone();
    big[0]["humans"][0]["radius"] = serde_json::json!(1e6);
    let p = dir.path("radius.jsonl");
    write(&p, &big);
    refused(
        &["render", p.to_str().unwrap(), "--output", g],
        &["line 1 (case 0)", "humans[0].radius = 1e6", "[0, 10000] m"],
        30,
    );
    let mut ts = good.clone();
    ts[0]["time_step"] = serde_json::json!(0.0);
    let p = dir.path("ts.jsonl");
    write(&p, &ts);
    refused(
        &["render", p.to_str().unwrap(), "--output", g],
        &["time_step = 0", "(0, 10] s"],
        30,
    );
    let p = dir.path("dup.jsonl");
    write(&p, &[good[0].clone(), good[0].clone()]);
    refused(
        &["render", p.to_str().unwrap(), "--output", g],
        &["dup.jsonl line 2 (case 0)", "case 0 is also on line 1"],
        30,
    );
    let p = dir.path("empty.jsonl");
    std::fs::write(&p, "\n\n").unwrap();
    refused(
        &["render", p.to_str().unwrap(), "--output", g],
        &["empty.jsonl holds no episode records"],
        30,
    );

    // Flags outside their ranges name the flag.
    let p = dir.path("good.jsonl");
    write(&p, &good);
    let j = p.to_str().unwrap();
    refused(
        &["render", j, "--width", "100000", "--output", g],
        &["--width must be 64..=4096"],
        30,
    );
    refused(
        &["render", j, "--speed", "0", "--output", g],
        &["--speed must be in"],
        30,
    );
    refused(
        &["render", j, "--stride", "0", "--output", g],
        &["--stride must be at least 1"],
        30,
    );
    refused(
        &[
            "render",
            j,
            "--frame",
            "100000",
            "--output",
            dir.path("f.png").to_str().unwrap(),
        ],
        &["--frame 100000 does not exist"],
        30,
    );
    let ffmpeg = std::process::Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok();
    if !ffmpeg {
        refused(
            &["render", j, "--output", dir.path("e.mp4").to_str().unwrap()],
            &["needs `ffmpeg` on PATH"],
            30,
        );
    }

    // At the bound (1e5 m) the file is accepted and the GIF is written in seconds.
    let mut edge = good.clone();
    edge[0]["frames"][3]["humans"][0][0] = serde_json::json!(1e5);
    let p = dir.path("edge.jsonl");
    write(&p, &edge);
    let start = Instant::now();
    let o = socnav(&["render", p.to_str().unwrap(), "--output", g]);
    assert!(o.status.success() && gif.is_file(), "{}", text(&o));
    assert!(
        start.elapsed() < Duration::from_secs(30),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn hostile_render_plot_and_report_inputs_name_file_and_line() {
    let dir = TempDir::new("hostile-plot");
    let run = dir.path("run");
    std::fs::create_dir_all(&run).unwrap();
    let head = "stage,episode,outcome,time,discounted_return,epsilon,loss,success_rate,collision_rate,timeout_rate,nav_time,total_reward,wall_seconds,steps_per_second\n";
    std::fs::write(
        run.join("train.csv"),
        format!("{head}rl,0,collision,4,-0.18,0.5,0.002,,,,,,310.0,700\n\0\0\0\0\0\0"),
    )
    .unwrap();
    let r = run.to_str().unwrap();
    let png = dir.path("p.png");
    refused(
        &["plot", "train", r, "--output", png.to_str().unwrap()],
        &["train.csv:3", "NUL byte"],
        30,
    );
    std::fs::write(
        run.join("train.csv"),
        format!("{head}rl,0,collision,4,-0.18,0.5,NaN,,,,,,310.0,700\n"),
    )
    .unwrap();
    refused(
        &["report", r, "--output", dir.path("rep").to_str().unwrap()],
        &["train.csv:2", "column `loss`", "not a finite number"],
        30,
    );
    std::fs::remove_file(run.join("train.csv")).unwrap();
    std::fs::write(
        run.join("metrics.json"),
        r#"{"episodes": 10, "success_rate": "most"}"#,
    )
    .unwrap();
    refused(
        &["plot", "eval", r, "--output", png.to_str().unwrap()],
        &["metrics.json", "at `success_rate`", "invalid type: string"],
        30,
    );
}
