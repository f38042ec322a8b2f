//! Loading the episode to render from an `episodes.jsonl` file (as `socnav eval` writes
//! it): read and check every record, pick a case by index, and say which cases exist when
//! the requested one does not.
//!
//! Hostile or damaged files are refused at load with an error naming the file, the line,
//! the case and the field (a JSON path such as `frames[12].humans[2].px`) and the range
//! the value must lie in; nothing in a refused file reaches the rasteriser. The accepted
//! ranges (the renderer's contract, wide enough for every log a valid environment
//! configuration can produce, see `socnav_sim::config`):
//!
//! | field | accepted |
//! |---|---|
//! | positions, goals, starts, obstacle vertices | finite, within ±[`MAX_COORD`] m |
//! | `robot.radius`, `humans[i].radius`, `discomfort_dist` | `[0, `[`MAX_LENGTH`]`]` m |
//! | `time_step` | `(0, 10]` s |
//! | `frames[k].t`, `time` | `[0, `[`MAX_TIME`]`]` s |
//! | velocities, heading, attention weights, values | finite |
//! | steps | at most [`MAX_STEPS`]; `frames.len() == steps.len() + 1` |
//! | humans | at most [`MAX_HUMANS`], the same number in every frame; attention (when logged) one weight per human |
//! | `policy` | at most [`MAX_POLICY_CHARS`] characters |
//! | `case.case` | unique in the file (else `--case K` would be ambiguous) |
//! | a line | at most [`MAX_LINE_BYTES`] bytes, UTF-8, no NUL bytes |
//!
//! A file with no record at all (empty, or only blank lines) is an error too.

use crate::error::{RenderError, Result};
use socnav_records::json_error::{describe, json_path_at, offset_of};
use socnav_sim::EpisodeLog;
use std::io::BufRead;
use std::path::Path;

/// Largest accepted |coordinate|, metres: ten times the largest length an environment
/// configuration may hold (`socnav_sim::MAX_LENGTH`).
pub const MAX_COORD: f64 = 1e5;
/// Largest accepted radius or discomfort distance, metres (the configuration's bound).
pub const MAX_LENGTH: f64 = 1e4;
/// Largest accepted `time_step`, seconds (the configuration's bound).
pub const MAX_TIME_STEP: f64 = 10.0;
/// Largest accepted simulated time, seconds (1e6 steps of 10 s).
pub const MAX_TIME: f64 = 1e7;
/// Most steps an episode may have (the configuration's bound on `time_limit / time_step`).
pub const MAX_STEPS: usize = 1_000_000;
/// Most humans an episode may have (the configuration's bound on `sim.human_num`).
pub const MAX_HUMANS: usize = 1000;
/// Longest accepted policy name, characters (it is drawn in every frame's title).
pub const MAX_POLICY_CHARS: usize = 256;
/// Longest accepted line of `episodes.jsonl`, bytes: room for a [`MAX_STEPS`]-step
/// episode with a few humans (about 350 bytes a step with 5 humans); the line is held in
/// memory while it is parsed.
pub const MAX_LINE_BYTES: usize = socnav_sim::MAX_LOG_LINE_BYTES;

/// What is wrong with one episode record: the field (a JSON path) and a message that
/// names the value and the accepted range.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// The field, as a JSON path: `time_step`, `frames[12].humans[2].px`, `case.case`.
    pub field: String,
    /// The whole message, starting with the field.
    pub message: String,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

fn problem(field: String, message: String) -> Problem {
    Problem { field, message }
}

/// `v` for messages: plain, or `1e6` style when very large or small.
pub(crate) fn num(v: f64) -> String {
    if v.is_finite() && (v.abs() >= 1e6 || (v != 0.0 && v.abs() < 1e-4)) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Reads `path` and returns the episode whose case index is `case`; every record of the
/// file is checked first (see [`read_episodes`]).
pub fn load_case(path: &Path, case: u64) -> Result<EpisodeLog> {
    let logs = read_episodes(path)?;
    let cases: Vec<u64> = logs.iter().map(|l| l.case.case).collect();
    let Some(log) = logs.into_iter().find(|l| l.case.case == case) else {
        return Err(RenderError::NoCase {
            path: path.display().to_string(),
            case,
            available: summarise(&cases),
        });
    };
    Ok(log)
}

/// Reads every episode of an `episodes.jsonl` file (blank lines skipped) and checks each
/// against the accepted ranges (module docs) and the file for repeated cases.
pub fn read_episodes(path: &Path) -> Result<Vec<EpisodeLog>> {
    let file = std::fs::File::open(path).map_err(RenderError::read(path))?;
    read_from(
        std::io::BufReader::new(file),
        &path.display().to_string(),
        Some(path),
    )
}

/// [`read_episodes`] on the bytes of a file; `name` labels errors. For tests and fuzzing.
pub fn parse_episodes(bytes: &[u8], name: &str) -> Result<Vec<EpisodeLog>> {
    read_from(bytes, name, None)
}

fn read_from(mut r: impl BufRead, name: &str, path: Option<&Path>) -> Result<Vec<EpisodeLog>> {
    let mut logs: Vec<EpisodeLog> = Vec::new();
    let mut seen = std::collections::HashMap::new();
    let mut buf = Vec::new();
    let mut n = 0;
    loop {
        n += 1;
        let Some(line) = next_line(&mut r, &mut buf, MAX_LINE_BYTES, name, n, path)? else {
            break;
        };
        if line.trim().is_empty() {
            continue;
        }
        let bad_line = |message: String| RenderError::BadLine {
            path: name.to_string(),
            line: n,
            message,
        };
        let log: EpisodeLog =
            serde_json::from_str(line).map_err(|e| bad_line(describe_json_error(line, &e)))?;
        let at = |p: Problem| RenderError::EpisodeField {
            path: name.to_string(),
            line: n,
            case: log.case.case,
            field: p.field,
            message: p.message,
        };
        check_values(&log).map_err(at)?;
        if let Some(first) = seen.insert(log.case.case, n) {
            return Err(at(problem(
                "case.case".into(),
                format!(
                    "case {c} is also on line {first}; a file may hold each case once \
                     (which one would `--case {c}` draw?)",
                    c = log.case.case
                ),
            )));
        }
        logs.push(log);
    }
    if logs.is_empty() {
        return Err(RenderError::EmptyLog {
            path: name.to_string(),
        });
    }
    Ok(logs)
}

/// Reads the next line (without its line end) into `buf` with the records' bounded line
/// reader ([`socnav_records::lines::next_line`]), its errors naming `name` and line `n`.
pub(crate) fn next_line<'b>(
    r: &mut impl BufRead,
    buf: &'b mut Vec<u8>,
    cap: usize,
    name: &str,
    n: usize,
    path: Option<&Path>,
) -> Result<Option<&'b str>> {
    use socnav_records::lines::LineError;
    socnav_records::lines::next_line(r, buf, cap).map_err(|e| match e {
        LineError::Io(cause) => match path {
            Some(p) => RenderError::read(p)(cause),
            None => RenderError::Io {
                what: "reading",
                path: name.to_string(),
                cause,
            },
        },
        LineError::Bad(message) => RenderError::BadLine {
            path: name.to_string(),
            line: n,
            message,
        },
    })
}

/// [`describe`](socnav_records::json_error::describe) for a line of `episodes.jsonl`, saying what the line looks like when it
/// is a record of another kind (goal-seeking demonstrations, some other JSON object).
fn describe_json_error(text: &str, e: &serde_json::Error) -> String {
    let mut out = describe(text, e, "episode record");
    if json_path_at(text, offset_of(text, e.line(), e.column())).is_empty()
        && let Ok(serde_json::Value::Object(map)) = serde_json::from_str::<serde_json::Value>(text)
    {
        if map.get("format").and_then(|f| f.as_str()) == Some("socnav-demos")
            || (map.contains_key("episode") && map.contains_key("step"))
        {
            out.push_str(
                "; this looks like a goal-seeking demonstrations file (`socnav demos`, \
                 `socnav play`), not the episode log `socnav eval` writes",
            );
        } else if !map.contains_key("frames") {
            let keys: Vec<&str> = map.keys().take(8).map(String::as_str).collect();
            out.push_str(&format!(
                "; the record's keys are {}: not an episode log of `socnav eval`",
                keys.join(", ")
            ));
        }
    }
    out
}

/// Checks what the renderer relies on: at least one frame, one frame per step plus the
/// initial one, one entry per human in every frame, and every drawn value finite and
/// within the accepted ranges (module docs). Errors name the case and the field.
pub fn check(log: &EpisodeLog) -> Result<()> {
    check_values(log).map_err(|p| RenderError::BadEpisode {
        case: log.case.case,
        message: p.message,
    })
}

/// [`check`], returning the first problem found.
pub fn check_values(log: &EpisodeLog) -> std::result::Result<(), Problem> {
    let out_of = |field: String, v: f64, lo: f64, hi: f64, unit: &str| {
        let m = format!(
            "{field} = {} is outside the accepted range [{}, {}]{unit}",
            num(v),
            num(lo),
            num(hi)
        );
        problem(field, m)
    };
    let range = |field: &dyn Fn() -> String, v: f64, lo: f64, hi: f64, unit: &str| {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(())
        } else {
            Err(out_of(field(), v, lo, hi, unit))
        }
    };
    let coord = |field: &dyn Fn() -> String, v: f64| range(field, v, -MAX_COORD, MAX_COORD, " m");
    let finite = |field: &dyn Fn() -> String, v: f64| {
        if v.is_finite() {
            Ok(())
        } else {
            Err(problem(
                field(),
                format!("{} = {} is not a finite number", field(), num(v)),
            ))
        }
    };
    if log.policy.chars().count() > MAX_POLICY_CHARS {
        return Err(problem(
            "policy".into(),
            format!(
                "policy is {} characters long, more than the {MAX_POLICY_CHARS} accepted",
                log.policy.chars().count()
            ),
        ));
    }
    let ts = log.time_step;
    if !(ts.is_finite() && ts > 0.0 && ts <= MAX_TIME_STEP) {
        return Err(problem(
            "time_step".into(),
            format!(
                "time_step = {} is outside the accepted range (0, {MAX_TIME_STEP}] s",
                num(ts)
            ),
        ));
    }
    range(
        &|| "discomfort_dist".into(),
        log.discomfort_dist,
        0.0,
        MAX_LENGTH,
        " m",
    )?;
    range(&|| "time".into(), log.time, 0.0, MAX_TIME, " s")?;
    if log.humans.len() > MAX_HUMANS {
        return Err(problem(
            "humans".into(),
            format!(
                "humans has {} entries, more than the {MAX_HUMANS} accepted",
                log.humans.len()
            ),
        ));
    }
    let agents = std::iter::once(("robot".to_string(), &log.robot)).chain(
        log.humans
            .iter()
            .enumerate()
            .map(|(i, h)| (format!("humans[{i}]"), h)),
    );
    for (name, a) in agents {
        range(
            &|| format!("{name}.radius"),
            a.radius,
            0.0,
            MAX_LENGTH,
            " m",
        )?;
        finite(&|| format!("{name}.v_pref"), a.v_pref)?;
        for (what, p) in [("start", a.start), ("goal", a.goal)] {
            coord(&|| format!("{name}.{what}[0]"), p[0])?;
            coord(&|| format!("{name}.{what}[1]"), p[1])?;
        }
    }
    for (i, poly) in log.obstacles.iter().enumerate() {
        for (j, p) in poly.iter().enumerate() {
            coord(&|| format!("obstacles[{i}][{j}][0]"), p[0])?;
            coord(&|| format!("obstacles[{i}][{j}][1]"), p[1])?;
        }
    }
    if log.frames.is_empty() {
        return Err(problem(
            "frames".into(),
            "frames is empty: no frames to draw (at least the initial state is needed)".into(),
        ));
    }
    if log.steps.len() > MAX_STEPS {
        return Err(problem(
            "steps".into(),
            format!(
                "steps has {} entries, more than the {MAX_STEPS} accepted",
                log.steps.len()
            ),
        ));
    }
    if log.frames.len() != log.steps.len() + 1 {
        return Err(problem(
            "frames".into(),
            format!(
                "{} frames for {} steps (expected steps + 1)",
                log.frames.len(),
                log.steps.len()
            ),
        ));
    }
    const ROBOT: [&str; 5] = ["px", "py", "vx", "vy", "theta"];
    const HUMAN: [&str; 4] = ["px", "py", "vx", "vy"];
    for (k, f) in log.frames.iter().enumerate() {
        if f.humans.len() != log.humans.len() {
            return Err(problem(
                format!("frames[{k}].humans"),
                format!(
                    "frame {k} has {} humans, the episode {}",
                    f.humans.len(),
                    log.humans.len()
                ),
            ));
        }
        range(&|| format!("frames[{k}].t"), f.t, 0.0, MAX_TIME, " s")?;
        for (c, v) in f.robot.iter().enumerate() {
            let field = || format!("frames[{k}].robot.{}", ROBOT[c]);
            if c < 2 {
                coord(&field, *v)
            } else {
                finite(&field, *v)
            }?;
        }
        for (i, h) in f.humans.iter().enumerate() {
            for (c, v) in h.iter().enumerate() {
                let field = || format!("frames[{k}].humans[{i}].{}", HUMAN[c]);
                if c < 2 {
                    coord(&field, *v)
                } else {
                    finite(&field, *v)
                }?;
            }
        }
    }
    for (k, s) in log.steps.iter().enumerate() {
        if let Some(info) = &s.policy_info {
            if let Some(a) = &info.attention {
                if a.len() != log.humans.len() {
                    return Err(problem(
                        format!("steps[{k}].policy_info.attention"),
                        format!(
                            "steps[{k}].policy_info.attention has {} weights for {} humans",
                            a.len(),
                            log.humans.len()
                        ),
                    ));
                }
                for (i, w) in a.iter().enumerate() {
                    finite(&|| format!("steps[{k}].policy_info.attention[{i}]"), *w)?;
                }
            }
            if let Some(v) = info.value {
                finite(&|| format!("steps[{k}].policy_info.value"), v)?;
            }
        }
    }
    Ok(())
}

/// `0..=19`, or a short list, for error messages.
fn summarise(cases: &[u64]) -> String {
    if cases.is_empty() {
        return "no episodes".into();
    }
    let (lo, hi) = (cases.iter().min().unwrap(), cases.iter().max().unwrap());
    let contiguous = (hi - lo) as u128 + 1 == cases.len() as u128;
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
        assert_eq!(summarise(&[0, u64::MAX]), "cases 0, 18446744073709551615");
    }
}
