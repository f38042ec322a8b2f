//! Tests of `train.csv`: the schema round trip and the reader's checks.

use super::*;

const HEAD: &str = HEADER;

#[test]
fn stages_are_split_and_fields_parsed() {
    let text = format!(
        "{HEAD}il,0,reach_goal,12.75,0.26,,,,,,,,0.001,5\nil_epoch,0,,,,,0.01,,,,,,1.0,\nval,0,,,,,,0.93,0.07,0,10.9,0.24,309.0,\nrl,0,collision,4,-0.18,0.5,0.002,,,,,,310.0,700\nrl,1,reach_goal,11,0.3,0.49,0.001,,,,,,311.0,700\ntest,2,,,,,,1,0,0,10.7,0.33,400,\n"
    );
    let log = parse(&text, "t.csv").unwrap();
    assert_eq!(
        (
            log.il_episodes,
            log.il_loss.len(),
            log.rl.len(),
            log.val.len()
        ),
        (1, 1, 2, 1)
    );
    assert_eq!(log.rl[0].outcome, "collision");
    assert_eq!(log.rl[1].epsilon, Some(0.49));
    assert_eq!(log.val[0].success_rate, Some(0.93));
    assert_eq!(log.test.as_ref().unwrap().success_rate, Some(1.0));
    assert_eq!(log.wall_seconds, Some(400.0), "the last row's wall time");
    assert_eq!(log.rate("reach_goal", 10), vec![(0.0, 0.0), (1.0, 0.5)]);
}

#[test]
fn wall_time_is_the_last_logged_one_and_absent_without_the_column() {
    // The last row leaves wall_seconds empty: the time before it counts.
    let text = format!(
        "{HEAD}rl,0,collision,4,-0.18,0.5,0.002,,,,,,310.0,700\nrl,1,reach_goal,11,0.3,0.49,0.001,,,,,,,\n"
    );
    assert_eq!(parse(&text, "t.csv").unwrap().wall_seconds, Some(310.0));
    let old = "stage,episode,outcome\nrl,0,timeout\n";
    assert_eq!(parse(old, "t.csv").unwrap().wall_seconds, None);
}

#[test]
fn empty_or_headless_csv_is_an_error_naming_the_file() {
    let e = parse("", "runs/x/train.csv").unwrap_err().to_string();
    assert!(
        e.contains("runs/x/train.csv:1") && e.contains("empty"),
        "{e}"
    );
    let e = parse(HEAD, "t.csv").unwrap_err().to_string();
    assert!(e.contains("no data rows"), "{e}");
    let e = parse("foo,bar\n1,2\n", "t.csv").unwrap_err().to_string();
    assert!(e.contains("missing column `stage`"), "{e}");
}

#[test]
fn garbled_row_names_line_and_column() {
    let e = parse(
        &format!("{HEAD}rl,0,collision,4,abc,0.5,0.002,,,,,,310.0,700\n"),
        "t.csv",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("t.csv:2") && e.contains("discounted_return") && e.contains("abc"),
        "{e}"
    );
    let e = parse(&format!("{HEAD}rl,0,collision,4\n"), "t.csv")
        .unwrap_err()
        .to_string();
    assert!(e.contains("t.csv:2") && e.contains("truncated"), "{e}");
}

#[test]
fn values_outside_their_range_name_line_and_column() {
    let row = |s: &str| {
        parse(&format!("{HEAD}{s}\n"), "t.csv")
            .unwrap_err()
            .to_string()
    };
    let e = row("rl,0,collision,4,NaN,0.5,0.002,,,,,,310.0,700");
    assert!(
        e.contains("t.csv:2") && e.contains("`discounted_return`") && e.contains("finite"),
        "{e}"
    );
    let e = row("val,0,,,,,,1.5,0,0,10.9,0.24,309.0,");
    assert!(e.contains("`success_rate`") && e.contains("[0, 1]"), "{e}");
    let e = row("rl,0,exploded,4,0.1,0.5,0.002,,,,,,310.0,700");
    assert!(e.contains("unknown outcome `exploded`"), "{e}");
    let e = row("rl,99999999999,collision,4,0.1,0.5,0.002,,,,,,310.0,700");
    assert!(e.contains("`episode`"), "{e}");
}

#[test]
fn moving_mean_uses_a_trailing_window() {
    let v = [(0, 1.0), (1, 0.0), (2, 1.0), (3, 1.0)];
    let m = moving_mean(&v, 2);
    assert_eq!(m, vec![(0.0, 1.0), (1.0, 0.5), (2.0, 0.5), (3.0, 1.0)]);
}

#[test]
fn every_row_the_writer_makes_is_read_back_as_written() {
    let m = RowMetrics {
        success_rate: 0.9,
        collision_rate: 0.05,
        timeout_rate: 0.05,
        nav_time: 10.5,
        total_reward: 0.25,
    };
    let rows = [
        Row {
            stage: Stage::Il,
            outcome: Some("reach_goal"),
            time: Some(12.75),
            wall_seconds: 0.0015,
            ..Row::default()
        },
        Row {
            stage: Stage::IlEpoch,
            loss: Some(0.01),
            wall_seconds: 1.0,
            ..Row::default()
        },
        Row {
            stage: Stage::Val,
            metrics: Some(m),
            wall_seconds: 2.0,
            ..Row::default()
        },
        Row {
            stage: Stage::Rl,
            episode: 3,
            outcome: Some("timeout"),
            discounted_return: Some(-0.1),
            epsilon: Some(0.4),
            loss: Some(0.002),
            wall_seconds: 3.25,
            steps_per_second: Some(700.0),
            ..Row::default()
        },
        Row {
            stage: Stage::Test,
            episode: 4,
            metrics: Some(m),
            wall_seconds: 4.0,
            ..Row::default()
        },
    ];
    let text: String = std::iter::once(HEADER.to_string())
        .chain(rows.iter().map(Row::to_line))
        .collect();
    assert!(text.starts_with("stage,episode,"));
    assert!(
        text.contains("\nil,0,reach_goal,12.75,,,,,,,,,0.002,\n"),
        "{text}"
    );
    let log = parse(&text, "t.csv").unwrap();
    assert_eq!(
        (log.il_episodes, log.il_loss.as_slice()),
        (1, &[(0, 0.01)][..])
    );
    assert_eq!(log.val[0].success_rate, Some(0.9));
    assert_eq!(
        log.rl[0],
        Episode {
            episode: 3,
            outcome: "timeout".into(),
            discounted_return: Some(-0.1),
            epsilon: Some(0.4),
            loss: Some(0.002)
        }
    );
    assert_eq!(log.test.unwrap().total_reward, Some(0.25));
    assert_eq!(log.wall_seconds, Some(4.0));
    assert_eq!(
        Stage::ALL.map(Stage::name),
        ["il", "il_epoch", "rl", "val", "test"]
    );
}
