//! The engine under [`VecEnv`](crate::VecEnv): one world's part of the output buffers
//! (its observation, reward, flags, ...: a [`Row`]), the per-world step with autoreset,
//! and the loop over a chunk of consecutive worlds, run inline for one thread or once per
//! pool lane (the chunks cut by `vec_shards`, the threads kept by `vec_pool`). Every world
//! is written by exactly one thread, in the same order within its chunk, so the buffers
//! come out the same for any thread count.

use crate::action::EnvAction;
use crate::env::{Env, RewardComponents, StepResult};
use crate::error::EnvError;
use crate::vec_buffers::{AutoresetMode, Slot, VecSlices};
use crate::vec_pool::Pool;
use crate::vec_shards::{Chunk, Shards};

/// One world's row of the (world-major) output buffers.
pub(crate) struct Row<'a> {
    pub(crate) obs: &'a mut [f32],
    reward: &'a mut f64,
    vector: &'a mut [f64],
    terminated: &'a mut bool,
    truncated: &'a mut bool,
    final_obs: &'a mut [f32],
    has_final: &'a mut bool,
}

impl Row<'_> {
    /// Zero reward and components, both flags and `has_final` false.
    pub(crate) fn clear_step(&mut self) {
        *self.reward = 0.0;
        self.vector.fill(0.0);
        *self.terminated = false;
        *self.truncated = false;
        *self.has_final = false;
    }

    fn record<I, V: RewardComponents>(&mut self, s: &StepResult<I, V>) {
        *self.reward = s.reward;
        s.reward_vector.write(self.vector);
        *self.terminated = s.terminated;
        *self.truncated = s.truncated;
        *self.has_final = false;
    }

    /// Steps world `slot` with `action`, resetting it as `mode` says.
    pub(crate) fn step_world<E: Env>(
        &mut self,
        slot: &mut Slot<E>,
        action: EnvAction,
        mode: AutoresetMode,
    ) -> Result<(), EnvError> {
        if mode == AutoresetMode::NextStep && slot.pending_reset {
            self.clear_step();
            slot.pending_reset = false;
            slot.info = None;
            slot.final_info = None;
            slot.reset_info = Some(slot.env.reset_seeded_into(None, self.obs)?);
            return Ok(());
        }
        let s = slot.env.step_into(action, self.obs)?;
        self.record(&s);
        slot.final_info = None;
        match mode {
            AutoresetMode::NextStep => slot.pending_reset = s.done(),
            AutoresetMode::SameStep if s.done() => {
                self.final_obs.copy_from_slice(self.obs);
                *self.has_final = true;
                slot.final_info = Some(s.info.clone());
                slot.reset_info = Some(slot.env.reset_seeded_into(None, self.obs)?);
            }
            AutoresetMode::SameStep => {}
        }
        slot.info = Some(s.info);
        Ok(())
    }
}

/// Calls `f(i, slot_i, row_i)` for every world: inline when `pool` is `None`, else lane by
/// lane on the pool (lane `k` owns the worlds [`lane_range`](crate::vec_shards::lane_range)
/// gives it); returns the error of the lowest-numbered world that failed, if any (a
/// failing world stops its lane; the other lanes finish). A panic in any world is resumed
/// here once every lane has stopped.
pub(crate) fn run<E, F>(
    slots: &mut [Slot<E>],
    out: VecSlices<'_>,
    obs_len: usize,
    reward_dim: usize,
    pool: Option<&mut Pool>,
    f: F,
) -> Result<(), EnvError>
where
    E: Env,
    F: Fn(usize, &mut Slot<E>, &mut Row<'_>) -> Result<(), EnvError> + Sync,
{
    let (w, r) = (obs_len, reward_dim);
    let Some(pool) = pool else {
        return run_chunk(
            Chunk {
                start: 0,
                slots,
                out,
            },
            w,
            r,
            &f,
        );
    };
    let shards = Shards::new(slots, out, w, r, pool.lanes());
    pool.run(&|k| run_chunk(shards.lane(k), w, r, &f))
}

/// Runs `f` over the worlds of one chunk, in order, stopping at the first error.
fn run_chunk<E, F>(c: Chunk<'_, E>, w: usize, r: usize, f: &F) -> Result<(), EnvError>
where
    E: Env,
    F: Fn(usize, &mut Slot<E>, &mut Row<'_>) -> Result<(), EnvError>,
{
    let o = c.out;
    let rows = o
        .observations
        .chunks_exact_mut(w.max(1))
        .zip(o.final_observations.chunks_exact_mut(w.max(1)))
        .zip(
            o.reward_vectors
                .chunks_mut(r.max(1))
                .chain(std::iter::repeat_with(|| &mut [][..])),
        )
        .zip(o.rewards.iter_mut().zip(o.terminated.iter_mut()))
        .zip(o.truncated.iter_mut().zip(o.has_final.iter_mut()));
    for (j, (slot, ((((obs, final_obs), vector), (reward, term)), (trunc, fin)))) in
        c.slots.iter_mut().zip(rows).enumerate()
    {
        let mut row = Row {
            obs,
            reward,
            vector: &mut vector[..r],
            terminated: term,
            truncated: trunc,
            final_obs,
            has_final: fin,
        };
        f(c.start + j, slot, &mut row)?;
    }
    Ok(())
}
