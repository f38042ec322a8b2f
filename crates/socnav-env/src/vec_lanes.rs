//! The engine under [`VecEnv`](crate::VecEnv): the output buffers cut into one lane per
//! world (its observation, reward, flags, ...), worlds grouped into contiguous chunks,
//! one chunk per `std::thread::scope` thread (the first on the calling thread), and the
//! per-world step with autoreset. Every lane is written by exactly one thread, so the
//! buffers come out the same for any thread count.

use crate::action::EnvAction;
use crate::env::{Env, RewardComponents, StepResult};
use crate::error::EnvError;
use crate::vec_buffers::{AutoresetMode, Slot, VecSlices};

/// One world's part of the output buffers.
pub(crate) struct Lane<'a> {
    pub(crate) obs: &'a mut [f32],
    reward: &'a mut f64,
    vector: &'a mut [f64],
    terminated: &'a mut bool,
    truncated: &'a mut bool,
    final_obs: &'a mut [f32],
    has_final: &'a mut bool,
}

impl Lane<'_> {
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

/// A run of consecutive worlds and their parts of the buffers.
struct Chunk<'a, E: Env> {
    start: usize,
    slots: &'a mut [Slot<E>],
    out: VecSlices<'a>,
}

fn cut<'a, T>(rest: &mut &'a mut [T], n: usize) -> &'a mut [T] {
    let (head, tail) = std::mem::take(rest).split_at_mut(n);
    *rest = tail;
    head
}

/// Calls `f(i, slot_i, lane_i)` for every world, in chunks over up to `threads` threads;
/// returns the error of the lowest-numbered world that failed, if any (a failing world
/// stops its chunk; the other chunks finish).
pub(crate) fn run<E, F>(
    slots: &mut [Slot<E>],
    out: VecSlices<'_>,
    obs_len: usize,
    reward_dim: usize,
    threads: usize,
    f: F,
) -> Result<(), EnvError>
where
    E: Env,
    F: Fn(usize, &mut Slot<E>, &mut Lane<'_>) -> Result<(), EnvError> + Sync,
{
    let n = slots.len();
    let per = n.div_ceil(threads.clamp(1, n.max(1))).max(1);
    let (w, r) = (obs_len, reward_dim);
    let VecSlices {
        mut observations,
        mut rewards,
        mut reward_vectors,
        mut terminated,
        mut truncated,
        mut final_observations,
        mut has_final,
    } = out;
    let mut rest = slots;
    let mut chunks = Vec::new();
    let mut start = 0;
    while !rest.is_empty() {
        let k = per.min(rest.len());
        chunks.push(Chunk {
            start,
            slots: cut(&mut rest, k),
            out: VecSlices {
                observations: cut(&mut observations, k * w),
                rewards: cut(&mut rewards, k),
                reward_vectors: cut(&mut reward_vectors, k * r),
                terminated: cut(&mut terminated, k),
                truncated: cut(&mut truncated, k),
                final_observations: cut(&mut final_observations, k * w),
                has_final: cut(&mut has_final, k),
            },
        });
        start += k;
    }
    let run_chunk = |c: Chunk<'_, E>| -> Result<(), EnvError> {
        let o = c.out;
        let lanes = o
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
            c.slots.iter_mut().zip(lanes).enumerate()
        {
            let mut lane = Lane {
                obs,
                reward,
                vector: &mut vector[..r],
                terminated: term,
                truncated: trunc,
                final_obs,
                has_final: fin,
            };
            f(c.start + j, slot, &mut lane)?;
        }
        Ok(())
    };
    if chunks.len() <= 1 {
        return chunks.pop().map_or(Ok(()), run_chunk);
    }
    let run_chunk = &run_chunk;
    std::thread::scope(|scope| {
        let mut chunks = chunks.into_iter();
        let first = chunks.next();
        let handles: Vec<_> = chunks.map(|c| scope.spawn(move || run_chunk(c))).collect();
        let mut result = first.map_or(Ok(()), run_chunk);
        for h in handles {
            let r = h.join().unwrap_or_else(|p| std::panic::resume_unwind(p));
            if result.is_ok() {
                result = r;
            }
        }
        result
    })
}
