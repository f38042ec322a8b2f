//! The viewer from real episode logs: the shipped SARL evaluated with its action values
//! logged, the log written and read back as `socnav eval` does, and the page built from it
//! carries every step's values; a malformed log is refused at generation, naming the line.
//! The goal-seeking logs' pages are tested in `view/goal.rs`.
//! With `SOCNAV_VIEW_OUT=DIR` the page and its log are kept there (the browser test opens
//! them).

use socnav_eval::{EvalFiles, Suite};
use socnav_learn::{RobotPolicyKind, RobotPolicySpec};
use socnav_sim::{EnvConfig, Phase};
use socnav_view::{load_episodes, viewer_html, write_viewer};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn out_dir(name: &str) -> PathBuf {
    let dir = match std::env::var_os("SOCNAV_VIEW_OUT") {
        Some(d) => PathBuf::from(d),
        None => std::env::temp_dir().join(format!("socnav-view-{name}-{}", std::process::id())),
    };
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_sarl_log_with_action_values_becomes_a_page_with_every_steps_values() {
    let mut spec = RobotPolicySpec::new(RobotPolicyKind::Sarl);
    spec.model = Some(root().join("models/sarl.safetensors"));
    let config = EnvConfig::default();
    let policies = spec.policies_logging(&config, true).unwrap();
    let suite = Suite {
        config,
        phase: Phase::Test,
        episodes: 3,
    };
    let ev = socnav_eval::evaluate(&suite, &policies, Some(1), &|_| {}).unwrap();
    let dir = out_dir("sarl");
    ev.write_files(
        &dir,
        EvalFiles {
            trajectories: true,
            config: false,
        },
    )
    .unwrap();
    let log = dir.join("episodes.jsonl");
    let episodes = load_episodes(&log, &[2, 0], Some("sarl")).unwrap();
    assert_eq!(episodes.len(), 2);
    let first = episodes[0]
        .crowd()
        .expect("a crowd log gives crowd episodes");
    assert_eq!(first.log.case.case, 2);
    assert!(episodes[0].label().starts_with("sarl: sarl, test case 2"));
    let cells = first.cells.as_ref().expect("the log carries action values");
    assert_eq!(cells.len(), 81);
    for s in &first.log.steps {
        let q = s
            .policy_info
            .as_ref()
            .unwrap()
            .action_values
            .as_ref()
            .unwrap();
        assert_eq!(q.len(), 81);
    }
    let html = viewer_html(&episodes, "SARL, test cases 2 and 0");
    assert!(html.contains("\"action_values\":["));
    let page = dir.join("view.html");
    write_viewer(&episodes, "SARL, test cases 2 and 0", &page).unwrap();
    assert_eq!(std::fs::read_to_string(&page).unwrap(), html);
    // All three cases when none is asked for; a missing case names the ones there are.
    assert_eq!(load_episodes(&log, &[], None).unwrap().len(), 3);
    let e = load_episodes(&log, &[7], None).unwrap_err().to_string();
    assert!(
        e.contains("no episode of case 7") && e.contains("0-2"),
        "{e}"
    );
}

#[test]
fn a_malformed_or_empty_log_is_refused_at_generation_naming_the_line() {
    let dir = out_dir("bad");
    let bad = dir.join("bad.jsonl");
    std::fs::write(&bad, "{\"case\": 3}\n").unwrap();
    let e = load_episodes(&bad, &[], None).unwrap_err().to_string();
    assert!(e.contains("bad.jsonl:1"), "{e}");
    let empty = dir.join("empty.jsonl");
    std::fs::write(&empty, "\n").unwrap();
    let e = load_episodes(&empty, &[], None).unwrap_err().to_string();
    assert!(e.contains("holds no episode records"), "{e}");
}

#[path = "view/goal.rs"]
mod goal;
