//! `socnav plot train`, `socnav plot eval` and `socnav plot probes`: learning curves,
//! evaluation bar charts and the reward-predictor monitor as PNG files.

use anyhow::{Context, Result, bail};
use socnav_render::write_file_atomic;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The label of a run: the given one, else the directory's name.
pub fn labels(dirs: &[PathBuf], given: &[String]) -> Result<Vec<String>> {
    if !given.is_empty() && given.len() != dirs.len() {
        bail!(
            "--labels has {} entries for {} directories; give one label per directory",
            given.len(),
            dirs.len()
        );
    }
    Ok(dirs
        .iter()
        .enumerate()
        .map(|(i, d)| {
            given.get(i).cloned().unwrap_or_else(|| {
                let d = if d.ends_with(socnav_records::names::run::TRAIN_CSV)
                    || d.ends_with(socnav_records::names::eval::METRICS_JSON)
                {
                    d.parent().unwrap_or(d)
                } else {
                    d.as_path()
                };
                d.file_name().map_or_else(
                    || d.display().to_string(),
                    |n| n.to_string_lossy().into_owned(),
                )
            })
        })
        .collect())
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
        runs.push((l, socnav_render::read_train_log(&csv_of(d))?));
    }
    let out = output.unwrap_or_else(|| {
        let d = &dirs[0];
        if d.is_file() {
            d.with_file_name("train.png")
        } else {
            d.join("train.png")
        }
    });
    let canvas = socnav_render::learning_curves(&runs, window)?;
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
    let csv = if dir.is_file() {
        dir.to_path_buf()
    } else {
        dir.join(socnav_records::names::run::PREDICTOR_CSV)
    };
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_default_to_directory_names_and_must_match_in_count() {
        let dirs = vec![
            PathBuf::from("runs/sarl"),
            PathBuf::from("runs/cadrl/train.csv"),
        ];
        assert_eq!(labels(&dirs, &[]).unwrap(), vec!["sarl", "cadrl"]);
        assert_eq!(
            labels(&dirs, &["A".into(), "B".into()]).unwrap(),
            vec!["A", "B"]
        );
        let e = labels(&dirs, &["A".into()]).unwrap_err().to_string();
        assert!(e.contains("one label per directory"), "{e}");
    }
}
