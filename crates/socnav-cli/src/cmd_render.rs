//! `socnav render`: one episode of an `episodes.jsonl` file to GIF, MP4, PNG or SVG; and
//! `socnav view`: the logs' episodes (the cases asked for) into one viewer page through
//! [`socnav_view::load_episodes`] and [`socnav_view::write_viewer`].

use crate::cli::{RenderArgs, ViewArgs};
use anyhow::{Context, Result};
use socnav_render::render_episode;
use std::path::Path;
use std::time::Instant;

/// Runs `socnav render`.
pub fn run(args: RenderArgs) -> Result<()> {
    let start = Instant::now();
    let opts = &args.options;
    // Flags first: a bad --width should not wait for a large file to load.
    opts.check()?;
    socnav_render::Format::of(&args.output)?;
    let log = socnav_render::load_case(&args.episodes, args.case)?;
    render_episode(&log, &args.output, opts)
        .with_context(|| format!("rendering case {} to {}", args.case, args.output.display()))?;
    eprintln!(
        "wrote {} (case {}, {}, {} steps, {:.2} s)",
        args.output.display(),
        args.case,
        log.outcome.name(),
        log.steps.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// A log's name in panel labels: its directory (`runs/sarl/episodes.jsonl` -> `sarl`).
fn log_name(path: &Path) -> String {
    path.parent()
        .and_then(|d| d.file_name())
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// Runs `socnav view`.
pub fn view(args: ViewArgs) -> Result<()> {
    let several = args.logs.len() > 1;
    let mut episodes = Vec::new();
    for log in &args.logs {
        let name = log_name(log);
        episodes.extend(socnav_view::load_episodes(
            log,
            &args.cases,
            several.then_some(name.as_str()),
        )?);
    }
    let title = args.title.unwrap_or_else(|| {
        let names: Vec<String> = args.logs.iter().map(|l| log_name(l)).collect();
        format!("socnav view: {}", names.join(" vs "))
    });
    socnav_view::write_viewer(&episodes, &title, &args.output)?;
    eprintln!(
        "wrote {} ({} episode(s)); open it in a browser",
        args.output.display(),
        episodes.len()
    );
    Ok(())
}
