//! Loading the episode to render from an `episodes.jsonl` file (as `socnav eval` writes
//! it): pick a case by index, check the log is consistent, and say which cases exist when
//! the requested one does not.

use crate::error::{RenderError, Result};
use socnav_sim::EpisodeLog;
use std::path::Path;

/// Reads `path` and returns the episode whose case index is `case`.
pub fn load_case(path: &Path, case: u64) -> Result<EpisodeLog> {
    let logs = socnav_sim::episode::read_jsonl(path)?;
    let cases: Vec<u64> = logs.iter().map(|l| l.case.case).collect();
    let Some(log) = logs.into_iter().find(|l| l.case.case == case) else {
        return Err(RenderError::NoCase {
            path: path.display().to_string(),
            case,
            available: summarise(&cases),
        });
    };
    check(&log)?;
    Ok(log)
}

/// Checks what the renderer relies on: at least one frame, one frame per step plus the
/// initial one, one entry per human in every frame.
pub fn check(log: &EpisodeLog) -> Result<()> {
    let bad = |message: String| RenderError::BadEpisode {
        case: log.case.case,
        message,
    };
    if log.frames.is_empty() {
        return Err(bad("no frames".into()));
    }
    if log.frames.len() != log.steps.len() + 1 {
        return Err(bad(format!(
            "{} frames for {} steps (expected steps + 1)",
            log.frames.len(),
            log.steps.len()
        )));
    }
    if let Some((k, f)) = log
        .frames
        .iter()
        .enumerate()
        .find(|(_, f)| f.humans.len() != log.humans.len())
    {
        return Err(bad(format!(
            "frame {k} has {} humans, the episode {}",
            f.humans.len(),
            log.humans.len()
        )));
    }
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if let Some(k) = log
        .frames
        .iter()
        .position(|f| !finite(&f.robot) || f.humans.iter().any(|h| !finite(h)))
    {
        return Err(bad(format!(
            "frame {k} has a non-finite position or velocity"
        )));
    }
    Ok(())
}

/// `0..=19`, or a short list, for error messages.
fn summarise(cases: &[u64]) -> String {
    if cases.is_empty() {
        return "no episodes".into();
    }
    let (lo, hi) = (cases.iter().min().unwrap(), cases.iter().max().unwrap());
    let contiguous = (hi - lo + 1) as usize == cases.len();
    if contiguous {
        format!("cases {lo}..={hi}")
    } else if cases.len() <= 8 {
        let list: Vec<String> = cases.iter().map(u64::to_string).collect();
        format!("cases {}", list.join(", "))
    } else {
        format!("{} cases between {lo} and {hi}", cases.len())
    }
}

#[cfg(test)]
mod tests {
    use super::summarise;

    #[test]
    fn case_lists_are_summarised_readably() {
        assert_eq!(summarise(&[]), "no episodes");
        assert_eq!(summarise(&[0, 1, 2, 3]), "cases 0..=3");
        assert_eq!(summarise(&[3, 7]), "cases 3, 7");
        assert_eq!(
            summarise(&(0..20).step_by(2).collect::<Vec<_>>()),
            "10 cases between 0 and 18"
        );
    }
}
