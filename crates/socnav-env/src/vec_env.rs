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
use crate::vec_buffers::Slot;
pub use crate::vec_buffers::{AutoresetMode, VecBuffers, VecEnvOptions, VecSlices, world_seed};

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
}
