//! Demonstration files (JSON Lines): a header line, then one line per frame with the
//! observation, the command given and the outcome after it. The game and the scripted
//! expert write them; supervised training reads them.
//!
//! ```text
//! {"format":"socnav-demos","version":1,"map":"open","layout":{...},"distance_scale":14.1,"v_max":1.0,"omega_max":2.0,"source":"expert"}
//! {"episode":0,"step":0,"goal_distance":7.1,"heading_error":0.3,"readings":[3.0,...],"v":0.8,"omega":0.4,"outcome":"running"}
//! ```

use crate::error::GoalError;
use crate::sensors::SensorLayout;
use crate::world::{GoalOutcome, Observation};
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};
use std::path::Path;

/// The format name in the header.
pub const DEMO_FORMAT: &str = "socnav-demos";

/// First line of a demonstration file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoHeader {
    /// Always [`DEMO_FORMAT`].
    pub format: String,
    /// Format version (1).
    pub version: u32,
    /// Map name.
    pub map: String,
    /// The sensors the observations come from.
    pub layout: SensorLayout,
    /// Goal distance normalisation, metres (the map's diagonal).
    pub distance_scale: f64,
    /// Robot limits when recorded.
    pub v_max: f64,
    /// Robot limits when recorded.
    pub omega_max: f64,
    /// Who drove: `expert` or `human`.
    pub source: String,
}

/// One recorded frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoFrame {
    /// Episode number within the file.
    pub episode: u32,
    /// Step within the episode.
    pub step: u32,
    /// Observation before the command.
    #[serde(flatten)]
    pub observation: Observation,
    /// Linear velocity commanded, m/s.
    pub v: f64,
    /// Angular velocity commanded, rad/s.
    pub omega: f64,
    /// Outcome after the step.
    pub outcome: GoalOutcome,
    /// The command the robot executed when it was not `v`, `omega` (DAgger: the learner
    /// drove and the expert labelled the state); absent: `v`, `omega` were executed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub executed: Option<crate::Command>,
    /// Training weight of the frame when not 1 (DAgger's consequence weighting: the
    /// learner's command here led to a collision the expert's avoids); absent: 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight: Option<f32>,
}

impl DemoFrame {
    /// The command the robot executed in this frame.
    pub fn executed_command(&self) -> crate::Command {
        self.executed.unwrap_or(crate::Command {
            v: self.v,
            omega: self.omega,
        })
    }
}

/// A loaded file.
#[derive(Clone, Debug, PartialEq)]
pub struct Demos {
    /// Header.
    pub header: DemoHeader,
    /// Frames in file order.
    pub frames: Vec<DemoFrame>,
}

/// Appends frames to a demonstration file, line by line (flushed per episode).
#[derive(Debug)]
pub struct DemoWriter {
    out: std::io::BufWriter<std::fs::File>,
    path: std::path::PathBuf,
}

impl DemoWriter {
    /// Creates (truncates) the file and writes the header.
    pub fn create(path: &Path, header: &DemoHeader) -> Result<Self, GoalError> {
        let file = std::fs::File::create(path).map_err(|e| GoalError::io(path, e))?;
        let mut w = Self {
            out: std::io::BufWriter::new(file),
            path: path.to_path_buf(),
        };
        w.line(header)?;
        Ok(w)
    }

    fn line(&mut self, v: &impl Serialize) -> Result<(), GoalError> {
        let s = serde_json::to_string(v).map_err(|e| GoalError::Parse {
            path: self.path.display().to_string(),
            message: e.to_string(),
        })?;
        writeln!(self.out, "{s}").map_err(|e| GoalError::io(&self.path, e))
    }

    /// Appends one frame.
    pub fn frame(&mut self, f: &DemoFrame) -> Result<(), GoalError> {
        self.line(f)
    }

    /// Flushes to disk.
    pub fn flush(&mut self) -> Result<(), GoalError> {
        self.out.flush().map_err(|e| GoalError::io(&self.path, e))
    }
}

impl Demos {
    /// Reads and checks a file: header first, every frame with as many readings as the
    /// layout has rays and finite numbers.
    pub fn load(path: &Path) -> Result<Self, GoalError> {
        let p = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|e| GoalError::io(path, e))?;
        let mut lines = std::io::BufReader::new(file).lines();
        let first = lines
            .next()
            .ok_or_else(|| GoalError::Parse {
                path: p.clone(),
                message: "empty file: expected a header line".into(),
            })?
            .map_err(|e| GoalError::io(path, e))?;
        let header: DemoHeader = serde_json::from_str(&first).map_err(|e| GoalError::Parse {
            path: p.clone(),
            message: format!("line 1 (header): {e}"),
        })?;
        if header.format != DEMO_FORMAT || header.version != 1 {
            return Err(GoalError::field(
                &p,
                "format/version",
                format!("{} v{}", header.format, header.version),
                format!("{DEMO_FORMAT} v1"),
            ));
        }
        header
            .layout
            .validate()
            .map_err(|m| GoalError::field(&p, "layout", "invalid", m))?;
        let rays = header.layout.angles.len();
        let mut frames = Vec::new();
        for (i, line) in lines.enumerate() {
            let line = line.map_err(|e| GoalError::io(path, e))?;
            if line.trim().is_empty() {
                continue;
            }
            let n = i + 2;
            let f: DemoFrame = serde_json::from_str(&line).map_err(|e| GoalError::Parse {
                path: p.clone(),
                message: format!("line {n}: {e}"),
            })?;
            if f.observation.readings.len() != rays {
                return Err(GoalError::field(
                    &p,
                    format!("line {n}: readings"),
                    f.observation.readings.len(),
                    format!("{rays} values (the header's layout)"),
                ));
            }
            let o = &f.observation;
            if ![o.goal_distance, o.heading_error, f.v, f.omega]
                .iter()
                .chain(&o.readings)
                .all(|v| v.is_finite())
            {
                return Err(GoalError::field(
                    &p,
                    format!("line {n}"),
                    "non-finite number",
                    "finite values",
                ));
            }
            frames.push(f);
        }
        Ok(Self { header, frames })
    }

    /// Number of episodes (distinct episode numbers).
    pub fn episodes(&self) -> usize {
        let mut e: Vec<u32> = self.frames.iter().map(|f| f.episode).collect();
        e.dedup();
        e.sort_unstable();
        e.dedup();
        e.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Command, Observation};

    #[test]
    fn executed_command_falls_back_to_the_label_and_is_left_out_of_files_when_absent() {
        let f = DemoFrame {
            episode: 0,
            step: 0,
            observation: Observation {
                goal_distance: 1.0,
                heading_error: 0.0,
                readings: vec![3.0],
            },
            v: 0.2,
            omega: 0.1,
            outcome: crate::GoalOutcome::Running,
            executed: Some(Command {
                v: 0.9,
                omega: -1.0,
            }),
            weight: None,
        };
        assert_eq!(
            f.executed_command(),
            Command {
                v: 0.9,
                omega: -1.0
            }
        );
        let plain = DemoFrame {
            executed: None,
            ..f.clone()
        };
        assert_eq!(plain.executed_command(), Command { v: 0.2, omega: 0.1 });
        // The field is left out of files when absent, so old files and new ones agree.
        let line = serde_json::to_string(&plain).unwrap();
        assert!(!line.contains("executed"), "{line}");
        assert!(!line.contains("weight"), "{line}");
        let back: DemoFrame = serde_json::from_str(&line).unwrap();
        assert_eq!(back, plain);
    }
}
