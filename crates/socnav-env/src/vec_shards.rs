//! The caller's worlds and output buffers cut into one disjoint [`Chunk`] per lane, for
//! the [`VecEnv`](crate::VecEnv) worker pool: lane `k` of `lanes` always owns the same
//! contiguous worlds ([`lane_range`], sizes differing by at most one), so which thread
//! steps a world never depends on scheduling, and the results not on the thread count.
//!
//! Why raw parts: the pool's threads outlive every step, so they cannot borrow the
//! caller's `&mut` slices through `std::thread::scope`. [`Shards`] takes those `&'a mut`
//! borrows (so nothing else can touch them for `'a`), keeps their addresses, and hands
//! out lane `k`'s sub-slices, with lifetime `'a`, at most once: a claim bit per lane makes
//! a second claim panic instead of aliasing. Lanes' ranges never overlap, so every element
//! is reachable through one `&mut` at a time: exactly what `split_at_mut` would give,
//! with the split done on whichever thread serves the lane.
#![allow(unsafe_code)]

use crate::env::Env;
use crate::vec_buffers::{MAX_THREADS as MAX_LANES, Slot, VecSlices};
use std::marker::PhantomData;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};

/// The worlds of lane `k` of `lanes` over `n` worlds: `k * n / lanes .. (k + 1) * n / lanes`.
pub(crate) fn lane_range(n: usize, lanes: usize, k: usize) -> Range<usize> {
    k * n / lanes..(k + 1) * n / lanes
}

/// A run of consecutive worlds (`start..start + slots.len()`) and their parts of the
/// buffers.
pub(crate) struct Chunk<'a, E: Env> {
    pub(crate) start: usize,
    pub(crate) slots: &'a mut [Slot<E>],
    pub(crate) out: VecSlices<'a>,
}

/// The address and length of a slice whose `&mut` borrow a [`Shards`] holds.
struct Raw<T> {
    ptr: *mut T,
    len: usize,
}

// SAFETY: a `Raw` is only read through `Shards::lane`, which hands each element to one
// thread at a time as `&mut T`: sharing or sending it is sending `&mut T`, so `T: Send`.
unsafe impl<T: Send> Send for Raw<T> {}
// SAFETY: as above.
unsafe impl<T: Send> Sync for Raw<T> {}

impl<T> Raw<T> {
    fn new(slice: &mut [T]) -> Self {
        Self {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
        }
    }

    /// Elements `rows.start * width .. rows.end * width`.
    ///
    /// # Safety
    /// The slice must still be exclusively borrowed for `'a` (by the `Shards` that made
    /// this), and no other live reference may overlap the returned range.
    unsafe fn rows<'a>(&self, rows: &Range<usize>, width: usize) -> &'a mut [T] {
        let (start, end) = (rows.start * width, rows.end * width);
        assert!(start <= end && end <= self.len, "lane outside its buffer");
        // SAFETY: in bounds (checked above) of one live allocation; exclusive by the
        // caller's contract.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(start), end - start) }
    }
}

/// Worlds and buffers of one run, borrowed for `'a`, handed out lane by lane.
pub(crate) struct Shards<'a, E: Env> {
    slots: Raw<Slot<E>>,
    observations: Raw<f32>,
    rewards: Raw<f64>,
    reward_vectors: Raw<f64>,
    terminated: Raw<bool>,
    truncated: Raw<bool>,
    final_observations: Raw<f32>,
    has_final: Raw<bool>,
    obs_len: usize,
    reward_dim: usize,
    lanes: usize,
    /// Bit `k`: lane `k` was handed out.
    claimed: [AtomicU64; MAX_LANES / 64],
    /// The borrows' lifetime (their element types' auto traits come through `Raw`).
    _borrow: PhantomData<&'a mut ()>,
}

impl<'a, E: Env> Shards<'a, E> {
    /// Takes the borrows of `slots` (`n` worlds) and `out` (sized for `n` worlds of
    /// `obs_len` values and `reward_dim` components; panics otherwise), cut into `lanes`
    /// lanes (`1..=MAX_LANES`).
    pub(crate) fn new(
        slots: &'a mut [Slot<E>],
        out: VecSlices<'a>,
        obs_len: usize,
        reward_dim: usize,
        lanes: usize,
    ) -> Self {
        let (n, w, r) = (slots.len(), obs_len, reward_dim);
        assert!((1..=MAX_LANES).contains(&lanes), "lanes out of range");
        let lens = [
            (out.observations.len(), n * w),
            (out.rewards.len(), n),
            (out.reward_vectors.len(), n * r),
            (out.terminated.len(), n),
            (out.truncated.len(), n),
            (out.final_observations.len(), n * w),
            (out.has_final.len(), n),
        ];
        assert!(lens.iter().all(|(got, want)| got == want), "buffer sizes");
        Self {
            slots: Raw::new(slots),
            observations: Raw::new(out.observations),
            rewards: Raw::new(out.rewards),
            reward_vectors: Raw::new(out.reward_vectors),
            terminated: Raw::new(out.terminated),
            truncated: Raw::new(out.truncated),
            final_observations: Raw::new(out.final_observations),
            has_final: Raw::new(out.has_final),
            obs_len,
            reward_dim,
            lanes,
            claimed: Default::default(),
            _borrow: PhantomData,
        }
    }

    /// Lane `k`'s worlds and buffers; panics for `k >= lanes` or a lane claimed before.
    pub(crate) fn lane(&self, k: usize) -> Chunk<'a, E> {
        assert!(k < self.lanes, "lane {k} of {}", self.lanes);
        let bit = 1u64 << (k % 64);
        let before = self.claimed[k / 64].fetch_or(bit, Ordering::Relaxed);
        assert!(before & bit == 0, "lane {k} claimed twice");
        let rows = lane_range(self.slots.len, self.lanes, k);
        let (w, r) = (self.obs_len, self.reward_dim);
        // SAFETY: `self` holds the `&'a mut` borrows the `Raw`s came from (`new` took them),
        // lanes' row ranges are disjoint (`lane_range` is increasing in `k`) and lane `k`
        // is handed out once (the claim bit above), so these slices overlap no other live
        // reference. The lengths were checked against `n` in `new`.
        unsafe {
            Chunk {
                start: rows.start,
                slots: self.slots.rows(&rows, 1),
                out: VecSlices {
                    observations: self.observations.rows(&rows, w),
                    rewards: self.rewards.rows(&rows, 1),
                    reward_vectors: self.reward_vectors.rows(&rows, r),
                    terminated: self.terminated.rows(&rows, 1),
                    truncated: self.truncated.rows(&rows, 1),
                    final_observations: self.final_observations.rows(&rows, w),
                    has_final: self.has_final.rows(&rows, 1),
                },
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vec_buffers::VecBuffers;
    use crate::{CrowdNavEnv, CrowdNavOptions};

    fn slots(n: usize) -> Vec<Slot<CrowdNavEnv>> {
        let env = CrowdNavEnv::new(Default::default(), CrowdNavOptions::default()).unwrap();
        let slot = Slot {
            env,
            pending_reset: false,
            info: None,
            final_info: None,
            reset_info: None,
        };
        vec![slot; n]
    }

    fn buffers(n: usize, w: usize, r: usize) -> VecBuffers {
        VecBuffers {
            observations: vec![0.0; n * w],
            rewards: vec![0.0; n],
            reward_vectors: vec![0.0; n * r],
            terminated: vec![false; n],
            truncated: vec![false; n],
            final_observations: vec![0.0; n * w],
            has_final: vec![false; n],
        }
    }

    #[test]
    fn lanes_handed_to_threads_write_exactly_their_own_rows() {
        let (n, w, r, lanes) = (11, 3, 2, 4);
        let mut slots = slots(n);
        let mut buf = buffers(n, w, r);
        let shards = Shards::new(&mut slots, buf.slices(), w, r, lanes);
        std::thread::scope(|s| {
            for k in (0..lanes).rev() {
                let shards = &shards;
                s.spawn(move || {
                    let c = shards.lane(k);
                    assert_eq!(c.start..c.start + c.slots.len(), lane_range(n, lanes, k));
                    let v = (k + 1) as f32;
                    c.out.observations.fill(v);
                    c.out.final_observations.fill(-v);
                    c.out.rewards.fill(v.into());
                    c.out.reward_vectors.fill(v.into());
                    c.out.terminated.fill(k % 2 == 0);
                    c.out.truncated.fill(true);
                    c.out.has_final.fill(true);
                    for slot in c.slots {
                        slot.pending_reset = true;
                    }
                });
            }
        });
        for k in 0..lanes {
            let rows = lane_range(n, lanes, k);
            let v = (k + 1) as f32;
            let obs = &buf.observations[rows.start * w..rows.end * w];
            assert!(obs.iter().all(|x| *x == v));
            let fin = &buf.final_observations[rows.start * w..rows.end * w];
            assert!(fin.iter().all(|x| *x == -v));
            let vec = &buf.reward_vectors[rows.start * r..rows.end * r];
            assert!(vec.iter().all(|x| *x == v as f64));
            assert!(buf.rewards[rows.clone()].iter().all(|x| *x == v as f64));
            assert!(buf.terminated[rows].iter().all(|t| *t == (k % 2 == 0)));
        }
        assert!(buf.truncated.iter().chain(&buf.has_final).all(|t| *t));
        assert!(slots.iter().all(|s| s.pending_reset));
    }

    #[test]
    #[should_panic(expected = "lane 1 claimed twice")]
    fn a_lane_is_handed_out_once() {
        let mut slots = slots(4);
        let mut buf = buffers(4, 2, 0);
        let shards = Shards::new(&mut slots, buf.slices(), 2, 0, 2);
        let _first = shards.lane(1);
        let _second = shards.lane(1);
    }

    #[test]
    #[should_panic(expected = "buffer sizes")]
    fn buffers_of_the_wrong_size_are_refused() {
        let mut slots = slots(4);
        let mut buf = buffers(3, 2, 0);
        let _ = Shards::new(&mut slots, buf.slices(), 2, 0, 2);
    }

    #[test]
    fn lanes_are_contiguous_balanced_and_cover_every_world() {
        for n in 1..40 {
            for lanes in 1..=n.min(9) {
                let ranges: Vec<_> = (0..lanes).map(|k| lane_range(n, lanes, k)).collect();
                assert_eq!(ranges[0].start, 0);
                assert_eq!(ranges[lanes - 1].end, n);
                assert!(ranges.windows(2).all(|p| p[0].end == p[1].start));
                let sizes: Vec<_> = ranges.iter().map(|r| r.len()).collect();
                let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
                assert!(hi - lo <= 1 && *lo >= 1, "n {n} lanes {lanes}: {sizes:?}");
            }
        }
    }
}
