//! The DQN's settings ([`DqnConfig`], the `configs/goal/dqn.toml` format): network,
//! replay, target network, exploration schedule, discrete (v, omega) command set, sensor
//! inputs and the per-frame reward; validated once at load, each default with its source.

use crate::error::{LearnError, check, check_hidden};
use serde::{Deserialize, Serialize};
use socnav_goal::{Command, RewardParams, SensorLayout};

/// DQN settings; each default says where it comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DqnConfig {
    /// Hidden widths. Default [64, 64] (the inputs are only 5 numbers).
    pub hidden: Vec<usize>,
    /// Environment steps. Default 150000 (a few minutes on one core).
    pub steps: usize,
    /// Replay batch. Default 64.
    pub batch: usize,
    /// Adam learning rate. Default 5e-4.
    pub lr: f64,
    /// Discount per step (0.2 s). Default 0.98 (horizon of about 10 s).
    pub gamma: f64,
    /// Replay capacity, batch..=1000000. Default 100000.
    pub replay: usize,
    /// Steps before learning starts. Default 2000.
    pub warmup: usize,
    /// Target network copy period, steps. Default 1000.
    pub target_update: usize,
    /// Initial exploration rate. Default 1.
    pub eps_start: f64,
    /// Final exploration rate. Default 0.05.
    pub eps_end: f64,
    /// Share of the steps over which epsilon decays. Default 0.4.
    pub eps_fraction: f64,
    /// Greedy evaluation period, steps. Default 5000.
    pub eval_every: usize,
    /// Episodes per evaluation point, cycling through the maps (the paper averages 10;
    /// 40 = 10 per shipped map, which also makes the best-model choice less noisy). Default 40.
    pub eval_episodes: usize,
    /// Linear velocities of the action set, m/s. Default [0.2, 0.5, 1.0].
    pub v_actions: Vec<f64>,
    /// Angular velocities of the action set, rad/s. Default [-2, -1, 0, 1, 2].
    pub omega_actions: Vec<f64>,
    /// The sensors (default: the paper's three rays fanned ahead).
    pub layout: SensorLayout,
    /// Reward weights.
    pub reward: RewardParams,
    /// Also feed each reading's change since the previous frame (as the supervised
    /// model's `history`). Default false (the paper's inputs).
    pub history: bool,
    /// Seed of initialisation, exploration, replay sampling and training episodes.
    pub seed: u64,
}

impl Default for DqnConfig {
    fn default() -> Self {
        Self {
            hidden: vec![64, 64],
            steps: 150_000,
            batch: 64,
            lr: 5e-4,
            gamma: 0.98,
            replay: 100_000,
            warmup: 2000,
            target_update: 1000,
            eps_start: 1.0,
            eps_end: 0.05,
            eps_fraction: 0.4,
            eval_every: 5000,
            eval_episodes: 40,
            v_actions: vec![0.2, 0.5, 1.0],
            omega_actions: vec![-2.0, -1.0, 0.0, 1.0, 2.0],
            layout: SensorLayout::front3(),
            reward: RewardParams::default(),
            history: false,
            seed: 0,
        }
    }
}

impl DqnConfig {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), LearnError> {
        check_hidden(&self.hidden)?;
        check(
            (1..=100_000_000).contains(&self.steps),
            "steps",
            self.steps,
            "1..=100000000",
        )?;
        check(
            (1..=4096).contains(&self.batch),
            "batch",
            self.batch,
            "1..=4096",
        )?;
        check(
            self.lr.is_finite() && self.lr > 0.0 && self.lr <= 1.0,
            "lr",
            self.lr,
            "(0, 1]",
        )?;
        check(
            (0.0..1.0).contains(&self.gamma),
            "gamma",
            self.gamma,
            "[0, 1)",
        )?;
        // The replay memory is allocated whole (two observations per slot): bounded so a
        // typo cannot ask for gigabytes.
        check(
            self.replay >= self.batch && self.replay <= 1_000_000,
            "replay",
            self.replay,
            "batch..=1000000",
        )?;
        check(
            self.target_update >= 1,
            "target_update",
            self.target_update,
            ">= 1",
        )?;
        check(
            (0.0..=1.0).contains(&self.eps_start) && (0.0..=1.0).contains(&self.eps_end),
            "eps_start/eps_end",
            format!("{}/{}", self.eps_start, self.eps_end),
            "[0, 1]",
        )?;
        check(
            self.eps_fraction > 0.0 && self.eps_fraction <= 1.0,
            "eps_fraction",
            self.eps_fraction,
            "(0, 1]",
        )?;
        check(
            self.eval_every >= 1 && (1..=100_000).contains(&self.eval_episodes),
            "eval_every/eval_episodes",
            format!("{}/{}", self.eval_every, self.eval_episodes),
            ">= 1 / 1..=100000",
        )?;
        let n = self.v_actions.len() * self.omega_actions.len();
        check(
            (1..=256).contains(&n)
                && self
                    .v_actions
                    .iter()
                    .chain(&self.omega_actions)
                    .all(|v| v.is_finite()),
            "v_actions x omega_actions",
            n,
            "1..=256 finite actions",
        )?;
        self.layout.validate().map_err(|m| LearnError::Config {
            field: "layout",
            value: m,
            allowed: "a valid sensor layout",
        })?;
        self.reward.validate().map_err(|m| LearnError::Config {
            field: "reward",
            value: m,
            allowed: "finite weights, beta > 0",
        })
    }

    /// The action set, v-major.
    pub fn actions(&self) -> Vec<Command> {
        self.v_actions
            .iter()
            .flat_map(|&v| {
                self.omega_actions
                    .iter()
                    .map(move |&omega| Command { v, omega })
            })
            .collect()
    }
}
