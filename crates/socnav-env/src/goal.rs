//! [`GoalSeekingEnv`]: the goal-seeking task of `socnav-goal` (Khare et al. 2018) on one
//! map as a Gymnasium-shaped environment.
//!
//! - Observation: `Box(4 + 2 * rays)`, the features the goal controllers consume
//!   (`socnav_goal::Observation::features`: goal distance over the map's diagonal and
//!   squashed, heading error as sine and cosine, each reading over the range and as a
//!   proximity), so a policy trained here drives as the DQN controller would.
//! - Actions: `Discrete(len(v) * len(omega))`, the DQN's (v, omega) set, v-major, with the
//!   DQN's defaults (`socnav-goal-learn`'s `DqnConfig`: v in {0.2, 0.5, 1.0} m/s, omega in
//!   {-2, -1, 0, 1, 2} rad/s); or `Box(2)` (v, omega), clamped to the map's drive limits.
//! - Reward: `socnav_goal::RewardParams::frame` (paper eq. 1 plus progress and terminal
//!   rewards), the pure function the DQN trains on; it lives in socnav-goal, so nothing
//!   here depends on learning code.
//! - `terminated` on reaching the goal or a collision, `truncated` on the time limit.
//! - Seeds: episode `s` is `GoalWorld::new(map, s)`; `reset(seed=s)` draws episode `s` and
//!   the following unseeded resets draw `s + 1`, `s + 2`, ... (wrapping); the first
//!   unseeded reset draws episode 0.

use crate::action::{ActionKind, EnvAction};
use crate::env::{Env, StepResult};
use crate::error::{EnvError, check_len};
use crate::space::{BoxSpace, Space};
use serde::{Deserialize, Serialize};
use socnav_goal::{
    Collider, Command, GoalMap, GoalOutcome, GoalWorld, Observation, RewardParams, SensorLayout,
};
use std::sync::Arc;

/// How a [`GoalSeekingEnv`] presents the goal-seeking world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GoalEnvOptions {
    /// The sensors. Default [`SensorLayout::front3`] (the paper's RL robot, the DQN's default).
    pub layout: SensorLayout,
    /// Reward weights. Default [`RewardParams::default`].
    pub reward: RewardParams,
    /// Linear velocities of the discrete set, m/s. Default `[0.2, 0.5, 1.0]` (the DQN's).
    pub v_actions: Vec<f64>,
    /// Angular velocities of the discrete set, rad/s. Default `[-2, -1, 0, 1, 2]` (the DQN's).
    pub omega_actions: Vec<f64>,
    /// Discrete (default) or continuous `(v, omega)`.
    pub action: ActionKind,
    /// Goal-distance normalisation, metres; `None` (default) is the map's diagonal
    /// (`socnav_goal::distance_scale`).
    pub distance_scale: Option<f64>,
}

impl Default for GoalEnvOptions {
    fn default() -> Self {
        Self {
            layout: SensorLayout::front3(),
            reward: RewardParams::default(),
            v_actions: vec![0.2, 0.5, 1.0],
            omega_actions: vec![-2.0, -1.0, 0.0, 1.0, 2.0],
            action: ActionKind::Discrete,
            distance_scale: None,
        }
    }
}

/// The first observation of an episode: which episode it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GoalResetInfo {
    /// Episode seed (`GoalWorld::new(map, episode)`).
    pub episode: u64,
}

/// A goal-seeking step's diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GoalInfo {
    /// The episode's state after the step.
    pub outcome: GoalOutcome,
    /// The command after clamping to the drive limits.
    pub command: Command,
    /// Path length of the step, metres.
    pub travelled: f64,
    /// What was hit, after a collision.
    pub collider: Option<Collider>,
    /// The smallest sensor reading after the step, metres.
    pub min_reading: f64,
}

/// A goal-seeking step.
pub type GoalStep = StepResult<GoalInfo, ()>;

/// The goal-seeking task on one map.
#[derive(Clone, Debug)]
pub struct GoalSeekingEnv {
    map: Arc<GoalMap>,
    options: GoalEnvOptions,
    distance_scale: f64,
    commands: Vec<Command>,
    observation_space: Space,
    action_space: Space,
    world: Option<GoalWorld>,
    last: Option<Observation>,
    next_episode: u64,
}

impl GoalSeekingEnv {
    /// An environment on `map` (validated at load) presented as `options` says.
    pub fn new(map: Arc<GoalMap>, options: GoalEnvOptions) -> Result<Self, EnvError> {
        options
            .layout
            .validate()
            .map_err(|m| EnvError::option("layout", m, "a valid sensor layout"))?;
        options
            .reward
            .validate()
            .map_err(|m| EnvError::option("reward", m, "finite weights, beta > 0"))?;
        let n = options.v_actions.len() * options.omega_actions.len();
        let finite = options
            .v_actions
            .iter()
            .chain(&options.omega_actions)
            .all(|v| v.is_finite());
        if !(1..=256).contains(&n) || !finite {
            return Err(EnvError::option(
                "v_actions x omega_actions",
                format!("{n} actions (all finite: {finite})"),
                "1..=256 finite actions",
            ));
        }
        let distance_scale = options
            .distance_scale
            .unwrap_or_else(|| socnav_goal::distance_scale(&map));
        if !(distance_scale.is_finite() && distance_scale > 0.0) {
            return Err(EnvError::option(
                "distance_scale",
                distance_scale,
                "finite and > 0 metres",
            ));
        }
        let commands = options
            .v_actions
            .iter()
            .flat_map(|&v| {
                options
                    .omega_actions
                    .iter()
                    .map(move |&omega| Command { v, omega })
            })
            .collect::<Vec<_>>();
        let rays = options.layout.angles.len();
        let mut columns = vec![(0.0, 1.0), (0.0, 1.0), (-1.0, 1.0), (-1.0, 1.0)];
        columns.extend(std::iter::repeat_n((0.0, 1.0), 2 * rays));
        let limits = map.robot.limits();
        let action_space = match options.action {
            ActionKind::Discrete => Space::Discrete { n: commands.len() },
            ActionKind::Continuous => Space::Box(BoxSpace {
                low: vec![limits.v_min as f32, -limits.omega_max as f32],
                high: vec![limits.v_max as f32, limits.omega_max as f32],
                shape: vec![2],
            }),
        };
        Ok(Self {
            observation_space: Space::Box(BoxSpace::rows(&columns, None)),
            action_space,
            map,
            options,
            distance_scale,
            commands,
            world: None,
            last: None,
            next_episode: 0,
        })
    }

    /// An environment on the map file `path` (TOML, optionally merging a ROS map_server
    /// map), loaded and validated by `GoalMap::load`.
    pub fn from_map_file(
        path: &std::path::Path,
        options: GoalEnvOptions,
    ) -> Result<Self, EnvError> {
        Self::new(Arc::new(GoalMap::load(path)?), options)
    }

    /// The options.
    pub fn options(&self) -> &GoalEnvOptions {
        &self.options
    }

    /// The discrete (v, omega) set, v-major.
    pub fn commands(&self) -> &[Command] {
        &self.commands
    }

    /// The current world (`None` before the first reset).
    pub fn world(&self) -> Option<&GoalWorld> {
        self.world.as_ref()
    }

    /// The goal-distance normalisation in use, metres.
    pub fn distance_scale(&self) -> f64 {
        self.distance_scale
    }

    /// Draws episode `seed` (or the next one) and returns its first observation.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f32>, GoalResetInfo), EnvError> {
        self.reset_seeded(seed)
    }

    fn write_features(&self, obs: &Observation, out: &mut [f32]) {
        let f = obs.features(self.distance_scale, self.options.layout.range);
        out.copy_from_slice(&f);
    }

    fn command(&self, action: EnvAction) -> Command {
        match action {
            EnvAction::Discrete(i) => self.commands[i],
            EnvAction::Continuous([v, omega]) => Command { v, omega },
        }
    }
}

impl Env for GoalSeekingEnv {
    type ResetInfo = GoalResetInfo;
    type Info = GoalInfo;
    type RewardVector = ();

    fn observation_space(&self) -> &Space {
        &self.observation_space
    }

    fn action_space(&self) -> &Space {
        &self.action_space
    }

    fn check_action(&self, action: EnvAction) -> Result<(), EnvError> {
        match (self.options.action, action) {
            (ActionKind::Discrete, EnvAction::Discrete(i)) if i < self.commands.len() => Ok(()),
            (ActionKind::Discrete, EnvAction::Discrete(i)) => Err(EnvError::ActionOutOfRange {
                index: i64::try_from(i).unwrap_or(i64::MAX),
                n: self.commands.len(),
            }),
            (ActionKind::Continuous, EnvAction::Continuous(v))
                if v.iter().all(|x| x.is_finite()) =>
            {
                Ok(())
            }
            (ActionKind::Continuous, EnvAction::Continuous(values)) => {
                Err(EnvError::ActionNotFinite { values })
            }
            (ActionKind::Discrete, _) => Err(EnvError::ActionKind {
                expected: "discrete",
                got: "continuous",
            }),
            (ActionKind::Continuous, _) => Err(EnvError::ActionKind {
                expected: "continuous",
                got: "discrete",
            }),
        }
    }

    fn reset_seeded_into(
        &mut self,
        seed: Option<u64>,
        obs: &mut [f32],
    ) -> Result<GoalResetInfo, EnvError> {
        check_len("observation", self.observation_space.flat_len(), obs.len())?;
        let episode = seed.unwrap_or(self.next_episode);
        self.next_episode = episode.wrapping_add(1);
        let world = GoalWorld::new(Arc::clone(&self.map), episode);
        let first = world.observe(&self.options.layout);
        self.write_features(&first, obs);
        self.world = Some(world);
        self.last = Some(first);
        Ok(GoalResetInfo { episode })
    }

    fn step_into(&mut self, action: EnvAction, obs: &mut [f32]) -> Result<GoalStep, EnvError> {
        check_len("observation", self.observation_space.flat_len(), obs.len())?;
        self.check_action(action)?;
        let command = self.command(action);
        let (Some(world), Some(before)) = (self.world.as_mut(), self.last.as_ref()) else {
            return Err(EnvError::NeedsReset);
        };
        if world.outcome.is_terminal() {
            return Err(EnvError::NeedsReset);
        }
        let step = world.step(command);
        let after = world.observe(&self.options.layout);
        let range = self.options.layout.range;
        let reward = self
            .options
            .reward
            .frame(before, &after, step.outcome, range);
        let info = GoalInfo {
            outcome: step.outcome,
            command: step.command,
            travelled: step.travelled,
            collider: world.collider,
            min_reading: after.min_reading(),
        };
        self.write_features(&after, obs);
        self.last = Some(after);
        Ok(StepResult {
            reward,
            reward_vector: (),
            terminated: matches!(step.outcome, GoalOutcome::Reached | GoalOutcome::Collision),
            truncated: step.outcome == GoalOutcome::Timeout,
            info,
        })
    }
}
