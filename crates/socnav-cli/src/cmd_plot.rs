//! `socnav plot train`, `socnav plot eval` and `socnav plot probes`: learning curves,
//! evaluation bar charts and the reward-predictor monitor as PNG files; and `socnav
//! report`, a Markdown report (tables, plots, configs, commands) over result directories.

use crate::cli::{PlotTrainArgs, ReportArgs};
use anyhow::{Context, Result};
use socnav_records::names::{file_or_in_dir, run};
use socnav_render::write_file_atomic;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The runs' labels ([`socnav_render::run_labels`]), the error naming `--labels`.
pub fn labels(dirs: &[PathBuf], given: &[String]) -> Result<Vec<String>> {
    socnav_render::run_labels(dirs, given).context("--labels")
}

/// Runs `socnav plot train`.
pub fn train(a: &PlotTrainArgs) -> Result<()> {
    let (start, dirs) = (Instant::now(), &a.dirs);
    let names = labels(dirs, &a.labels)?;
    let mut runs = Vec::new();
    for (d, l) in dirs.iter().zip(names) {
        runs.push((
            l,
            socnav_render::read_train_log(&file_or_in_dir(d, run::TRAIN_CSV))?,
        ));
    }
    let out = a.output.clone().unwrap_or_else(|| {
        let d = &dirs[0];
        if d.is_file() {
            d.with_file_name("train.png")
        } else {
            d.join("train.png")
        }
    });
    let canvas = socnav_render::learning_curves(&runs, a.window)?;
    write_file_atomic(&out, &canvas.png()).with_context(|| format!("writing {}", out.display()))?;
    eprintln!(
        "wrote {} ({:.2} s)",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Runs `socnav plot eval`.
pub fn eval(dirs: &[PathBuf], given: &[String], output: &Path) -> Result<()> {
    let names = labels(dirs, given)?;
    let mut runs = Vec::new();
    for (d, l) in dirs.iter().zip(names) {
        runs.push((l, socnav_render::read_dir_metrics(d)?));
    }
    let canvas = socnav_render::eval_bars(&runs)?;
    write_file_atomic(output, &canvas.png())?;
    eprintln!("wrote {}", output.display());
    Ok(())
}

/// Runs `socnav plot probes`.
pub fn probes(dir: &Path, output: Option<PathBuf>) -> Result<()> {
    let csv = file_or_in_dir(dir, run::PREDICTOR_CSV);
    let fits = socnav_render::read_probes(&csv).with_context(|| {
        format!(
            "{} is written by `socnav train --reward predictor`",
            csv.display()
        )
    })?;
    let out = output.unwrap_or_else(|| csv.with_file_name("probes.png"));
    let canvas = socnav_render::probes_figure(&fits)?;
    write_file_atomic(&out, &canvas.png()).with_context(|| format!("writing {}", out.display()))?;
    eprintln!("wrote {} ({} fits)", out.display(), fits.len());
    Ok(())
}

/// Runs `socnav report`.
/// `command` is the command line, quoted in the report.
pub fn report(args: ReportArgs, command: &str) -> Result<()> {
    let names = labels(&args.dirs, &args.labels)?;
    let mut runs = Vec::new();
    for (d, l) in args.dirs.iter().zip(&names) {
        runs.push(socnav_render::read_run(l, d)?);
    }
    let files = socnav_render::write_report(&runs, &args.output, args.window, command)?;
    eprintln!(
        "wrote {} and {} plot(s)",
        files.markdown.display(),
        files.images.len()
    );
    Ok(())
}
