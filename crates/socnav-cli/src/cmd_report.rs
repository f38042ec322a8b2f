//! `socnav report`: a Markdown report (tables, plots, configs, commands) over result
//! directories.

use crate::cli::ReportArgs;
use anyhow::Result;

/// Runs `socnav report`.
pub fn run(args: ReportArgs) -> Result<()> {
    let names = crate::cmd_plot::labels(&args.dirs, &args.labels)?;
    let mut runs = Vec::new();
    for (d, l) in args.dirs.iter().zip(&names) {
        runs.push(socnav_render::read_run(l, d)?);
    }
    let words: Vec<String> = std::env::args().collect();
    let mut command = words.join(" ");
    if let Some(rest) = command.split_once(' ').map(|(_, r)| r.to_string()) {
        command = format!("socnav {rest}");
    }
    let files = socnav_render::write_report(&runs, &args.output, args.window, &command)?;
    eprintln!(
        "wrote {} and {} plot(s)",
        files.markdown.display(),
        files.images.len()
    );
    Ok(())
}
