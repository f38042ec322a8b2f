//! `socnav report`: a Markdown report over result directories that reads well on a
//! code-hosting site — a metrics table with 95 % intervals, the bar chart and learning
//! curves as PNG files beside it, each run's exact command and resolved configuration.

use crate::error::{RenderError, Result, read_capped, text_of};
use crate::eval_plot::{EvalMetrics, eval_bars, metrics_path, read_metrics};
use crate::replay::write_atomic;
use crate::train_csv::TrainLog;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Largest accepted `config.toml`, `env.toml` or `run.json`, bytes.
pub const MAX_TEXT_BYTES: u64 = 4 << 20;

/// What was found in one result directory.
#[derive(Clone, Debug)]
pub struct RunRecord {
    /// Label in tables and legends.
    pub label: String,
    /// The directory.
    pub dir: PathBuf,
    /// `metrics.json` (or `test/metrics.json`).
    pub metrics: Option<EvalMetrics>,
    /// `train.csv`.
    pub train: Option<TrainLog>,
    /// `(file name, text)` of `config.toml`, `env.toml`.
    pub configs: Vec<(String, String)>,
    /// The command from `run.json`.
    pub command: Option<String>,
    /// Replays under `renders/`.
    pub renders: Vec<String>,
    /// Whether the directory holds the episode viewer (`view.html`, `eval --render-html`).
    pub viewer: bool,
}

/// Reads what a directory holds; an error when it has neither metrics nor `train.csv`.
pub fn read_run(label: &str, dir: &Path) -> Result<RunRecord> {
    if !dir.is_dir() {
        return Err(RenderError::Io {
            what: "reading",
            path: dir.display().to_string(),
            cause: std::io::Error::new(std::io::ErrorKind::NotFound, "not a directory"),
        });
    }
    let metrics = metrics_path(dir).map(|p| read_metrics(&p)).transpose()?;
    let csv = dir.join(socnav_records::names::run::TRAIN_CSV);
    let train = csv
        .is_file()
        .then(|| crate::train_csv::read(&csv))
        .transpose()?;
    if metrics.is_none() && train.is_none() {
        return Err(RenderError::Invalid(format!(
            "{}: neither metrics.json, test/metrics.json nor train.csv found",
            dir.display()
        )));
    }
    let mut configs = Vec::new();
    use socnav_records::names::run;
    for name in [run::CONFIG_TOML, run::ENV_TOML] {
        let p = dir.join(name);
        if p.is_file() {
            let bytes = read_capped(&p, MAX_TEXT_BYTES)?;
            let text = text_of(&bytes, &p.display().to_string())?;
            configs.push((name.to_string(), text.to_string()));
        }
    }
    let run_json = dir.join(socnav_records::names::eval::RUN_JSON);
    let command = if run_json.is_file() {
        let bytes = read_capped(&run_json, MAX_TEXT_BYTES)?;
        let text = text_of(&bytes, &run_json.display().to_string())?;
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| RenderError::Json {
            path: run_json.display().to_string(),
            message: socnav_records::describe(text, &e, "run record"),
        })?;
        v.get("command").and_then(|c| c.as_array()).map(|a| {
            let words: Vec<String> = a
                .iter()
                .filter_map(|w| w.as_str())
                .map(shell_word)
                .collect();
            words.join(" ")
        })
    } else {
        None
    };
    let mut renders: Vec<String> = std::fs::read_dir(dir.join("renders"))
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".gif"))
                .collect()
        })
        .unwrap_or_default();
    renders.sort();
    Ok(RunRecord {
        label: label.to_string(),
        dir: dir.to_path_buf(),
        metrics,
        train,
        configs,
        command,
        renders,
        viewer: dir.join("view.html").is_file(),
    })
}

fn shell_word(w: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c);
    // The binary as run (`target/release/socnav`) reads better as `socnav`.
    let w = if w.ends_with("/socnav") { "socnav" } else { w };
    if !w.is_empty() && w.chars().all(plain) {
        w.to_string()
    } else {
        format!("'{}'", w.replace('\'', r"'\''"))
    }
}

fn ci(v: f64, c: Option<[f64; 2]>, d: usize) -> String {
    match c {
        Some([a, b]) => format!("{v:.d$} [{a:.d$}, {b:.d$}]"),
        None => format!("{v:.d$}"),
    }
}

fn opt(v: Option<f64>, d: usize) -> String {
    v.map_or_else(|| "–".into(), |x| format!("{x:.d$}"))
}

/// The files a report wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReportFiles {
    /// `report.md`.
    pub markdown: PathBuf,
    /// The PNG plots.
    pub images: Vec<PathBuf>,
}

/// Writes `out/report.md` and its plots for `runs`; `command` is the command line shown
/// as how the report itself was made.
pub fn write_report(
    runs: &[RunRecord],
    out: &Path,
    window: usize,
    command: &str,
) -> Result<ReportFiles> {
    if runs.is_empty() {
        return Err(RenderError::Invalid("no directories to report on".into()));
    }
    std::fs::create_dir_all(out).map_err(RenderError::write(out))?;
    let mut files = ReportFiles {
        markdown: out.join("report.md"),
        ..ReportFiles::default()
    };
    let mut md = String::new();
    let _ = writeln!(md, "# socnav report\n\nMade by `{command}`.\n");
    let evals: Vec<(String, EvalMetrics)> = runs
        .iter()
        .filter_map(|r| r.metrics.clone().map(|m| (r.label.clone(), m)))
        .collect();
    if !evals.is_empty() {
        let _ = writeln!(
            md,
            "## Results\n\nPoint estimates with 95 % intervals in brackets (Wilson for rates, normal for means, cluster bootstrap for discomfort).\n"
        );
        let _ = writeln!(
            md,
            "| run | episodes | success | collision | timeout | nav time (s) | discounted return | discomfort freq. | min sep. in danger (m) | path length (m) | SPL |"
        );
        let _ = writeln!(
            md,
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        );
        for (label, m) in &evals {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                label.replace('|', "\\|"),
                m.episodes,
                ci(m.success_rate, Some(m.success_rate_ci), 3),
                ci(m.collision_rate, Some(m.collision_rate_ci), 3),
                ci(m.timeout_rate, Some(m.timeout_rate_ci), 3),
                ci(m.nav_time, m.nav_time_ci, 2),
                ci(m.discounted_reward, Some(m.discounted_reward_ci), 3),
                ci(m.discomfort_frequency, m.discomfort_frequency_ci, 3),
                opt(m.min_separation_in_danger, 3),
                opt(m.path_length, 2),
                opt(Some(m.spl), 3),
            );
        }
        let png = out.join("eval.png");
        write_atomic(&png, &eval_bars(&evals)?.png())?;
        files.images.push(png);
        let _ = writeln!(
            md,
            "\n![success, collision, navigation time and discomfort per run](eval.png)\n"
        );
    }
    let trains: Vec<(String, TrainLog)> = runs
        .iter()
        .filter_map(|r| r.train.clone().map(|t| (r.label.clone(), t)))
        .collect();
    if !trains.is_empty() {
        let png = out.join("train.png");
        write_atomic(
            &png,
            &crate::curves::learning_curves(&trains, window)?.png(),
        )?;
        files.images.push(png);
        let _ = writeln!(
            md,
            "## Learning curves\n\nMoving window of {window} RL episodes; circles are validation runs.\n\n![learning curves](train.png)\n"
        );
        let _ = writeln!(
            md,
            "| run | IL demonstrations | IL epochs | RL episodes | validations | final test success | training success, 3rd -> 4th quarter (noise) | flattened? |"
        );
        let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---|---|");
        for (label, t) in &trains {
            let (quarters, verdict) = match crate::learning_trend::trend(t) {
                Some(tr) => (
                    format!(
                        "{:.3} -> {:.3} ({:.3})",
                        tr.earlier.success, tr.last.success, tr.success_noise
                    ),
                    tr.verdict.label(),
                ),
                None => ("-".to_string(), "too few RL episodes"),
            };
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {quarters} | {verdict} |",
                label.replace('|', "\\|"),
                t.il_episodes,
                t.il_loss.len(),
                t.rl.len(),
                t.val.len(),
                opt(t.test.as_ref().and_then(|v| v.success_rate), 3)
            );
        }
        let _ = writeln!(
            md,
            "\nFlattened: the training success (exploration included) of the last quarter of the \
             RL episodes is within max({:.2}, its 95 % noise) of the third quarter's.",
            crate::learning_trend::FLAT_SUCCESS_TOLERANCE
        );
        md.push('\n');
    }
    let _ = writeln!(md, "## Runs\n");
    for r in runs {
        let _ = writeln!(md, "### {}\n\n- directory: `{}`", r.label, r.dir.display());
        match &r.command {
            Some(c) => {
                let _ = writeln!(md, "- command: `{c}`");
            }
            None => {
                let _ = writeln!(md, "- command: not recorded (no `run.json`)");
            }
        }
        if !r.renders.is_empty() {
            let list: Vec<String> = r.renders.iter().map(|n| format!("`renders/{n}`")).collect();
            let _ = writeln!(md, "- replays: {}", list.join(", "));
        }
        if r.viewer {
            let _ = writeln!(
                md,
                "- episode viewer: [`view.html`]({}) (open in a browser)",
                r.dir.join("view.html").display()
            );
        }
        md.push('\n');
        for (name, text) in &r.configs {
            let _ = writeln!(
                md,
                "<details><summary>{name}</summary>\n\n```toml\n{}\n```\n\n</details>\n",
                text.trim_end()
            );
        }
    }
    write_atomic(&files.markdown, md.as_bytes())?;
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shell_words_are_quoted_only_when_needed() {
        assert_eq!(shell_word("--episodes"), "--episodes");
        assert_eq!(shell_word("target/release/socnav"), "socnav");
        assert_eq!(shell_word("a b"), "'a b'");
        assert_eq!(shell_word("it's"), r"'it'\''s'");
    }

    #[test]
    fn the_training_table_says_whether_each_curve_has_flattened() {
        let run = |label: &str, outcomes: Vec<bool>| RunRecord {
            label: label.into(),
            dir: PathBuf::from(label),
            metrics: None,
            train: Some(TrainLog {
                rl: outcomes
                    .into_iter()
                    .enumerate()
                    .map(|(k, ok)| crate::train_csv::Episode {
                        episode: k,
                        outcome: if ok { "reach_goal" } else { "timeout" }.into(),
                        discounted_return: Some(if ok { 0.3 } else { -0.2 }),
                        epsilon: None,
                        loss: None,
                    })
                    .collect(),
                ..TrainLog::default()
            }),
            configs: Vec::new(),
            command: None,
            renders: Vec::new(),
            viewer: false,
        };
        // Half the episodes succeed for three quarters, all of them in the last one.
        let rising: Vec<bool> = (0..400).map(|k| k >= 300 || k % 2 == 0).collect();
        let flat: Vec<bool> = (0..400).map(|k| k % 2 == 0).collect();
        let runs = [
            run("rising", rising),
            run("flat", flat),
            run("short", vec![true; 20]),
        ];
        let out = std::env::temp_dir().join(format!("socnav-report-trend-{}", std::process::id()));
        let files = write_report(&runs, &out, 50, "socnav report").unwrap();
        let md = std::fs::read_to_string(&files.markdown).unwrap();
        std::fs::remove_dir_all(&out).unwrap();
        let row = |label: &str| {
            md.lines()
                .find(|l| l.starts_with(&format!("| {label} |")))
                .unwrap_or_else(|| panic!("no row for {label}:\n{md}"))
                .to_string()
        };
        assert!(
            row("rising").contains("0.500 -> 1.000") && row("rising").ends_with("| still rising |")
        );
        assert!(row("flat").ends_with("| flat |"), "{}", row("flat"));
        assert!(
            row("short").ends_with("| too few RL episodes |"),
            "{}",
            row("short")
        );
    }

    #[test]
    fn a_directory_without_results_is_a_clear_error() {
        let dir = std::env::temp_dir().join(format!("socnav-report-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = read_run("x", &dir).unwrap_err().to_string();
        assert!(e.contains("neither metrics.json"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(
            read_run("x", &dir)
                .unwrap_err()
                .to_string()
                .contains("not a directory")
        );
    }
}
