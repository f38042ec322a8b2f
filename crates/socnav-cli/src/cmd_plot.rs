//! `socnav plot train`, `socnav plot eval` and `socnav plot probes`: learning curves,
//! evaluation bar charts and the reward-predictor monitor as PNG files.

use anyhow::{Context, Result};
use socnav_render::replay::write_atomic;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The runs' labels ([`socnav_render::run_labels`]), the error naming `--labels`.
pub fn labels(dirs: &[PathBuf], given: &[String]) -> Result<Vec<String>> {
    socnav_render::run_labels(dirs, given).context("--labels")
}

fn csv_of(dir: &Path) -> PathBuf {
    if dir.is_file() {
        dir.to_path_buf()
    } else {
        dir.join(socnav_records::names::run::TRAIN_CSV)
    }
}

/// Runs `socnav plot train`.
pub fn train(
    dirs: &[PathBuf],
    given: &[String],
    output: Option<PathBuf>,
    window: usize,
) -> Result<()> {
    let start = Instant::now();
    let names = labels(dirs, given)?;
    let mut runs = Vec::new();
    for (d, l) in dirs.iter().zip(names) {
        runs.push((l, socnav_render::train_csv::read(&csv_of(d))?));
    }
    let out = output.unwrap_or_else(|| {
        let d = &dirs[0];
        if d.is_file() {
            d.with_file_name("train.png")
        } else {
            d.join("train.png")
        }
    });
    let canvas = socnav_render::curves::learning_curves(&runs, window)?;
    write_atomic(&out, &canvas.png()).with_context(|| format!("writing {}", out.display()))?;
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
        runs.push((l, socnav_render::eval_plot::read_dir_metrics(d)?));
    }
    let canvas = socnav_render::eval_plot::eval_bars(&runs)?;
    write_atomic(output, &canvas.png())?;
    eprintln!("wrote {}", output.display());
    Ok(())
}

/// Runs `socnav plot probes`.
pub fn probes(dir: &Path, output: Option<PathBuf>) -> Result<()> {
    let csv = if dir.is_file() {
        dir.to_path_buf()
    } else {
        dir.join(socnav_records::names::run::PREDICTOR_CSV)
    };
    let fits = socnav_render::probes_plot::read(&csv).with_context(|| {
        format!(
            "{} is written by `socnav train --reward predictor`",
            csv.display()
        )
    })?;
    let out = output.unwrap_or_else(|| csv.with_file_name("probes.png"));
    let canvas = socnav_render::probes_plot::probes_figure(&fits)?;
    write_atomic(&out, &canvas.png()).with_context(|| format!("writing {}", out.display()))?;
    eprintln!("wrote {} ({} fits)", out.display(), fits.len());
    Ok(())
}
