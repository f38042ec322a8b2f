//! Hostile and damaged input (issue 23): every malformed episode log, `train.csv` and
//! `metrics.json` is refused with an error naming the file, the line or field and the
//! accepted range; values at the accepted bounds render in bounded time; and random bytes,
//! random JSON and random coordinates never panic or hang the readers or the rasteriser.

use proptest::prelude::*;
use serde_json::{Value, json};
use socnav_render::canvas::{Canvas, theme};
use socnav_render::episodes::{MAX_COORD, MAX_LENGTH, parse_episodes};
use socnav_render::{FrameStyle, RenderError, ReplayOptions, Scene};
use socnav_sim::{
    Action, CaseId, EpisodeLog, Outcome, Phase, PolicyInfo, RewardVector, ScenarioKind,
};
use socnav_sim::{AgentSpec, Frame, StepRecord};
use std::time::{Duration, Instant};

/// A 20-step episode: the robot drives up the y axis past two humans.
fn episode(case: u64, steps: usize) -> EpisodeLog {
    let spec = |start: [f64; 2], goal: [f64; 2]| AgentSpec {
        radius: 0.3,
        v_pref: 1.0,
        start,
        goal,
    };
    let frames = (0..=steps)
        .map(|k| {
            let s = k as f64 / steps.max(1) as f64;
            Frame {
                t: 0.25 * k as f64,
                robot: [0.0, -4.0 + 8.0 * s, 0.0, 1.0, 1.5],
                humans: vec![[2.0, 0.0, 0.0, 0.0], [-3.0 + 2.0 * s, 3.0, 0.5, 0.0]],
            }
        })
        .collect();
    let steps = (0..steps)
        .map(|_| StepRecord {
            action: Action::Holonomic { vx: 0.0, vy: 1.0 },
            reward: 0.0,
            reward_vector: RewardVector::default(),
            outcome: Outcome::Nothing,
            d_min: Some(1.0),
            policy_info: Some(PolicyInfo {
                attention: Some(vec![0.7, 0.3]),
                value: Some(0.5),
                action_values: None,
            }),
        })
        .collect();
    EpisodeLog {
        case: CaseId {
            phase: Phase::Test,
            case,
            seed: 1000 + case,
            scenario: ScenarioKind::CircleCrossing,
        },
        policy: "sarl".into(),
        time_step: 0.25,
        discomfort_dist: 0.2,
        robot: spec([0.0, -4.0], [0.0, 4.0]),
        humans: vec![spec([2.0, 0.0], [2.0, 0.0]), spec([-3.0, 3.0], [-1.0, 3.0])],
        obstacles: vec![vec![[2.5, -3.5], [3.5, -3.5], [3.5, -2.5], [2.5, -2.5]]],
        frames,
        steps,
        outcome: Outcome::ReachGoal,
        time: 0.25 * 20.0,
        human_goal_times: vec![None, None],
    }
}

fn record(case: u64) -> Value {
    serde_json::to_value(episode(case, 20)).unwrap()
}

fn line(v: &Value) -> String {
    format!("{}\n", serde_json::to_string(v).unwrap())
}

/// A JSON pointer edit of the good record of case 0.
fn edited(pointer: &str, value: Value) -> String {
    let mut v = record(0);
    *v.pointer_mut(pointer)
        .unwrap_or_else(|| panic!("no {pointer}")) = value;
    line(&v)
}

/// What a refused input's error must show.
enum Want {
    /// An `EpisodeField` error on this field (and a substring of the message).
    Field(&'static str, &'static str),
    /// Any error whose message has all these substrings.
    Text(&'static [&'static str]),
}

fn expect(name: &str, r: Result<impl std::fmt::Debug, RenderError>, want: &Want) {
    let e = match r {
        Ok(v) => panic!("{name}: accepted: {v:?}"),
        Err(e) => e,
    };
    let msg = e.to_string();
    match want {
        Want::Field(field, text) => match &e {
            RenderError::EpisodeField { field: f, .. } => {
                assert_eq!(f, field, "{name}: {msg}");
                assert!(msg.contains(text), "{name}: `{text}` not in: {msg}");
                assert!(msg.contains("e.jsonl line"), "{name}: no file/line: {msg}");
            }
            other => panic!("{name}: not an EpisodeField error: {other:?}"),
        },
        Want::Text(parts) => {
            for p in *parts {
                assert!(msg.contains(p), "{name}: `{p}` not in: {msg}");
            }
        }
    }
}

#[test]
fn malformed_episode_logs_are_refused_naming_line_case_field_and_range() {
    let good = line(&record(0));
    let two = format!("{}{}", line(&record(0)), line(&record(1)));
    let mut cut = two.clone();
    cut.truncate(two.len() - 200);
    let mut demos = json!({"format": "socnav-demos", "version": 1, "map": "office"});
    demos["source"] = json!("expert");
    let rows: Vec<(&str, String, Want)> = vec![
        (
            "coordinate beyond the bound",
            edited("/frames/12/humans/1/0", json!(1e6)),
            Want::Field(
                "frames[12].humans[1].px",
                "= 1e6 is outside the accepted range [-100000, 100000] m",
            ),
        ),
        (
            "robot goal beyond the bound",
            edited("/robot/goal/1", json!(-2e5)),
            Want::Field("robot.goal[1]", "[-100000, 100000]"),
        ),
        (
            "obstacle vertex beyond the bound",
            edited("/obstacles/0/2/0", json!(1e300)),
            Want::Field("obstacles[0][2][0]", "outside"),
        ),
        (
            "radius of 1e6",
            edited("/humans/1/radius", json!(1e6)),
            Want::Field("humans[1].radius", "[0, 10000] m"),
        ),
        (
            "negative radius",
            edited("/robot/radius", json!(-0.3)),
            Want::Field(
                "robot.radius",
                "-0.3 is outside the accepted range [0, 10000] m",
            ),
        ),
        (
            "zero time step",
            edited("/time_step", json!(0.0)),
            Want::Field("time_step", "(0, 10] s"),
        ),
        (
            "negative discomfort distance",
            edited("/discomfort_dist", json!(-1.0)),
            Want::Field("discomfort_dist", "[0, 10000]"),
        ),
        (
            "negative time",
            edited("/frames/3/t", json!(-5.0)),
            Want::Field("frames[3].t", "-5 is outside the accepted range [0, 1e7] s"),
        ),
        (
            "attention weights for the wrong number of humans",
            edited("/steps/4/policy_info/attention", json!([1.0])),
            Want::Field("steps[4].policy_info.attention", "1 weights for 2 humans"),
        ),
        (
            "a frame missing a human",
            edited("/frames/7/humans", json!([[0.0, 0.0, 0.0, 0.0]])),
            Want::Field("frames[7].humans", "frame 7 has 1 humans, the episode 2"),
        ),
        (
            "no frames",
            edited("/frames", json!([])),
            Want::Field("frames", "no frames"),
        ),
        (
            "frames and steps disagree",
            edited("/steps", json!([])),
            Want::Field("frames", "21 frames for 0 steps"),
        ),
        (
            "a policy name of a megabyte",
            edited("/policy", json!("x".repeat(1 << 20))),
            Want::Field("policy", "1048576 characters"),
        ),
        (
            "duplicate cases",
            format!("{}{}", line(&record(4)), line(&record(4))),
            Want::Field("case.case", "case 4 is also on line 1"),
        ),
        (
            "a coordinate as a string",
            edited("/frames/2/robot/0", json!("0.5")),
            Want::Text(&[
                "e.jsonl:1",
                "at `frames[2].robot[0]`",
                "invalid type: string",
            ]),
        ),
        (
            "a number beyond f64 (inf)",
            good.replacen("\"time_step\":0.25", "\"time_step\":1e999", 1),
            Want::Text(&["e.jsonl:1", "at `time_step`", "out of range"]),
        ),
        (
            "NaN is not JSON",
            good.replacen("\"time_step\":0.25", "\"time_step\":NaN", 1),
            Want::Text(&["e.jsonl:1", "not JSON", "at `time_step`"]),
        ),
        (
            "missing field",
            {
                let mut v = record(0);
                v.as_object_mut().unwrap().remove("discomfort_dist");
                line(&v)
            },
            Want::Text(&["e.jsonl:1", "missing field `discomfort_dist`"]),
        ),
        (
            "unknown outcome name",
            edited("/steps/5/outcome/kind", json!("exploded")),
            Want::Text(&[
                "e.jsonl:1",
                "at `steps[5].outcome.kind`",
                "unknown variant `exploded`",
            ]),
        ),
        (
            "unknown phase",
            edited("/case/phase", json!("holiday")),
            Want::Text(&["at `case.phase`", "unknown variant `holiday`"]),
        ),
        (
            "wrong type for frames",
            edited("/frames", json!({"a": 1})),
            Want::Text(&["at `frames`", "invalid type: map"]),
        ),
        (
            "truncated last line",
            cut,
            Want::Text(&["e.jsonl:2", "truncated episode record"]),
        ),
        (
            "empty file",
            String::new(),
            Want::Text(&["e.jsonl holds no episode records"]),
        ),
        (
            "a file of blank lines",
            "\n\n   \n\t\n".into(),
            Want::Text(&["e.jsonl holds no episode records"]),
        ),
        (
            "NUL padding after a crash",
            format!("{good}\0\0\0\0\0\0\0\0"),
            Want::Text(&["e.jsonl:2", "NUL byte at column 1"]),
        ),
        (
            "a stray line",
            format!("{good}\u{ff}\n"),
            Want::Text(&["e.jsonl:2", "not JSON"]),
        ),
        (
            "goal-seeking demonstrations",
            format!("{}\n", demos),
            Want::Text(&["e.jsonl:1", "goal-seeking demonstrations"]),
        ),
        (
            "another JSON object",
            "{\"hello\": 1}\n".into(),
            Want::Text(&["e.jsonl:1", "keys are hello"]),
        ),
        (
            "a JSON array",
            "[1, 2, 3]\n".into(),
            Want::Text(&["e.jsonl:1", "not a valid episode record at `[0]`"]),
        ),
        (
            "deep nesting",
            format!("{{\"policy\": {}", "[".repeat(100_000)),
            Want::Text(&["e.jsonl:1", "at `policy`", "invalid type: sequence"]),
        ),
    ];
    for (name, text, want) in &rows {
        expect(name, parse_episodes(text.as_bytes(), "e.jsonl"), want);
    }
    // Not UTF-8 proper: a byte that no UTF-8 string holds.
    let mut bytes = good.clone().into_bytes();
    bytes.extend_from_slice(b"{\"a\": \xff}\n");
    expect(
        "invalid UTF-8",
        parse_episodes(&bytes, "e.jsonl"),
        &Want::Text(&["e.jsonl:2", "not UTF-8 text (invalid byte at column 7)"]),
    );
    // And a good file still loads, one record per case.
    let logs = parse_episodes(two.as_bytes(), "e.jsonl").unwrap();
    assert_eq!(logs.len(), 2);
}

#[test]
fn a_100_mb_train_csv_line_is_refused_fast_naming_the_line() {
    let dir = std::env::temp_dir().join(format!("socnav-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A 100 MB line of one train.csv row repeated without newlines.
    let csv = dir.join("train.csv");
    let mut text = String::from("stage,episode,outcome\n");
    text.push_str(&"rl,".repeat(35_000_000));
    std::fs::write(&csv, &text).unwrap();
    let start = Instant::now();
    let e = socnav_render::train_csv::read(&csv)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("train.csv:2") && e.contains("longer than 64"),
        "{e}"
    );
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

const HEAD: &str = "stage,episode,outcome,time,discounted_return,epsilon,loss,success_rate,collision_rate,timeout_rate,nav_time,total_reward,wall_seconds,steps_per_second\n";

#[test]
fn malformed_train_csv_is_refused_naming_line_and_column() {
    let rl = "rl,0,collision,4,-0.18,0.5,0.002,,,,,,310.0,700\n";
    let rows: Vec<(&str, Vec<u8>, &[&str])> = vec![
        ("empty", Vec::new(), &["t.csv:1", "empty file"]),
        (
            "blank lines",
            b"\n \n\n".to_vec(),
            &["t.csv:1", "empty file"],
        ),
        ("header only", HEAD.into(), &["t.csv:1", "no data rows"]),
        (
            "NUL-padded",
            format!("{HEAD}{rl}\0\0\0\0").into_bytes(),
            &["t.csv:3", "NUL byte"],
        ),
        (
            "NUL inside a row",
            format!("{HEAD}rl,0,collision,4,-0.18,0.5,0.0\x0002,,,,,,310.0,700\n").into_bytes(),
            &["t.csv:2", "NUL byte at column 31"],
        ),
        (
            "not UTF-8",
            [HEAD.as_bytes(), b"rl,0,coll\xffsion,4,,,,,,,,,1,1\n"].concat(),
            &["t.csv:2", "not UTF-8"],
        ),
        (
            "NaN loss",
            format!("{HEAD}rl,0,collision,4,-0.18,0.5,NaN,,,,,,310.0,700\n").into_bytes(),
            &["t.csv:2", "column `loss`", "not a finite number"],
        ),
        (
            "inf return",
            format!("{HEAD}rl,0,collision,4,inf,0.5,0.1,,,,,,310.0,700\n").into_bytes(),
            &["t.csv:2", "column `discounted_return`", "not a finite"],
        ),
        (
            "rate above 1",
            format!("{HEAD}val,0,,,,,,1.2,0,0,10.9,0.24,309.0,\n").into_bytes(),
            &["t.csv:2", "column `success_rate`", "[0, 1]"],
        ),
        (
            "negative loss",
            format!("{HEAD}rl,0,collision,4,-0.18,0.5,-1,,,,,,310.0,700\n").into_bytes(),
            &["t.csv:2", "column `loss`", ">= 0"],
        ),
        (
            "epsilon as text",
            format!("{HEAD}rl,0,collision,4,-0.18,high,0.1,,,,,,310.0,700\n").into_bytes(),
            &["t.csv:2", "column `epsilon`", "`high` is not a number"],
        ),
        (
            "negative episode",
            format!("{HEAD}rl,-3,collision,4,-0.18,0.5,0.1,,,,,,310.0,700\n").into_bytes(),
            &["t.csv:2", "column `episode`", "whole number"],
        ),
        (
            "unknown outcome",
            format!("{HEAD}rl,0,exploded,4,-0.18,0.5,0.1,,,,,,310.0,700\n").into_bytes(),
            &["t.csv:2", "unknown outcome `exploded`"],
        ),
        (
            "unknown stage",
            format!("{HEAD}party,0,,,,,,,,,,,1,\n").into_bytes(),
            &["t.csv:2", "unknown stage `party`"],
        ),
        (
            "truncated row",
            format!("{HEAD}{rl}rl,1,reach").into_bytes(),
            &["t.csv:3", "truncated line?"],
        ),
        (
            "a row of a megabyte of commas",
            format!("{HEAD}{}\n", ",".repeat(1 << 20)).into_bytes(),
            &["t.csv:2", "longer than 64 KiB"],
        ),
        (
            "missing column",
            b"stage,outcome\nrl,timeout\n".to_vec(),
            &["t.csv:1", "missing column `episode`"],
        ),
    ];
    for (name, bytes, parts) in &rows {
        let e = match socnav_render::train_csv::parse_bytes(bytes, "t.csv") {
            Ok(v) => panic!("{name}: accepted {v:?}"),
            Err(e) => e.to_string(),
        };
        for p in *parts {
            assert!(e.contains(p), "{name}: `{p}` not in: {e}");
        }
    }
}

fn metrics() -> Value {
    json!({"episodes": 100, "success_rate": 0.9, "success_rate_ci": [0.85, 0.95],
        "collision_rate": 0.1, "collision_rate_ci": [0.05, 0.15], "timeout_rate": 0.0,
        "timeout_rate_ci": [0.0, 0.04], "nav_time": 10.5, "nav_time_ci": [10.0, 11.0],
        "discounted_reward": 0.3, "discounted_reward_ci": [0.29, 0.31],
        "discomfort_frequency": 0.01, "discomfort_frequency_ci": [0.005, 0.02],
        "min_separation_in_danger": 0.15, "path_length": 9.7, "spl": 0.8, "spl_ci": [0.75, 0.85],
        "jerk": 1.0, "intimate_intrusion": 0.0, "personal_intrusion": 0.02,
        "crowdnav_danger_frequency": 0.01})
}

#[test]
fn malformed_metrics_json_is_refused_naming_the_field() {
    use socnav_render::eval_plot::parse_metrics;
    let with = |key: &str, v: Value| {
        let mut m = metrics();
        m[key] = v;
        m.to_string().into_bytes()
    };
    let without = |key: &str| {
        let mut m = metrics();
        m.as_object_mut().unwrap().remove(key);
        m.to_string().into_bytes()
    };
    // (case, bytes, field when it is a range error, substrings)
    type Row<'a> = (&'a str, Vec<u8>, Option<&'a str>, &'a [&'a str]);
    let rows: Vec<Row> = vec![
        (
            "missing key",
            without("nav_time"),
            None,
            &["m.json", "missing field `nav_time`"],
        ),
        (
            "string rate",
            with("success_rate", json!("0.9")),
            None,
            &["m.json", "at `success_rate`", "invalid type: string"],
        ),
        (
            "null rate",
            with("collision_rate", Value::Null),
            None,
            &["at `collision_rate`", "invalid type: null"],
        ),
        (
            "NaN token",
            metrics().to_string().replace("0.3,", "NaN,").into_bytes(),
            None,
            &["m.json", "not JSON"],
        ),
        (
            "rate of 5",
            with("success_rate", json!(5.0)),
            Some("success_rate"),
            &["`success_rate` = 5 is outside its range (must be in [0, 1])"],
        ),
        (
            "negative nav time",
            with("nav_time", json!(-1.0)),
            Some("nav_time"),
            &[">= 0"],
        ),
        (
            "interval upside down",
            with("success_rate_ci", json!([0.95, 0.85])),
            Some("success_rate_ci"),
            &["lower end above its upper end"],
        ),
        (
            "interval out of range",
            with("collision_rate_ci", json!([-0.5, 0.2])),
            Some("collision_rate_ci[0]"),
            &["[0, 1]"],
        ),
        (
            "short interval",
            with("timeout_rate_ci", json!([0.1])),
            None,
            &["at `timeout_rate_ci`", "invalid length 1"],
        ),
        (
            "zero episodes",
            with("episodes", json!(0)),
            Some("episodes"),
            &["no episodes"],
        ),
        (
            "negative episodes",
            with("episodes", json!(-3)),
            None,
            &["at `episodes`", "invalid value"],
        ),
        (
            "SPL above 1",
            with("spl", json!(1.5)),
            Some("spl"),
            &["[0, 1]"],
        ),
        (
            "empty file",
            Vec::new(),
            None,
            &["m.json", "truncated metrics file"],
        ),
        (
            "NUL padded",
            [metrics().to_string().as_bytes(), b"\0\0\0"].concat(),
            None,
            &["m.json", "NUL byte"],
        ),
        (
            "not UTF-8",
            b"{\"episodes\": \xff}".to_vec(),
            None,
            &["m.json", "not UTF-8"],
        ),
        (
            "truncated",
            metrics().to_string().as_bytes()[..60].to_vec(),
            None,
            &["m.json", "truncated metrics file"],
        ),
        (
            "an array",
            b"[1, 2]".to_vec(),
            None,
            &["m.json", "invalid length 2"],
        ),
    ];
    for (name, bytes, field, parts) in &rows {
        let e = match parse_metrics(bytes, "m.json") {
            Ok(v) => panic!("{name}: accepted {v:?}"),
            Err(e) => e,
        };
        let msg = e.to_string();
        if let Some(f) = field {
            match &e {
                RenderError::JsonField { field: got, .. } => assert_eq!(got, f, "{name}: {msg}"),
                other => panic!("{name}: not a JsonField error: {other:?}"),
            }
        }
        for p in *parts {
            assert!(msg.contains(p), "{name}: `{p}` not in: {msg}");
        }
    }
    assert!(parse_metrics(metrics().to_string().as_bytes(), "m.json").is_ok());
}

fn render_all(log: &EpisodeLog, name: &str) -> Duration {
    let dir = std::env::temp_dir().join(format!("socnav-hostile-{name}-{}", std::process::id()));
    let start = Instant::now();
    for ext in ["gif", "png", "svg"] {
        socnav_render::render_episode(
            log,
            &dir.join(format!("e.{ext}")),
            &ReplayOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{name} .{ext}: {e}"));
    }
    let took = start.elapsed();
    std::fs::remove_dir_all(&dir).unwrap();
    took
}

#[test]
fn values_at_the_accepted_bounds_render_to_gif_and_png_fast() {
    // One human far away at the coordinate bound: the view fits everything and the grid
    // coarsens to a few lines (it was one line per metre: 2e5 lines).
    let mut far = episode(0, 20);
    for f in &mut far.frames {
        f.humans[1][0] = MAX_COORD;
        f.humans[1][1] = -MAX_COORD;
    }
    // A human with the largest radius, and the largest discomfort ring.
    let mut big = episode(1, 20);
    big.humans[0].radius = MAX_LENGTH;
    big.discomfort_dist = MAX_LENGTH;
    // A tiny view (zero radii, everything at one spot) with the discomfort ring at the
    // bound: a dashed ring of ~1e7 px radius around the robot.
    let mut tiny = episode(2, 20);
    tiny.robot.radius = 0.0;
    for h in &mut tiny.humans {
        h.radius = 0.0;
        h.start = [0.0, 0.0];
        h.goal = [0.0, 0.0];
    }
    tiny.robot.start = [0.0, 0.0];
    tiny.robot.goal = [0.0, 0.0];
    tiny.obstacles.clear();
    for f in &mut tiny.frames {
        f.robot[0] = 0.0;
        f.robot[1] = 0.0;
        f.humans = vec![[0.0; 4]; 2];
    }
    tiny.discomfort_dist = MAX_LENGTH;
    // A zig-zag robot path across the whole view at every step (each frame draws at most
    // MAX_PATH_POINTS of it).
    let mut zig = episode(3, 300);
    for (k, f) in zig.frames.iter_mut().enumerate() {
        f.robot[0] = if k % 2 == 0 { -MAX_COORD } else { MAX_COORD };
    }
    for (name, log) in [("far", &far), ("big", &big), ("tiny", &tiny), ("zig", &zig)] {
        socnav_render::episodes::check(log).unwrap();
        let took = render_all(log, name);
        // A hang guard, not a benchmark: these took minutes before the fix.
        assert!(took < Duration::from_secs(10), "{name}: {took:?}");
    }
}

#[test]
fn beyond_the_bounds_in_memory_logs_are_refused_not_drawn() {
    let mut log = episode(0, 20);
    log.frames[12].humans[1][0] = 1e9;
    let e = socnav_render::render_episode(
        &log,
        &std::env::temp_dir().join("socnav-hostile-never.gif"),
        &ReplayOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("case 0") && e.contains("frames[12].humans[1].px = 1e9 is outside"),
        "{e}"
    );
    let mut log = episode(0, 20);
    log.robot.radius = f64::NAN;
    assert!(Scene::new(&log, FrameStyle::default()).is_err());
}

#[test]
fn the_rasteriser_clips_huge_shapes_to_the_canvas_and_draws_their_visible_part() {
    let (w, h) = (400u32, 300u32);
    let px = |c: &Canvas, x: u32, y: u32| {
        let p = c.pixmap.pixel(x, y).unwrap();
        (p.red(), p.green(), p.blue())
    };
    let robot = (theme::ROBOT.0, theme::ROBOT.1, theme::ROBOT.2);
    let white = (255, 255, 255);
    let start = Instant::now();
    for r in [1e4f32, 1e6, 1e7, 1e9, 1e20] {
        // A disc that covers the canvas, one that misses it.
        let mut c = Canvas::new(w, h);
        c.disc(200.0, 150.0, r, theme::ROBOT);
        assert_eq!(px(&c, 0, 0), robot, "r {r}");
        let mut c = Canvas::new(w, h);
        c.disc(-r - 10.0, 150.0, r, theme::ROBOT);
        assert_eq!(px(&c, 0, 150), white, "r {r}");
        let mut c = Canvas::new(w, h);
        c.ring(200.0, 150.0, r, 2.0, theme::INK, Some([4.0, 3.0]));
        assert_eq!(px(&c, 0, 0), white, "r {r}");
        if r > 1e7 {
            // f32 cannot place an edge 1e9 px away to the pixel; the rest is about time.
            let mut c = Canvas::new(w, h);
            c.disc(200.0, 100.0 + r, r, theme::ROBOT);
            c.ring(200.0, 100.0 + r, r, 2.0, theme::INK, Some([4.0, 3.0]));
            continue;
        }
        // A disc whose top edge is the line y = 100: filled below, background above.
        let mut c = Canvas::new(w, h);
        c.disc(200.0, 100.0 + r, r, theme::ROBOT);
        assert_eq!(px(&c, 200, 150), robot, "r {r}");
        assert_eq!(px(&c, 5, 290), robot, "r {r}");
        assert_eq!(px(&c, 200, 50), white, "r {r}");
        // A dashed ring crossing the canvas: some ink near y = 100, none elsewhere.
        let mut c = Canvas::new(w, h);
        c.ring(200.0, 100.0 + r, r, 2.0, theme::INK, Some([4.0, 3.0]));
        let inked = |y: u32| (0..w).filter(|&x| px(&c, x, y) != white).count();
        assert!(
            inked(100) > 100 && inked(100) < 350,
            "r {r}: {}",
            inked(100)
        );
        assert_eq!(inked(150) + inked(50), 0, "r {r}");
    }
    // A segment to 1e9 (and beyond f32's range) is drawn over its visible part.
    let mut c = Canvas::new(w, h);
    c.polyline(&[(10.0, 150.0), (1e9, 150.0)], 2.0, theme::INK);
    assert_ne!(px(&c, 390, 150), white);
    assert_ne!(px(&c, 20, 150), white);
    let mut c = Canvas::new(w, h);
    // A non-finite point breaks the line: the segments touching it are left out.
    c.polyline(
        &[
            (10.0, 150.0),
            (f32::INFINITY, 150.0),
            (200.0, 10.0),
            (300.0, 10.0),
        ],
        2.0,
        theme::INK,
    );
    assert_eq!(px(&c, 20, 150), white);
    assert_ne!(px(&c, 250, 10), white);
    c.dashed(&[(-1e9, 200.0), (1e9, 200.0)], 2.0, theme::INK, [4.0, 3.0]);
    let dashes = (0..w).filter(|&x| px(&c, x, 200) != white).count();
    assert!(dashes > 150 && dashes < 320, "{dashes}");
    // A polygon with far vertices fills its visible part.
    let mut c = Canvas::new(w, h);
    c.polygon(
        &[(-1e9, -1e9), (1e9, -1e9), (1e9, 150.0), (-1e9, 150.0)],
        Some(theme::OBSTACLE),
        Some((1.0, theme::INK)),
    );
    assert_eq!(
        px(&c, 200, 100),
        (theme::OBSTACLE.0, theme::OBSTACLE.1, theme::OBSTACLE.2)
    );
    assert_eq!(px(&c, 200, 200), white);
    c.rect(-1e30, -1e30, 2e30, 2e30, theme::GOAL);
    c.text(
        &"long label ".repeat(100_000),
        10.0,
        20.0,
        12.0,
        theme::INK,
        socnav_render::text::Align::Left,
    );
    c.text(
        "far",
        1e30,
        -1e30,
        12.0,
        theme::INK,
        socnav_render::text::Align::Right,
    );
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
}

fn finite_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        -2000.0f32..2000.0,
        -1e9f32..1e9,
        any::<f32>().prop_filter("finite", |v| v.is_finite()),
    ]
}

fn wide_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        -10.0f64..10.0,
        -2e5f64..2e5,
        -1e12f64..1e12,
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
        Just(0.0),
        Just(MAX_COORD),
        Just(MAX_LENGTH),
    ]
}

/// Every numeric leaf of `v`, as JSON pointers.
fn numbers(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Number(_) => out.push(at),
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                numbers(x, format!("{at}/{i}"), out);
            }
        }
        Value::Object(m) => {
            for (k, x) in m {
                numbers(x, format!("{at}/{k}"), out);
            }
        }
        _ => {}
    }
}

fn arb_json() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        wide_f64().prop_map(|f| json!(f)),
        any::<i64>().prop_map(|i| json!(i)),
        "[a-z_]{0,12}".prop_map(Value::String),
    ];
    leaf.prop_recursive(4, 32, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
            prop::collection::btree_map("[a-z_]{1,10}", inner, 0..6)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

const BOUND: Duration = Duration::from_secs(5);

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic_the_readers(bytes in prop::collection::vec(any::<u8>(), 0..2048)) {
        let start = Instant::now();
        let _ = parse_episodes(&bytes, "e.jsonl");
        let _ = socnav_render::train_csv::parse_bytes(&bytes, "t.csv");
        let _ = socnav_render::eval_plot::parse_metrics(&bytes, "m.json");
        let mut csv = HEAD.as_bytes().to_vec();
        csv.extend_from_slice(&bytes);
        let _ = socnav_render::train_csv::parse_bytes(&csv, "t.csv");
        prop_assert!(start.elapsed() < BOUND);
    }

    #[test]
    fn random_json_never_panics_the_readers(v in arb_json(), key in "[a-z_]{1,20}") {
        let start = Instant::now();
        let text = v.to_string();
        let _ = parse_episodes(text.as_bytes(), "e.jsonl");
        let _ = socnav_render::eval_plot::parse_metrics(text.as_bytes(), "m.json");
        // The same value spliced into good records.
        let mut rec = record(0);
        rec[key.as_str()] = v.clone();
        let _ = parse_episodes(line(&rec).as_bytes(), "e.jsonl");
        let mut m = metrics();
        m[key.as_str()] = v;
        let _ = socnav_render::eval_plot::parse_metrics(m.to_string().as_bytes(), "m.json");
        prop_assert!(start.elapsed() < BOUND);
    }

    #[test]
    fn random_numbers_in_a_record_are_refused_or_render_fast(
        edits in prop::collection::vec((any::<prop::sample::Index>(), wide_f64()), 1..6),
    ) {
        let mut rec = record(0);
        let mut leaves = Vec::new();
        numbers(&rec, String::new(), &mut leaves);
        for (i, v) in &edits {
            let p = i.get(&leaves);
            *rec.pointer_mut(p).unwrap() = json!(v);
        }
        let start = Instant::now();
        match parse_episodes(line(&rec).as_bytes(), "e.jsonl") {
            Ok(logs) => {
                let log = &logs[0];
                let opts = ReplayOptions {
                    style: FrameStyle { width: 160, ..FrameStyle::default() },
                    stride: 5,
                    ..ReplayOptions::default()
                };
                let scene = Scene::new(log, opts.style.clone()).unwrap();
                let _ = scene.draw(log.frames.len() / 2).png();
                socnav_render::replay::gif_bytes(log, &opts).unwrap();
                socnav_render::svg::trajectory_svg(log, 160).unwrap();
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains("e.jsonl"), "{}", msg);
            }
        }
        prop_assert!(start.elapsed() < BOUND, "{:?}", start.elapsed());
    }

    #[test]
    fn random_metrics_numbers_are_refused_or_plot(
        edits in prop::collection::vec((any::<prop::sample::Index>(), wide_f64()), 1..4),
    ) {
        let mut m = metrics();
        let mut leaves = Vec::new();
        numbers(&m, String::new(), &mut leaves);
        for (i, v) in &edits {
            let p: &String = i.get(&leaves);
            *m.pointer_mut(p).unwrap() = json!(v);
        }
        let start = Instant::now();
        if let Ok(m) = socnav_render::eval_plot::parse_metrics(m.to_string().as_bytes(), "m.json") {
            let _ = socnav_render::eval_plot::eval_bars(&[("a".into(), m)]).unwrap().png();
        }
        prop_assert!(start.elapsed() < BOUND);
    }

    #[test]
    fn random_train_csv_values_are_refused_or_plot(
        vals in prop::collection::vec((0usize..3, wide_f64(), 0usize..4), 1..40),
    ) {
        let mut s = String::from(HEAD);
        for (k, (stage, v, o)) in vals.iter().enumerate() {
            let outcome = ["reach_goal", "collision", "timeout", "bogus"][*o];
            match stage {
                0 => s.push_str(&format!("rl,{k},{outcome},4,{v},0.5,{},,,,,,1,1\n", v.abs())),
                1 => s.push_str(&format!("val,{k},,,,,,{v},0,0,1,{v},1,\n")),
                _ => s.push_str(&format!("il_epoch,{k},,,,,{v},,,,,,1,\n")),
            }
        }
        let start = Instant::now();
        if let Ok(log) = socnav_render::train_csv::parse(&s, "t.csv") {
            let _ = socnav_render::curves::learning_curves(&[("a".into(), log)], 5).unwrap().png();
        }
        prop_assert!(start.elapsed() < BOUND);
    }

    #[test]
    fn random_shapes_cost_at_most_a_canvas(
        shapes in prop::collection::vec((0usize..6, finite_f32(), finite_f32(), finite_f32(), finite_f32()), 1..24),
    ) {
        let mut c = Canvas::new(120, 90);
        let start = Instant::now();
        for (kind, a, b, r, d) in shapes {
            match kind {
                0 => c.disc(a, b, r.abs(), theme::ROBOT),
                1 => c.ring(a, b, r.abs(), 1.5, theme::RING, Some([4.0, 3.0])),
                2 => c.polyline(&[(a, b), (r, d), (d, a)], 2.0, theme::INK),
                3 => c.dashed(&[(a, b), (r, d)], 1.0, theme::GREY, [4.0, 3.0]),
                4 => c.polygon(&[(a, b), (r, d), (d, a), (b, r)], Some(theme::OBSTACLE), Some((1.0, theme::INK))),
                _ => c.rect(a, b, r, d, theme::GOAL),
            }
        }
        prop_assert!(start.elapsed() < BOUND, "{:?}", start.elapsed());
    }
}
