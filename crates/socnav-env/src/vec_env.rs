//! [`VecEnv`]: N worlds of one [`Env`] stepped together, on a persistent thread pool,
//! into preallocated flat buffers (PufferLib's `observations, rewards, terminals,
//! truncations`), with Gymnasium's autoreset modes.
//!
//! - Threads: [`VecEnvOptions::threads_for`] picks them (by default
//!   `min(cores, n / MIN_WORLDS_PER_THREAD)`, at least 1; the `threads` option overrides
//!   it). With one thread every world runs on the calling thread and no thread is
//!   started. With `t > 1`, `VecEnv::new` starts `t - 1` workers once (`vec_pool`); each
//!   step wakes them through a generation counter (a short spin and yield, then a
//!   condvar), the calling thread steps lane 0 meanwhile (and then any lane whose worker
//!   has not started it: a descheduled worker costs its lane's time, not a stall), and
//!   the step returns once every lane is done. Dropping the env joins the workers; a
//!   clone starts its own.
//! - Buffers: the caller's [`VecSlices`] are written in place, with no allocation per
//!   step. For a threaded step the `&mut` slices (and the worlds) are cut into one
//!   disjoint chunk per lane (`vec_shards`), each handed out once; since `step_into`
//!   blocks until every lane has finished (even when one panics), no worker touches a
//!   buffer after the borrow ends. That, and the job pointer the pool publishes per step,
//!   are the crate's only `unsafe` code, each with its SAFETY argument beside it.
//! - Determinism: world `i` is seeded with [`world_seed`]`(seed, i)` (splitmix64, so the
//!   worlds' episode sequences do not overlap the way `seed + i` would with CrowdNav's
//!   case counters) and owns all of its state; lane `k` always steps the same contiguous
//!   worlds in order. The results do not depend on the thread count or the scheduling.
//! - Failures: the lowest-numbered failing world's error is returned (a failing world
//!   stops its lane; the others finish); a panic in a world is resumed on the calling
//!   thread after every lane has stopped, and the pool stays usable.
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
pub use crate::vec_buffers::{
    AutoresetMode, MAX_THREADS, MIN_WORLDS_PER_THREAD, VecBuffers, VecEnvOptions, VecSlices,
    world_seed,
};
use crate::vec_pool::Pool;

/// N worlds of one environment, stepped together.
#[derive(Debug)]
pub struct VecEnv<E: Env> {
    slots: Vec<Slot<E>>,
    options: VecEnvOptions,
    obs_len: usize,
    /// The workers for lanes `1..threads`; `None` for one thread.
    pool: Option<Pool>,
}

/// Most worlds of one vector env.
pub const MAX_WORLDS: usize = 65_536;

impl<E: Env> VecEnv<E> {
    /// `n` copies of `env` (validated options: `n` in `1..=65536`, threads in `0..=256`,
    /// 0 for the default rule), with [`VecEnvOptions::threads_for`]`(n)` threads: the
    /// workers among them start here ([`EnvError::Threads`] if the system refuses).
    pub fn new(env: E, n: usize, options: VecEnvOptions) -> Result<Self, EnvError> {
        if !(1..=MAX_WORLDS).contains(&n) {
            return Err(EnvError::option("num_envs", n, format!("1..={MAX_WORLDS}")));
        }
        if options.threads > MAX_THREADS {
            return Err(EnvError::option(
                "threads",
                options.threads,
                format!("0..={MAX_THREADS} (0: the default rule)"),
            ));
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
        let pool = start_pool(options.threads_for(n))?;
        Ok(Self {
            slots: vec![slot; n],
            options,
            obs_len,
            pool,
        })
    }

    /// Threads stepping the worlds, the calling one included.
    pub fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, Pool::lanes)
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
        let pool = self.pool.as_mut();
        crate::vec_lanes::run(&mut self.slots, out, w, r, pool, |i, slot, row| {
            row.clear_step();
            slot.pending_reset = false;
            slot.info = None;
            slot.final_info = None;
            slot.reset_info = Some(
                slot.env
                    .reset_seeded_into(seed.map(|s| world_seed(s, i)), row.obs)?,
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
        let (pool, mode) = (self.pool.as_mut(), self.options.autoreset);
        crate::vec_lanes::run(&mut self.slots, out, w, r, pool, |i, slot, row| {
            row.step_world(slot, actions.get(i), mode)
        })
    }

    /// [`VecEnv::step_into`] into owned buffers.
    pub fn step(&mut self, actions: ActionBatch<'_>, out: &mut VecBuffers) -> Result<(), EnvError> {
        self.step_into(actions, out.slices())
    }
}

/// The workers for `threads` threads (none for one).
fn start_pool(threads: usize) -> Result<Option<Pool>, EnvError> {
    if threads <= 1 {
        return Ok(None);
    }
    let workers = threads - 1;
    Pool::new(workers)
        .map(Some)
        .map_err(|source| EnvError::Threads { workers, source })
}

/// A copy of every world and its bookkeeping, with its own workers.
///
/// # Panics
/// When the system refuses to start the copy's worker threads (as `std::thread::spawn`
/// does).
impl<E: Env> Clone for VecEnv<E> {
    fn clone(&self) -> Self {
        let pool = start_pool(self.threads()).unwrap_or_else(|e| panic!("{e}"));
        Self {
            slots: self.slots.clone(),
            options: self.options,
            obs_len: self.obs_len,
            pool,
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CrowdNavEnv, CrowdNavOptions};

    fn vec_env(n: usize, threads: usize) -> VecEnv<CrowdNavEnv> {
        let env = CrowdNavEnv::new(Default::default(), CrowdNavOptions::default()).unwrap();
        let options = VecEnvOptions {
            threads,
            ..Default::default()
        };
        VecEnv::new(env, n, options).unwrap()
    }

    #[test]
    fn one_thread_starts_no_worker_and_more_start_one_fewer_than_asked() {
        assert!(vec_env(8, 1).pool.is_none());
        assert!(vec_env(1, 4).pool.is_none(), "one world, one thread");
        let v = vec_env(8, 3);
        assert_eq!(v.pool.as_ref().map(Pool::lanes), Some(3));
        let copy = v.clone();
        assert_eq!(copy.threads(), 3);
        assert_eq!(format!("{:?}", copy.pool), "Some(Pool { workers: 2 })");
    }
}
