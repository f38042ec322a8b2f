//! Episode logs: the full record of one episode (every agent's position and velocity per
//! step, actions, rewards, outcomes), written as one JSON line per episode.
//!
//! Evaluation, training memories and the renderer all read these logs, so they carry
//! everything needed to replay and analyse an episode without re-simulating it.

use crate::agent::Action;
use crate::env::CaseId;
use crate::outcome::Outcome;
use crate::reward::RewardVector;
use crate::world::{Transition, World};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// Constant attributes of one agent in an episode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AgentSpec {
    /// Body radius, metres.
    pub radius: f64,
    /// Preferred speed, m/s.
    pub v_pref: f64,
    /// Start position.
    pub start: [f64; 2],
    /// Goal position.
    pub goal: [f64; 2],
}

/// The world at one instant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Simulated time, seconds.
    pub t: f64,
    /// Robot `[px, py, vx, vy, theta]`.
    pub robot: [f64; 5],
    /// Each human `[px, py, vx, vy]`.
    pub humans: Vec<[f64; 4]>,
}

/// What a policy reports about its decision (for rendering and analysis).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PolicyInfo {
    /// Attention weight per human (SARL), if the policy has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attention: Option<Vec<f64>>,
    /// Value of the chosen action, if the policy computes one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// Every candidate action's look-ahead value `r(s, a) + gamma^(dt v_pref) V(s')`, in
    /// the policy's action-space order (CrowdNav's 81 actions), when asked to log them
    /// (for the episode viewer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub action_values: Option<Vec<f64>>,
}

/// One step: the command and what it led to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// The robot's command.
    pub action: Action,
    /// CrowdNav's scalar reward.
    pub reward: f64,
    /// The named reward vector.
    pub reward_vector: RewardVector,
    /// The step's outcome.
    pub outcome: Outcome,
    /// Closest robot–human gap during the step (`None` without humans).
    pub d_min: Option<f64>,
    /// What the policy reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub policy_info: Option<PolicyInfo>,
}

/// The record of one episode. `frames[0]` is the initial state and `frames[k]` the state
/// after step `k`, so `frames.len() == steps.len() + 1`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeLog {
    /// The scene.
    pub case: CaseId,
    /// Name of the robot policy.
    pub policy: String,
    /// Seconds per step.
    pub time_step: f64,
    /// Discomfort distance of the run (for rendering the ring).
    pub discomfort_dist: f64,
    /// The robot.
    pub robot: AgentSpec,
    /// The humans.
    pub humans: Vec<AgentSpec>,
    /// Static obstacles, counter-clockwise vertex lists.
    pub obstacles: Vec<Vec<[f64; 2]>>,
    /// States, initial first.
    pub frames: Vec<Frame>,
    /// Steps.
    pub steps: Vec<StepRecord>,
    /// Final outcome (the last step's).
    pub outcome: Outcome,
    /// Episode duration, seconds.
    pub time: f64,
    /// First time each human reached its goal, if it did.
    pub human_goal_times: Vec<Option<f64>>,
}

fn frame(world: &World) -> Frame {
    let r = world.robot();
    Frame {
        t: world.time(),
        robot: [r.px, r.py, r.vx, r.vy, r.theta],
        humans: world
            .humans()
            .iter()
            .map(|h| [h.state.px, h.state.py, h.state.vx, h.state.vy])
            .collect(),
    }
}

fn spec(s: &crate::agent::FullState) -> AgentSpec {
    AgentSpec {
        radius: s.radius,
        v_pref: s.v_pref,
        start: [s.px, s.py],
        goal: [s.gx, s.gy],
    }
}

impl EpisodeLog {
    /// Starts a log from the world right after a reset.
    pub fn begin(case: CaseId, policy: &str, world: &World) -> Self {
        EpisodeLog {
            case,
            policy: policy.to_string(),
            time_step: world.params().time_step,
            discomfort_dist: world.params().reward.discomfort_dist,
            robot: spec(world.robot()),
            humans: world.humans().iter().map(|h| spec(&h.state)).collect(),
            obstacles: world
                .obstacles()
                .polygons()
                .iter()
                .map(|p| p.iter().map(|v| [v.x, v.y]).collect())
                .collect(),
            frames: vec![frame(world)],
            steps: Vec::new(),
            outcome: crate::outcome::Outcome::Nothing,
            time: 0.0,
            human_goal_times: vec![None; world.humans().len()],
        }
    }

    /// Records a step; `world` is the state after it.
    pub fn record(
        &mut self,
        action: Action,
        t: &Transition,
        info: Option<PolicyInfo>,
        world: &World,
    ) {
        self.steps.push(StepRecord {
            action,
            reward: t.reward,
            reward_vector: t.reward_vector,
            outcome: t.outcome,
            d_min: t.d_min.is_finite().then_some(t.d_min),
            policy_info: info,
        });
        self.frames.push(frame(world));
        self.outcome = t.outcome;
        self.time = world.time();
        self.human_goal_times = world.human_goal_times().to_vec();
    }

    /// Discounted return `sum_t gamma^(t * time_step * v_pref) * r_t` (CrowdNav's figure).
    pub fn discounted_return(&self, gamma: f64) -> f64 {
        let per_step = self.time_step * self.robot.v_pref;
        self.steps
            .iter()
            .enumerate()
            .map(|(t, s)| gamma.powf(t as f64 * per_step) * s.reward)
            .sum()
    }

    /// Sum of the reward vectors over the episode.
    pub fn reward_vector_sum(&self) -> RewardVector {
        self.steps
            .iter()
            .fold(RewardVector::default(), |acc, s| acc.add(&s.reward_vector))
    }
}

/// An episode file that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// I/O failure.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// A line is not a valid episode record (truncated file, wrong schema).
    #[error("{path}:{line}: not a valid episode record: {message}")]
    BadLine {
        /// The file.
        path: String,
        /// 1-based line number.
        line: usize,
        /// Parser message.
        message: String,
    },
}

/// Writes one episode as one JSON line.
pub fn write_jsonl_line(out: &mut (impl Write + ?Sized), log: &EpisodeLog) -> std::io::Result<()> {
    serde_json::to_writer(&mut *out, log)?;
    out.write_all(b"\n")
}

/// Longest accepted line of an episode log, bytes (one episode per line, about 350 bytes a
/// step with 5 humans; the line is held in memory while it is parsed).
pub const MAX_LOG_LINE_BYTES: usize = 1 << 30;

/// Reads every episode of a JSONL file (blank lines skipped), with the records' bounded
/// line reader (a line over [`MAX_LOG_LINE_BYTES`], a NUL byte or non-UTF-8 text is a
/// [`LogError::BadLine`] naming the line).
pub fn read_jsonl(path: &Path) -> Result<Vec<EpisodeLog>, LogError> {
    use socnav_records::{LineError, next_line};
    let p = path.display().to_string();
    let file = socnav_records::open_regular(path).map_err(|source| LogError::Io {
        path: p.clone(),
        source,
    })?;
    let mut r = std::io::BufReader::new(file);
    let mut buf = Vec::new();
    let mut logs = Vec::new();
    for i in 1.. {
        let bad = |message: String| LogError::BadLine {
            path: p.clone(),
            line: i,
            message,
        };
        let line = match next_line(&mut r, &mut buf, MAX_LOG_LINE_BYTES) {
            Ok(None) => break,
            Ok(Some(line)) => line,
            Err(LineError::Io(source)) => {
                return Err(LogError::Io {
                    path: p.clone(),
                    source,
                });
            }
            Err(LineError::Bad(message)) => return Err(bad(message)),
        };
        if line.trim().is_empty() {
            continue;
        }
        let log = serde_json::from_str(line).map_err(|e| bad(e.to_string()))?;
        logs.push(log);
    }
    Ok(logs)
}
