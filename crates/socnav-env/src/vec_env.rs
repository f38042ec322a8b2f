//! [`VecEnv`]: N worlds of one [`Env`] stepped together, on threads, into preallocated
//! flat buffers (PufferLib's `observations, rewards, terminals, truncations`), with
//! Gymnasium's autoreset modes.
//!
//! - Determinism: world `i` is seeded with [`world_seed`]`(seed, i)` (splitmix64, so the
//!   worlds' episode sequences do not overlap the way `seed + i` would with CrowdNav's
//!   case counters) and owns all of its state; worlds are split into contiguous chunks
//!   over `std::thread::scope` threads, each writing its own part of the buffers. The
//!   results do not depend on the thread count.
//! - [`AutoresetMode::NextStep`] (Gymnasium's default, what RLlib expects): the step that
//!   ends an episode returns its final observation; the next step resets that world
//!   (its action is ignored) and returns the first observation with reward 0 and both
//!   flags false.
//! - [`AutoresetMode::SameStep`] (Stable-Baselines3): the ending step resets at once and
//!   returns the new episode's first observation, with the final observation in
//!   `final_observations` (flagged by `has_final`) and the final info in
//!   [`VecEnv::final_infos`] (SB3's `terminal_observation`).

use crate::action::ActionBatch;
use crate::env::{Env, RewardComponents};
use crate::error::{EnvError, check_len};
use serde::{Deserialize, Serialize};

/// When a finished world starts its next episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AutoresetMode {
    /// On the step after the one that ended it (Gymnasium 1.x default, RLlib).
    #[default]
    NextStep,
    /// On the step that ended it, keeping the final observation and info (SB3).
    SameStep,
}

/// How a [`VecEnv`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VecEnvOptions {
    /// Worker threads, `1..=256` (more than the worlds are not used). Default 1.
    pub threads: usize,
    /// Autoreset mode. Default [`AutoresetMode::NextStep`].
    pub autoreset: AutoresetMode,
}

impl Default for VecEnvOptions {
    fn default() -> Self {
        Self {
            threads: 1,
            autoreset: AutoresetMode::NextStep,
        }
    }
}

/// The seed of world `i` of a vector env seeded with `seed`: the `(i + 1)`-th output of a
/// splitmix64 stream started at `seed` (wrapping arithmetic, no overflow).
pub fn world_seed(seed: u64, i: usize) -> u64 {
    let mut z = seed.wrapping_add(
        (i as u64)
            .wrapping_add(1)
            .wrapping_mul(0x9e37_79b9_7f4a_7c15),
    );
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A vector env's output buffers, owned (see [`VecSlices`] for caller-owned ones).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VecBuffers {
    /// `n x obs_len` observations, world-major.
    pub observations: Vec<f32>,
    /// `n` scalar rewards.
    pub rewards: Vec<f64>,
    /// `n x reward_dim` reward components, world-major.
    pub reward_vectors: Vec<f64>,
    /// `n` terminated flags.
    pub terminated: Vec<bool>,
    /// `n` truncated flags.
    pub truncated: Vec<bool>,
    /// `n x obs_len` final observations (same-step autoreset; valid where `has_final`).
    pub final_observations: Vec<f32>,
    /// `n` flags: the world ended an episode on this step and was reset (same-step).
    pub has_final: Vec<bool>,
}

impl VecBuffers {
    /// Buffers sized for `env`.
    pub fn for_env<E: Env>(env: &VecEnv<E>) -> Self {
        let (n, w, r) = (env.len(), env.obs_len(), env.reward_dim());
        Self {
            observations: vec![0.0; n * w],
            rewards: vec![0.0; n],
            reward_vectors: vec![0.0; n * r],
            terminated: vec![false; n],
            truncated: vec![false; n],
            final_observations: vec![0.0; n * w],
            has_final: vec![false; n],
        }
    }

    /// The buffers as slices.
    pub fn slices(&mut self) -> VecSlices<'_> {
        VecSlices {
            observations: &mut self.observations,
            rewards: &mut self.rewards,
            reward_vectors: &mut self.reward_vectors,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            final_observations: &mut self.final_observations,
            has_final: &mut self.has_final,
        }
    }
}

/// A vector env's output buffers, borrowed from the caller (NumPy arrays in a binding);
/// lengths as in [`VecBuffers`].
#[derive(Debug)]
pub struct VecSlices<'a> {
    /// See [`VecBuffers::observations`].
    pub observations: &'a mut [f32],
    /// See [`VecBuffers::rewards`].
    pub rewards: &'a mut [f64],
    /// See [`VecBuffers::reward_vectors`].
    pub reward_vectors: &'a mut [f64],
    /// See [`VecBuffers::terminated`].
    pub terminated: &'a mut [bool],
    /// See [`VecBuffers::truncated`].
    pub truncated: &'a mut [bool],
    /// See [`VecBuffers::final_observations`].
    pub final_observations: &'a mut [f32],
    /// See [`VecBuffers::has_final`].
    pub has_final: &'a mut [bool],
}

/// One world and its bookkeeping.
#[derive(Clone, Debug)]
pub(crate) struct Slot<E: Env> {
    pub(crate) env: E,
    /// Next-step mode: the last step ended the episode.
    pub(crate) pending_reset: bool,
    pub(crate) info: Option<E::Info>,
    pub(crate) final_info: Option<E::Info>,
    pub(crate) reset_info: Option<E::ResetInfo>,
}

/// N worlds of one environment, stepped together.
#[derive(Clone, Debug)]
pub struct VecEnv<E: Env> {
    pub(crate) slots: Vec<Slot<E>>,
    pub(crate) options: VecEnvOptions,
    pub(crate) obs_len: usize,
}

/// Most worlds of one vector env.
pub const MAX_WORLDS: usize = 65_536;

impl<E: Env> VecEnv<E> {
    /// `n` copies of `env` (validated options: `n` in `1..=65536`, threads in `1..=256`).
    pub fn new(env: E, n: usize, options: VecEnvOptions) -> Result<Self, EnvError> {
        if !(1..=MAX_WORLDS).contains(&n) {
            return Err(EnvError::option("num_envs", n, format!("1..={MAX_WORLDS}")));
        }
        if !(1..=256).contains(&options.threads) {
            return Err(EnvError::option("threads", options.threads, "1..=256"));
        }
        let obs_len = env.obs_len();
        if obs_len == 0 {
            return Err(EnvError::option(
                "observation_space",
                "0 values",
                "at least one value per observation",
            ));
        }
        let slot = Slot {
            env,
            pending_reset: false,
            info: None,
            final_info: None,
            reset_info: None,
        };
        Ok(Self {
            slots: vec![slot; n],
            options,
            obs_len,
        })
    }

    /// Number of worlds.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Never true (at least one world).
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Values per observation of one world.
    pub fn obs_len(&self) -> usize {
        self.obs_len
    }

    /// Reward components per world.
    pub fn reward_dim(&self) -> usize {
        E::RewardVector::names().len()
    }

    /// The options.
    pub fn options(&self) -> &VecEnvOptions {
        &self.options
    }

    /// World `i`.
    pub fn env(&self, i: usize) -> &E {
        &self.slots[i].env
    }

    /// Each world's info of the last step (`None` for a world that was just reset).
    pub fn infos(&self) -> impl ExactSizeIterator<Item = Option<&E::Info>> {
        self.slots.iter().map(|s| s.info.as_ref())
    }

    /// Same-step mode: each world's final info where it ended an episode on the last step.
    pub fn final_infos(&self) -> impl ExactSizeIterator<Item = Option<&E::Info>> {
        self.slots.iter().map(|s| s.final_info.as_ref())
    }

    /// Each world's reset info of its current episode.
    pub fn reset_infos(&self) -> impl ExactSizeIterator<Item = Option<&E::ResetInfo>> {
        self.slots.iter().map(|s| s.reset_info.as_ref())
    }

    fn check_out(&self, out: &VecSlices<'_>) -> Result<(), EnvError> {
        let (n, w, r) = (self.len(), self.obs_len, self.reward_dim());
        check_len("observations", n * w, out.observations.len())?;
        check_len("rewards", n, out.rewards.len())?;
        check_len("reward_vectors", n * r, out.reward_vectors.len())?;
        check_len("terminated", n, out.terminated.len())?;
        check_len("truncated", n, out.truncated.len())?;
        check_len("final_observations", n * w, out.final_observations.len())?;
        check_len("has_final", n, out.has_final.len())
    }

    /// Resets every world: with `Some(seed)` world `i` gets [`world_seed`]`(seed, i)`,
    /// with `None` each continues its own sequence.
    pub fn reset_into(&mut self, seed: Option<u64>, out: VecSlices<'_>) -> Result<(), EnvError> {
        self.check_out(&out)?;
        let (w, r) = (self.obs_len, self.reward_dim());
        let threads = self.options.threads;
        crate::vec_lanes::run(&mut self.slots, out, w, r, threads, |i, slot, lane| {
            lane.clear_step();
            slot.pending_reset = false;
            slot.info = None;
            slot.final_info = None;
            slot.reset_info = Some(
                slot.env
                    .reset_seeded_into(seed.map(|s| world_seed(s, i)), lane.obs)?,
            );
            Ok(())
        })
    }

    /// [`VecEnv::reset_into`] into owned buffers.
    pub fn reset(&mut self, seed: Option<u64>, out: &mut VecBuffers) -> Result<(), EnvError> {
        self.reset_into(seed, out.slices())
    }

    /// Steps every world with its action (validated first: nothing moves on a bad batch)
    /// and autoresets finished worlds as the options say.
    pub fn step_into(
        &mut self,
        actions: ActionBatch<'_>,
        out: VecSlices<'_>,
    ) -> Result<(), EnvError> {
        self.check_out(&out)?;
        let space = self.slots[0].env.action_space();
        actions.validate(self.len(), space)?;
        let (w, r) = (self.obs_len, self.reward_dim());
        let (threads, mode) = (self.options.threads, self.options.autoreset);
        crate::vec_lanes::run(&mut self.slots, out, w, r, threads, |i, slot, lane| {
            lane.step_world(slot, actions.get(i), mode)
        })
    }

    /// [`VecEnv::step_into`] into owned buffers.
    pub fn step(&mut self, actions: ActionBatch<'_>, out: &mut VecBuffers) -> Result<(), EnvError> {
        self.step_into(actions, out.slices())
    }
}
