//! Reading the logs a viewer shows: every record checked by socnav-render's reader (the
//! error names the file and line, so a malformed log fails here and never reaches the
//! page as a blank canvas), then the episodes of the cases asked for, in that order.

use crate::data::ViewerEpisode;
use crate::error::ViewError;
use crate::html::viewer_html;
use std::path::Path;

/// The episodes of `path` (an `episodes.jsonl`) for `cases` (all of them when empty), each
/// labelled with its policy and case (and `name` when given, e.g. the run's directory).
pub fn load_episodes(
    path: &Path,
    cases: &[u64],
    name: Option<&str>,
) -> Result<Vec<ViewerEpisode>, ViewError> {
    let logs = socnav_render::read_episodes(path)?;
    // The reader refuses an empty log itself.
    let shown = path.display().to_string();
    if cases.is_empty() {
        return Ok(logs
            .into_iter()
            .map(|l| ViewerEpisode::labelled(l, name))
            .collect());
    }
    let mut out = Vec::with_capacity(cases.len());
    for &case in cases {
        let Some(log) = logs.iter().find(|l| l.case.case == case) else {
            let mut available: Vec<u64> = logs.iter().map(|l| l.case.case).collect();
            available.sort_unstable();
            let available = match (available.first(), available.last()) {
                (Some(a), Some(b)) if available.len() as u64 == b - a + 1 => format!("{a}-{b}"),
                _ => format!("{available:?}"),
            };
            return Err(ViewError::NoCase {
                path: shown,
                case,
                available,
            });
        };
        out.push(ViewerEpisode::labelled(log.clone(), name));
    }
    Ok(out)
}

/// Writes the viewer of `episodes` to `output` atomically (a temporary file renamed).
pub fn write_viewer(
    episodes: &[ViewerEpisode],
    title: &str,
    output: &Path,
) -> Result<(), ViewError> {
    let html = viewer_html(episodes, title);
    socnav_records::write_atomic(output, |w| w.write_all(html.as_bytes())).map_err(|source| {
        ViewError::Write {
            path: output.display().to_string(),
            source,
        }
    })
}
