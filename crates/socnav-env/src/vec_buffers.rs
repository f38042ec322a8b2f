//! What a [`VecEnv`](crate::VecEnv) is built from and writes into: its options (autoreset
//! mode, threads and the default thread rule), the per-world seed rule, the preallocated flat output buffers and
//! their borrowed view, and one world's slot. Shared by the vector env and the lanes that
//! run it, so neither imports the other.

use crate::env::Env;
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

/// How a [`VecEnv`](crate::VecEnv) runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VecEnvOptions {
    /// Threads stepping the worlds, the calling one included: `0` (the default) picks
    /// them by [`VecEnvOptions::threads_for`]'s rule, `1..=256` asks for exactly that
    /// many (at most one per world). `1` runs every world on the calling thread and
    /// starts none. The results do not depend on it.
    pub threads: usize,
    /// Autoreset mode. Default [`AutoresetMode::NextStep`].
    pub autoreset: AutoresetMode,
}

impl Default for VecEnvOptions {
    fn default() -> Self {
        Self {
            threads: 0,
            autoreset: AutoresetMode::NextStep,
        }
    }
}

/// Fewest worlds per thread of the default thread rule. A 5-human CrowdNav world steps in
/// about a microsecond and a step's hand-off to the workers and back costs about as much
/// as one world, but a worker busy-waits for up to 50 µs after each step, a core the
/// caller (a Python policy) may want. In the crate's bench (on a loaded 2-core machine)
/// 2 threads were slower than 1 at 16 worlds, about as fast or faster from 64.
pub const MIN_WORLDS_PER_THREAD: usize = 32;

/// Most threads of one vector env.
pub const MAX_THREADS: usize = 256;

impl VecEnvOptions {
    /// The threads a vector env of `n` worlds uses: `threads` when set (at most `n`),
    /// else `min(available cores, n / MIN_WORLDS_PER_THREAD)`, at least 1 and at most
    /// [`MAX_THREADS`] (the cores as `std::thread::available_parallelism` reports
    /// them, 1 when unknown).
    pub fn threads_for(&self, n: usize) -> usize {
        let wanted = match self.threads {
            0 => {
                let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
                cores.min(n / MIN_WORLDS_PER_THREAD)
            }
            t => t,
        };
        wanted.min(n).clamp(1, MAX_THREADS)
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
