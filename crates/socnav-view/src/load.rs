//! Reading the logs a viewer shows. The kind of a log is told by its first record: a
//! goal-seeking record carries `"format": "socnav-goal-episode"`
//! ([`socnav_goal::GOAL_LOG_FORMAT`]), a crowd record (`socnav eval`'s `episodes.jsonl`)
//! no `format`; any other format is refused. Every record is then checked by that kind's
//! reader (socnav-render's for crowd logs, socnav-goal's for goal logs; the error names
//! the file, the line and the field, so a malformed log fails here and never reaches the
//! page as a blank canvas), and the episodes of the cases asked for are returned in that
//! order (a crowd log's `case`, a goal log's `episode`).

use crate::data::ViewerEpisode;
use crate::error::ViewError;
use crate::html::viewer_html;
use std::path::Path;

/// The kinds of log the viewer reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LogKind {
    /// `socnav eval`'s `episodes.jsonl`.
    Crowd,
    /// `socnav goal eval --log-episodes`.
    Goal,
}

/// The kind of the log at `path`, from its first non-blank line (an unreadable or empty
/// file is left to the crowd reader, whose error says so).
pub fn log_kind(path: &Path) -> Result<LogKind, ViewError> {
    let Ok(file) = socnav_records::open_regular(path) else {
        return Ok(LogKind::Crowd);
    };
    let mut r = std::io::BufReader::new(file);
    let mut buf = Vec::new();
    while let Ok(Some(line)) =
        socnav_records::next_line(&mut r, &mut buf, socnav_goal::MAX_GOAL_LOG_LINE_BYTES)
    {
        if line.trim().is_empty() {
            continue;
        }
        return match socnav_goal::record_format(line) {
            None => Ok(LogKind::Crowd),
            Some(f) if f == socnav_goal::GOAL_LOG_FORMAT => Ok(LogKind::Goal),
            Some(format) => Err(ViewError::UnknownFormat {
                path: path.display().to_string(),
                format,
            }),
        };
    }
    Ok(LogKind::Crowd)
}

/// The episodes of `path` (a crowd `episodes.jsonl` or a goal-seeking episode log, told
/// apart by [`log_kind`]) for `cases` (all of them when empty), each labelled with its
/// policy and case (and `name` when given, e.g. the run's directory).
pub fn load_episodes(
    path: &Path,
    cases: &[u64],
    name: Option<&str>,
) -> Result<Vec<ViewerEpisode>, ViewError> {
    // The readers refuse an empty log themselves.
    let (ids, episodes): (Vec<u64>, Vec<ViewerEpisode>) = match log_kind(path)? {
        LogKind::Crowd => socnav_render::read_episodes(path)?
            .into_iter()
            .map(|l| (l.case.case, ViewerEpisode::labelled(l, name)))
            .unzip(),
        LogKind::Goal => socnav_goal::read_goal_log(path)?
            .into_iter()
            .map(|l| (l.episode, ViewerEpisode::goal(l, name)))
            .unzip(),
    };
    if cases.is_empty() {
        return Ok(episodes);
    }
    let mut out = Vec::with_capacity(cases.len());
    for &case in cases {
        let Some(i) = ids.iter().position(|&c| c == case) else {
            let mut available = ids.clone();
            available.sort_unstable();
            let available = match (available.first(), available.last()) {
                (Some(a), Some(b)) if available.len() as u64 == b - a + 1 => format!("{a}-{b}"),
                _ => format!("{available:?}"),
            };
            return Err(ViewError::NoCase {
                path: path.display().to_string(),
                case,
                available,
            });
        };
        out.push(episodes[i].clone());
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
