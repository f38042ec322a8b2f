//! `socnav render`: one episode of an `episodes.jsonl` file to GIF, MP4, PNG or SVG.

use crate::cli::RenderArgs;
use anyhow::{Context, Result};
use socnav_render::render_episode;
use std::time::Instant;

/// Runs `socnav render`.
pub fn run(args: RenderArgs) -> Result<()> {
    let start = Instant::now();
    let opts = &args.options;
    // Flags first: a bad --width should not wait for a large file to load.
    opts.check()?;
    socnav_render::replay::Format::of(&args.output)?;
    let log = socnav_render::episodes::load_case(&args.episodes, args.case)?;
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
