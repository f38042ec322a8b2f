//! `socnav view`, `eval --log-action-values --render-html` and `play --web`'s flags, run
//! through the binary.

use super::{TempDir, socnav, text};
use std::path::Path;

fn model(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn eval_logs_action_values_and_view_writes_a_page_of_the_cases_asked_for() {
    let dir = TempDir::new("view");
    let out = dir.path("sarl");
    let o = socnav(&[
        "eval",
        "--policy",
        "sarl",
        "--model",
        &model("sarl.safetensors"),
        "--episodes",
        "3",
        "--log-action-values",
        "--render-html",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let page = std::fs::read_to_string(out.join("view.html")).unwrap();
    assert!(page.contains("\"action_values\":["));
    let log = out.join("episodes.jsonl");
    let view = dir.path("two.html");
    let o = socnav(&[
        "view",
        log.to_str().unwrap(),
        "--case",
        "2",
        "--case",
        "0",
        "--title",
        "two cases",
        "--output",
        view.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("2 episode(s)"), "{}", text(&o));
    let page = std::fs::read_to_string(&view).unwrap();
    assert!(page.contains("<title>two cases</title>"));
    let o = socnav(&[
        "view",
        log.to_str().unwrap(),
        "--case",
        "9",
        "--output",
        view.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(text(&o).contains("no episode of case 9"), "{}", text(&o));
    std::fs::write(dir.path("bad.jsonl"), "not json\n").unwrap();
    let o = socnav(&["view", dir.path("bad.jsonl").to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(text(&o).contains("bad.jsonl:1"), "{}", text(&o));
    // Scripted robots have no action values to log.
    let o = socnav(&[
        "eval",
        "--policy",
        "orca",
        "--episodes",
        "1",
        "--log-action-values",
        "--output",
        dir.path("orca").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("--log-action-values: only used by learned policies"),
        "{}",
        text(&o)
    );
}

#[test]
fn play_web_flags_are_checked_before_serving() {
    let map = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml");
    let o = socnav(&["play", "--map", map.to_str().unwrap(), "--port", "9000"]);
    assert!(!o.status.success());
    assert!(text(&o).contains("--web"), "{}", text(&o));
    let o = socnav(&[
        "play",
        "--web",
        "--script",
        "uu",
        "--map",
        map.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(text(&o).contains("cannot be used with"), "{}", text(&o));
    let o = socnav(&[
        "play",
        "--web",
        "--episodes",
        "0",
        "--map",
        map.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("--episodes must be at least 1"),
        "{}",
        text(&o)
    );
}
