//! The stateful environment: CrowdNav's `reset` bookkeeping (phases, case counters, seed
//! offsets) around the pure [`World`].
//!
//! Each reset seeds the NumPy-compatible stream with `offset[phase] + case` (val 0, test
//! 1000, train 2000) and samples the scene from it, so test case *k* here is CrowdNav's
//! test case *k*. The stream stays owned by the environment after the reset, because
//! CrowdNav's exploring policy keeps drawing from it during the episode.

use crate::config::{EnvConfig, ScenarioKind};
use crate::error::{ConfigError, ScenarioError};
use crate::obstacles::Obstacles;
use crate::rng::NumpyRandom;
use crate::scenario::{robot_start, sample_humans};
use crate::world::{World, WorldParams};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Which case set an episode comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Training cases (seeds from 2000).
    Train,
    /// Validation cases (seeds 0..val_size).
    Val,
    /// Test cases (seeds 1000..1000+test_size).
    Test,
}

impl Phase {
    /// Every phase.
    pub const ALL: [Phase; 3] = [Phase::Train, Phase::Val, Phase::Test];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Train => "train",
            Phase::Val => "val",
            Phase::Test => "test",
        }
    }

    /// CrowdNav's seed offset of the phase.
    pub fn seed_offset(self) -> u64 {
        match self {
            Phase::Val => 0,
            Phase::Test => 1000,
            Phase::Train => 2000,
        }
    }

    fn index(self) -> usize {
        match self {
            Phase::Train => 0,
            Phase::Val => 1,
            Phase::Test => 2,
        }
    }
}
crate::impl_from_name!(Phase, "phase");

/// How a reset picks its scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ResetOptions {
    /// Case set.
    pub phase: Phase,
    /// A specific case index, or `None` for the phase's next case (counter advances).
    pub case: Option<u64>,
    /// Whether the robot policy trains against a crowd. CrowdNav gives a policy that does
    /// not (CADRL, ORCA) one human and circle crossing in train/val episodes.
    pub multiagent: bool,
}

/// Identifies the scene a reset produced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CaseId {
    /// Case set.
    pub phase: Phase,
    /// Case index within the phase.
    pub case: u64,
    /// The stream seed used (`offset + case`).
    pub seed: u64,
    /// Scenario rule used.
    pub scenario: ScenarioKind,
}

/// The environment: configuration, the scenario stream, case counters and the current world.
#[derive(Clone, Debug)]
pub struct CrowdEnv {
    config: Arc<EnvConfig>,
    params: Arc<WorldParams>,
    obstacles: Arc<Obstacles>,
    rng: NumpyRandom,
    counters: [u64; 3],
    skipped_train: u64,
    world: World,
    case: Option<CaseId>,
}

impl CrowdEnv {
    /// An environment for `config`, validated here once (the world is empty until `reset`).
    pub fn new(config: EnvConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let obstacles = Arc::new(config.obstacle_set()?);
        let config = Arc::new(config);
        let params = Arc::new(WorldParams::from_config(&config));
        let world = World::new(
            params.clone(),
            obstacles.clone(),
            robot_start(&config),
            Vec::new(),
        );
        Ok(Self {
            config,
            params,
            obstacles,
            rng: NumpyRandom::new(0),
            counters: [0; 3],
            skipped_train: 0,
            world,
            case: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// Number of cases of a phase (`u32::MAX - 2000` for train, as CrowdNav).
    pub fn case_count(&self, phase: Phase) -> u64 {
        match phase {
            Phase::Train => u32::MAX as u64 - 2000,
            Phase::Val => self.config.env.val_size as u64,
            Phase::Test => self.config.env.test_size as u64,
        }
    }

    /// Samples a new scene and makes it the current world. A training case that cannot be
    /// sampled is skipped for the next one when `env.skip_infeasible_train_cases` is set
    /// and no case index was asked for (at most 1000 in a row).
    pub fn reset(&mut self, opts: ResetOptions) -> Result<CaseId, ScenarioError> {
        let mut skips = 0;
        loop {
            match self.reset_once(opts) {
                Err(ScenarioError::Crowded { .. })
                    if opts.phase == Phase::Train
                        && opts.case.is_none()
                        && self.config.env.skip_infeasible_train_cases
                        && skips < 1000 =>
                {
                    skips += 1;
                    self.skipped_train += 1;
                }
                other => return other,
            }
        }
    }

    /// Training cases skipped by [`CrowdEnv::reset`] because they could not be sampled.
    pub fn skipped_train_cases(&self) -> u64 {
        self.skipped_train
    }

    fn reset_once(&mut self, opts: ResetOptions) -> Result<CaseId, ScenarioError> {
        let size = self.case_count(opts.phase);
        let case = match opts.case {
            Some(c) if c >= size => {
                return Err(ScenarioError::CaseOutOfRange {
                    phase: opts.phase.name(),
                    case: c,
                    size,
                });
            }
            Some(c) => c,
            None => {
                let counter = &mut self.counters[opts.phase.index()];
                let c = *counter;
                *counter = (c + 1) % size;
                c
            }
        };
        let seed = opts.phase.seed_offset() + case;
        // Seeds stay below 2^32 by the case ranges above.
        self.rng.reseed(seed as u32);
        let (scenario, human_num) = match opts.phase {
            Phase::Test => (self.config.sim.test_sim, self.config.sim.human_num as usize),
            Phase::Train | Phase::Val if opts.multiagent => (
                self.config.sim.train_val_sim,
                self.config.sim.human_num as usize,
            ),
            Phase::Train | Phase::Val => (ScenarioKind::CircleCrossing, 1),
        };
        let humans = sample_humans(&self.config, scenario, human_num, &mut self.rng)?;
        self.world = World::new(
            self.params.clone(),
            self.obstacles.clone(),
            robot_start(&self.config),
            humans,
        );
        let id = CaseId {
            phase: opts.phase,
            case,
            seed,
            scenario,
        };
        self.case = Some(id);
        Ok(id)
    }

    /// The current world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The current world, mutably (to step it).
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// The scenario stream (CrowdNav's global NumPy generator after the reset).
    pub fn rng_mut(&mut self) -> &mut NumpyRandom {
        &mut self.rng
    }

    /// World and stream at once (a policy reads the one and draws from the other).
    pub fn parts_mut(&mut self) -> (&mut World, &mut NumpyRandom) {
        (&mut self.world, &mut self.rng)
    }

    /// The case counters (train, val, test) that `reset` without a case index advances.
    pub fn counters(&self) -> [u64; 3] {
        self.counters
    }

    /// Restores counters saved by [`CrowdEnv::counters`] (resuming a run).
    pub fn set_counters(&mut self, counters: [u64; 3]) {
        self.counters = counters;
    }

    /// The case of the last reset.
    pub fn case(&self) -> Option<CaseId> {
        self.case
    }
}
