//! The lock-step episode loop shared by the DDS simulator and the in-process reference
//! ([`run_episodes`]): each step's frame goes to a driver (DDS, or the node's decision
//! code called directly) and the `Twist` it answers steps the world. Records
//! ([`EpisodeRecord`]) carry the outcome and, when asked, every command, so runs over DDS
//! and in process can be compared command for command.

use crate::msgs::{Time, Twist};
use crate::sim_worlds::{SimWorld, StepFrame};
use serde::{Deserialize, Serialize};

/// Most steps of one episode before the loop gives up (the worlds time out far earlier).
pub const MAX_STEPS: u64 = 100_000;

/// One episode's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Episode index in the run.
    pub episode: u64,
    /// Its seed (goal) or test case (crowd).
    pub seed: u64,
    /// `reached`/`success`, `collision` or `timeout`.
    pub outcome: String,
    /// Steps taken.
    pub steps: u64,
    /// Every command received, `[linear.x, linear.y, angular.z]` (when recorded).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub commands: Vec<[f64; 3]>,
}

impl EpisodeRecord {
    /// Whether the robot reached its goal.
    pub fn success(&self) -> bool {
        self.outcome == "reached" || self.outcome == "success"
    }
}

/// A run's totals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Episodes.
    pub episodes: u64,
    /// Episodes that reached the goal.
    pub successes: u64,
    /// `successes / episodes`.
    pub success_rate: f64,
    /// Steps over all episodes.
    pub steps: u64,
}

impl RunSummary {
    /// The totals of `records`.
    pub fn of(records: &[EpisodeRecord]) -> Self {
        let successes = records.iter().filter(|r| r.success()).count() as u64;
        let episodes = records.len() as u64;
        Self {
            episodes,
            successes,
            success_rate: if episodes == 0 {
                0.0
            } else {
                successes as f64 / episodes as f64
            },
            steps: records.iter().map(|r| r.steps).sum(),
        }
    }
}

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum EpisodeError {
    /// The driver gave no command.
    #[error("episode {episode} step {step}: {message}")]
    Driver {
        /// Episode index.
        episode: u64,
        /// Step.
        step: u64,
        /// The driver's message.
        message: String,
    },
    /// An episode that never ends.
    #[error("episode {0} ran past {MAX_STEPS} steps")]
    TooLong(u64),
}

/// Runs every episode of `sim`, `drive` answering each frame; `keep_commands` records the
/// commands, `on_episode` sees each record. Stamps grow over the whole run (one time step
/// per step, episodes back to back), so a frame's stamp is never one seen before.
pub fn run_episodes(
    sim: &mut dyn SimWorld,
    mut drive: impl FnMut(&StepFrame) -> Result<Twist, String>,
    keep_commands: bool,
    mut on_episode: impl FnMut(&EpisodeRecord),
) -> Result<Vec<EpisodeRecord>, EpisodeError> {
    let dt = sim.time_step();
    let mut tick: u64 = 0;
    let mut out = Vec::new();
    for k in 0..sim.episodes() {
        sim.begin(k);
        let mut commands = Vec::new();
        let mut steps = 0;
        let outcome = loop {
            tick += 1;
            let frame = sim.frame(Time::from_secs(tick as f64 * dt));
            let cmd = drive(&frame).map_err(|message| EpisodeError::Driver {
                episode: k,
                step: steps,
                message,
            })?;
            if keep_commands {
                commands.push([cmd.linear.x, cmd.linear.y, cmd.angular.z]);
            }
            steps += 1;
            if let Some(o) = sim.apply(&cmd) {
                break o;
            }
            if steps >= MAX_STEPS {
                return Err(EpisodeError::TooLong(k));
            }
        };
        let r = EpisodeRecord {
            episode: k,
            seed: sim.seed(k),
            outcome,
            steps,
            commands,
        };
        on_episode(&r);
        out.push(r);
    }
    Ok(out)
}
