//! `socnav view`, `eval --log-action-values --render-html`, `goal eval --log-episodes` (a
//! goal-seeking log the viewer draws) and `play --web`'s flags, run through the binary.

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

#[test]
fn goal_eval_log_episodes_writes_a_log_that_view_draws_and_view_refuses_a_broken_one() {
    let dir = TempDir::new("goal-eval-log");
    let (log, page) = (dir.path("g.jsonl"), dir.path("g.html"));
    let (map, log_s, page_s) = (
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../maps/open.toml")
            .display()
            .to_string(),
        log.display().to_string(),
        page.display().to_string(),
    );
    let eval = |extra: &[&str]| {
        let mut args = vec!["goal", "eval", "--policy", "expert", "--map", &map];
        args.extend_from_slice(&["--episodes", "2", "--json"]);
        args.extend_from_slice(extra);
        socnav(&args)
    };
    let plain = eval(&[]);
    let logged = eval(&["--log-episodes", &log_s]);
    assert!(logged.status.success(), "{}", text(&logged));
    assert_eq!(logged.stdout, plain.stdout, "the log changes no episode");
    let logs = socnav_goal::read_goal_log(&log).unwrap();
    assert_eq!(logs.iter().map(|l| l.episode).collect::<Vec<_>>(), [0, 1]);
    let o = socnav(&["view", &log_s, "--case", "1", "--output", &page_s]);
    assert!(o.status.success(), "{}", text(&o));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("\"kind\":\"goal\"") && html.contains("expert on open, episode 1"));
    let good = std::fs::read_to_string(&log).unwrap();
    let first = good.lines().next().unwrap();
    std::fs::write(&log, format!("{first}\n{}\n", &first[..first.len() / 2])).unwrap();
    let o = socnav(&["view", &log_s, "--output", &page_s]);
    assert!(
        !o.status.success() && text(&o).contains("g.jsonl:2: truncated goal episode record"),
        "{}",
        text(&o)
    );
    assert_eq!(
        std::fs::read_to_string(&page).unwrap(),
        html,
        "the old page stays"
    );
}
