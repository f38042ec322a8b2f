//! The goal-seeking episode log end to end: episodes of the expert logged, written
//! atomically, read back identical; a malformed record is refused naming the line and the
//! field; nothing appears at the path before the writer commits.

use socnav_goal::{
    Expert, ExpertParams, GoalLogWriter, GoalMap, parse_goal_log, read_goal_log, run_episodes,
    run_logged_episodes,
};
use std::path::Path;
use std::sync::Arc;

fn map() -> Arc<GoalMap> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/cluttered.toml");
    Arc::new(GoalMap::load(&p).unwrap())
}

/// `episodes` expert episodes logged into `goal-episodes.jsonl` of a directory of
/// its own (`name`: the tests run at once).
fn logged(name: &str, episodes: u64) -> (tempdir::Dir, Vec<socnav_goal::EpisodeResult>) {
    let map = map();
    let dir = tempdir::Dir::new(name);
    let path = dir.0.join("goal-episodes.jsonl");
    let mut expert = Expert::new(&map, ExpertParams::default());
    let mut w = GoalLogWriter::create(&path).unwrap();
    let results =
        run_logged_episodes(&map, 5, episodes, &mut expert, "expert", &mut w, |_| {}).unwrap();
    assert!(!path.exists(), "nothing at the path before the commit");
    assert_eq!(w.written(), episodes as usize);
    assert_eq!(w.commit().unwrap(), path);
    (dir, results)
}

mod tempdir {
    pub struct Dir(pub std::path::PathBuf);
    impl Dir {
        pub fn new(name: &str) -> Self {
            let d =
                std::env::temp_dir().join(format!("socnav-goal-log-{name}-{}", std::process::id()));
            std::fs::create_dir_all(&d).unwrap();
            Self(d)
        }
    }
    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

#[test]
fn a_logged_run_reads_back_identical_and_logging_changes_no_episode() {
    let (dir, results) = logged("round-trip", 3);
    let path = dir.0.join("goal-episodes.jsonl");
    let logs = read_goal_log(&path).unwrap();
    assert_eq!(logs.len(), 3);
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), 3);
    for (line, log) in text.lines().zip(&logs) {
        assert_eq!(
            serde_json::to_string(log).unwrap(),
            line,
            "round trip is exact"
        );
    }
    let map = map();
    let mut expert = Expert::new(&map, ExpertParams::default());
    assert_eq!(run_episodes(&map, 5, 3, &mut expert, |_| {}), results);
    for (k, (log, r)) in logs.iter().zip(&results).enumerate() {
        assert_eq!((log.episode, log.seed), (k as u64, r.seed));
        assert_eq!((log.steps.len(), log.outcome), (r.steps, r.outcome));
        assert_eq!(log.map.name, "cluttered");
        assert_eq!(log.sensors.bearings.len(), 6);
    }
}

#[test]
fn a_malformed_record_is_refused_naming_the_line_and_the_field() {
    let (dir, _) = logged("malformed", 2);
    let text = std::fs::read_to_string(dir.0.join("goal-episodes.jsonl")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let with_second = |second: String| format!("{}\n{second}\n", lines[0]);
    let mut v: serde_json::Value = serde_json::from_str(lines[1]).unwrap();

    // A reading beyond the sensors' range.
    v["frames"][3]["readings"][2] = 7.5.into();
    let e = parse_goal_log(with_second(v.to_string()).as_bytes(), "bad.jsonl").unwrap_err();
    let e = e.to_string();
    assert!(
        e.starts_with("bad.jsonl:2: episode 1: frames[3].readings[2] = 7.5"),
        "{e}"
    );

    // A frame too few.
    let mut v: serde_json::Value = serde_json::from_str(lines[1]).unwrap();
    v["frames"].as_array_mut().unwrap().pop();
    let e = parse_goal_log(with_second(v.to_string()).as_bytes(), "bad.jsonl").unwrap_err();
    assert!(
        e.to_string().contains("bad.jsonl:2: episode 1: frames:"),
        "{e}"
    );

    // A mistyped field: the JSON path.
    let mut v: serde_json::Value = serde_json::from_str(lines[1]).unwrap();
    v["steps"][0]["command"] = "fast".into();
    let e = parse_goal_log(with_second(v.to_string()).as_bytes(), "bad.jsonl").unwrap_err();
    let e = e.to_string();
    assert!(
        e.starts_with("bad.jsonl:2:") && e.contains("steps[0].command"),
        "{e}"
    );

    // The same episode twice, a truncated line, an empty file, another format.
    let e = parse_goal_log(
        format!("{}\n{}\n", lines[0], lines[0]).as_bytes(),
        "d.jsonl",
    );
    assert!(
        e.unwrap_err()
            .to_string()
            .contains("d.jsonl:2: episode 0: episode = 0: also on line 1")
    );
    let e = parse_goal_log(&lines[0].as_bytes()[..200], "cut.jsonl").unwrap_err();
    assert!(
        e.to_string()
            .starts_with("cut.jsonl:1: truncated goal episode record"),
        "{e}"
    );
    let e = parse_goal_log(b"\n\n", "empty.jsonl").unwrap_err();
    assert!(
        e.to_string().contains("holds no goal episode records"),
        "{e}"
    );
    let mut v: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    v["format"] = "socnav-demos".into();
    let e = parse_goal_log(v.to_string().as_bytes(), "f.jsonl").unwrap_err();
    assert!(
        e.to_string()
            .contains("f.jsonl:1: episode 0: format: \"socnav-demos\""),
        "{e}"
    );
}
