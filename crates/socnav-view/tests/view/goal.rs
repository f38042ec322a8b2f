//! The viewer from goal-seeking episode logs: the expert's episodes on the cluttered map
//! logged as `socnav goal eval --log-episodes` writes them, told apart from crowd logs by
//! their format, shown as goal panels with every frame's sensors and every step's command;
//! a malformed goal log, or a log of an unknown format, is refused at generation naming the
//! line and the field. With `SOCNAV_VIEW_OUT=DIR` the page and its log are kept there (the
//! browser test opens them).

use super::out_dir;
use socnav_goal::{Expert, ExpertParams, GoalLogWriter, GoalMap, run_logged_episodes};
use socnav_view::{LogKind, load_episodes, log_kind, viewer_html, write_viewer};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Logs `episodes` expert episodes on the cluttered map into `DIR/NAME` (each test its own
/// file: they run at once, in one directory when kept).
fn goal_log(dir: &Path, name: &str, episodes: u64) -> PathBuf {
    let map = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/cluttered.toml");
    let map = Arc::new(GoalMap::load(&map).unwrap());
    let mut expert = Expert::new(&map, ExpertParams::default());
    let path = dir.join(name);
    let mut w = GoalLogWriter::create(&path).unwrap();
    run_logged_episodes(
        &map,
        1_000_000,
        episodes,
        &mut expert,
        "expert",
        &mut w,
        |_| {},
    )
    .unwrap();
    w.commit().unwrap()
}

#[test]
fn a_goal_log_becomes_a_page_of_goal_panels_with_every_frames_sensors_and_commands() {
    let dir = out_dir("goal");
    let log = goal_log(&dir, "goal-episodes.jsonl", 3);
    assert_eq!(log_kind(&log).unwrap(), LogKind::Goal);
    let episodes = load_episodes(&log, &[2, 0], None).unwrap();
    assert_eq!(episodes.len(), 2);
    let first = episodes[0]
        .as_goal()
        .expect("a goal log gives goal episodes");
    assert_eq!((first.log.episode, first.log.seed), (2, 1_000_002));
    assert_eq!(
        episodes[0].label(),
        "expert on cluttered, episode 2 (seed 1000002)"
    );
    assert!(
        first
            .log
            .frames
            .iter()
            .all(|f| f.readings.len() == first.log.sensors.bearings.len())
    );
    let html = viewer_html(&episodes, "expert on cluttered");
    assert!(html.contains("\"kind\":\"goal\""));
    assert!(html.contains("\"command\":["));
    assert!(html.contains("const SocnavGoal"));
    let page = dir.join("view-goal.html");
    write_viewer(&episodes, "expert on cluttered", &page).unwrap();
    assert_eq!(std::fs::read_to_string(&page).unwrap(), html);
    assert_eq!(load_episodes(&log, &[], Some("run")).unwrap().len(), 3);
    let e = load_episodes(&log, &[9], None).unwrap_err().to_string();
    assert!(
        e.contains("no episode of case 9") && e.contains("0-2"),
        "{e}"
    );
}

#[test]
fn a_malformed_goal_log_or_an_unknown_format_is_refused_at_generation_naming_line_and_field() {
    let dir = out_dir("goal-bad");
    let good = std::fs::read_to_string(goal_log(&dir, "good-goal.jsonl", 2)).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let mut v: serde_json::Value = serde_json::from_str(lines[1]).unwrap();
    v["frames"][5]["robot"][0] = serde_json::Value::from(1e9);
    let bad = dir.join("bad-goal.jsonl");
    std::fs::write(&bad, format!("{}\n\n{v}\n", lines[0])).unwrap();
    let e = load_episodes(&bad, &[], None).unwrap_err().to_string();
    assert!(
        e.contains("bad-goal.jsonl:3: episode 1: frames[5].robot[0] = 1000000000"),
        "{e}"
    );
    let mut v: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    v.as_object_mut().unwrap().remove("sensors");
    std::fs::write(&bad, format!("{v}\n")).unwrap();
    let e = load_episodes(&bad, &[], None).unwrap_err().to_string();
    assert!(
        e.contains("bad-goal.jsonl:1:") && e.contains("sensors"),
        "{e}"
    );
    let other = dir.join("demos.jsonl");
    std::fs::write(&other, "{\"format\":\"socnav-demos\",\"version\":1}\n").unwrap();
    let e = load_episodes(&other, &[], None).unwrap_err().to_string();
    assert!(
        e.contains("demos.jsonl: records of format \"socnav-demos\""),
        "{e}"
    );
}
