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

/// Largest `distance_scale` of a demonstration header, metres (a map's diagonal; as
/// `MAX_COORDINATE` bounds a map).
pub const MAX_DISTANCE_SCALE: f64 = 1e6;
/// Largest `v_max` of a demonstration header, m/s (as a map's `robot.v_max`).
pub const MAX_V: f64 = 5.0;
/// Largest `omega_max` of a demonstration header, rad/s (as a map's `robot.omega_max`).
pub const MAX_OMEGA: f64 = 10.0;
/// Largest training `weight` of a frame (DAgger's consequence weights are at most 101).
pub const MAX_WEIGHT: f32 = 1e4;

impl DemoHeader {
    /// Checks the scales: `distance_scale` in (0, [`MAX_DISTANCE_SCALE`]], `v_max` in
    /// (0, [`MAX_V`]], `omega_max` in (0, [`MAX_OMEGA`]] (the regressor divides by them).
    pub fn check(&self, path: &str) -> Result<(), GoalError> {
        for (field, v, max) in [
            ("distance_scale", self.distance_scale, MAX_DISTANCE_SCALE),
            ("v_max", self.v_max, MAX_V),
            ("omega_max", self.omega_max, MAX_OMEGA),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= max) {
                return Err(GoalError::field(
                    path,
                    format!("line 1 (header): {field}"),
                    v,
                    format!("(0, {max}]"),
                ));
            }
        }
        Ok(())
    }
}

impl DemoFrame {
    /// The frame of a step that executed its own command (a person's or the expert's, as
    /// `info` reports it after clamping): `observation` before the step, `info`'s outcome.
    pub fn executed_step(
        episode: u32,
        step: u32,
        observation: Observation,
        info: &crate::world::StepInfo,
    ) -> Self {
        Self {
            episode,
            step,
            observation,
            v: info.command.v,
            omega: info.command.omega,
            outcome: info.outcome,
            executed: None,
            weight: None,
        }
    }

    /// Checks a frame of line `line` against its file's header: readings in
    /// `[0, layout.range]`, goal distance in `[0, MAX_DISTANCE_SCALE]`, heading error
    /// within +-4 pi, `|v| <= v_max` and `|omega| <= omega_max` (labels and executed
    /// commands), weight finite in `[0, MAX_WEIGHT]`; every number finite.
    pub fn check(&self, header: &DemoHeader, path: &str, line: usize) -> Result<(), GoalError> {
        let err = |field: &str, v: String, allowed: String| {
            Err(GoalError::field(
                path,
                format!("line {line}: {field}"),
                v,
                allowed,
            ))
        };
        let o = &self.observation;
        let range = header.layout.range;
        if let Some((k, r)) = o
            .readings
            .iter()
            .enumerate()
            .find(|(_, r)| !(r.is_finite() && (0.0..=range + 1e-9).contains(*r)))
        {
            return err(
                &format!("readings[{k}]"),
                r.to_string(),
                format!("[0, {range}] m (the layout's range)"),
            );
        }
        let d = o.goal_distance;
        if !(d.is_finite() && (0.0..=MAX_DISTANCE_SCALE).contains(&d)) {
            return err(
                "goal_distance",
                d.to_string(),
                format!("[0, {MAX_DISTANCE_SCALE}] m"),
            );
        }
        let h = o.heading_error;
        if !(h.is_finite() && h.abs() <= 4.0 * std::f64::consts::PI) {
            return err("heading_error", h.to_string(), "within +-4 pi rad".into());
        }
        let mut commands = vec![
            ("v", self.v, header.v_max),
            ("omega", self.omega, header.omega_max),
        ];
        if let Some(c) = self.executed {
            commands.push(("executed.v", c.v, header.v_max));
            commands.push(("executed.omega", c.omega, header.omega_max));
        }
        for (field, v, max) in commands {
            if !(v.is_finite() && v.abs() <= max * (1.0 + 1e-9) + 1e-9) {
                return err(
                    field,
                    v.to_string(),
                    format!("[-{max}, {max}] (the header's limit)"),
                );
            }
        }
        if let Some(w) = self.weight
            && !(w.is_finite() && (0.0..=MAX_WEIGHT).contains(&w))
        {
            return err("weight", w.to_string(), format!("[0, {MAX_WEIGHT}]"));
        }
        Ok(())
    }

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
/// [`DemoWriter::create_atomic`] writes through the records' [`socnav_records::AtomicFile`]
/// (a hidden `.NAME.PID.tmp` beside it) that [`DemoWriter::finish`] commits, so the file
/// appears whole or not at all.
#[derive(Debug)]
pub struct DemoWriter {
    sink: Sink,
    path: std::path::PathBuf,
}

/// Where a [`DemoWriter`] writes.
#[derive(Debug)]
enum Sink {
    /// Straight into the file.
    Plain(std::io::BufWriter<std::fs::File>),
    /// Through a temporary file (`None` once committed).
    Atomic(Option<socnav_records::AtomicFile>),
    /// Committed: nothing more may be written.
    Done,
}

impl DemoWriter {
    /// Creates (truncates) the file and writes the header.
    pub fn create(path: &Path, header: &DemoHeader) -> Result<Self, GoalError> {
        let file = std::fs::File::create(path).map_err(|e| GoalError::io(path, e))?;
        let mut w = Self {
            sink: Sink::Plain(std::io::BufWriter::new(file)),
            path: path.to_path_buf(),
        };
        w.line(header)?;
        Ok(w)
    }

    /// Like [`DemoWriter::create`], but nothing appears at `path` (an older file stays)
    /// until [`DemoWriter::finish`]; dropped unfinished, the temporary file is removed.
    pub fn create_atomic(path: &Path, header: &DemoHeader) -> Result<Self, GoalError> {
        let file = socnav_records::AtomicFile::create(path).map_err(|e| GoalError::io(path, e))?;
        let mut w = Self {
            sink: Sink::Atomic(Some(file)),
            path: path.to_path_buf(),
        };
        w.line(header)?;
        Ok(w)
    }

    /// Flushes and, for an atomic write, syncs and renames the file into place (later
    /// calls only flush).
    pub fn finish(&mut self) -> Result<(), GoalError> {
        self.flush()?;
        if let Sink::Atomic(file) = &mut self.sink
            && let Some(file) = file.take()
        {
            self.sink = Sink::Done;
            file.commit().map_err(|e| GoalError::io(&self.path, e))?;
        }
        Ok(())
    }

    fn out(&mut self) -> Result<&mut dyn Write, GoalError> {
        match &mut self.sink {
            Sink::Plain(w) => Ok(w),
            Sink::Atomic(Some(f)) => Ok(f),
            Sink::Atomic(None) | Sink::Done => Err(GoalError::io(
                &self.path,
                std::io::Error::other("the demonstration file is already finished"),
            )),
        }
    }

    fn line(&mut self, v: &impl Serialize) -> Result<(), GoalError> {
        let s = serde_json::to_string(v).map_err(|e| GoalError::Parse {
            path: self.path.display().to_string(),
            message: e.to_string(),
        })?;
        let path = self.path.clone();
        writeln!(self.out()?, "{s}").map_err(|e| GoalError::io(&path, e))
    }

    /// Appends one frame.
    pub fn frame(&mut self, f: &DemoFrame) -> Result<(), GoalError> {
        self.line(f)
    }

    /// Flushes to disk.
    pub fn flush(&mut self) -> Result<(), GoalError> {
        if matches!(self.sink, Sink::Done) {
            return Ok(());
        }
        let path = self.path.clone();
        self.out()?.flush().map_err(|e| GoalError::io(&path, e))
    }
}

impl Demos {
    /// Reads and checks a file: header first, every frame with as many readings as the
    /// layout has rays and finite numbers.
    pub fn load(path: &Path) -> Result<Self, GoalError> {
        let p = path.display().to_string();
        let file = socnav_sim::open_regular(path).map_err(|e| GoalError::io(path, e))?;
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
        header.check(&p)?;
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
            f.check(&header, &p, n)?;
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
    fn an_atomic_demo_file_appears_only_when_finished() {
        let dir = std::env::temp_dir().join(format!("socnav-demos-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("d.jsonl");
        let header = DemoHeader {
            format: DEMO_FORMAT.into(),
            version: 1,
            map: "m".into(),
            layout: SensorLayout::front3(),
            distance_scale: 10.0,
            v_max: 1.0,
            omega_max: 2.0,
            source: "human".into(),
        };
        let mut w = DemoWriter::create_atomic(&path, &header).unwrap();
        w.flush().unwrap();
        assert!(!path.exists());
        w.finish().unwrap();
        assert_eq!(Demos::load(&path).unwrap().header, header);
        drop(w);
        assert!(path.exists());
        // Dropped unfinished: no file, no temporary left behind.
        let other = dir.join("e.jsonl");
        drop(DemoWriter::create_atomic(&other, &header).unwrap());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
        let _ = std::fs::remove_dir_all(&dir);
    }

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
