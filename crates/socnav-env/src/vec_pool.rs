//! The persistent worker pool under [`VecEnv`](crate::VecEnv): `lanes - 1` threads started
//! once (when the vector env is built) and joined on drop; worker `k` serves lane `k`
//! (`1..lanes`), the calling thread lane 0. A run hands every lane the same job and
//! returns once every lane has finished.
//!
//! Why not `std::thread::scope` per step: spawning and joining a thread costs tens of
//! microseconds, while a 5-human world steps in about one, so scoped threads made small
//! vector envs several times slower on 2 threads than on 1.
//!
//! Signalling, std only:
//! - the caller publishes run `e` by storing the job's address, then the generation
//!   counter `epoch = e`, and wakes the parked workers, if any;
//! - a worker waits for the epoch to change by spinning briefly, then yielding, for up
//!   to [`SPIN`] (so back-to-back steps never sleep), then parks on a condvar;
//! - lane `k` is *claimed* for run `e` by moving its `claimed` counter from `e - 1` to `e`
//!   (compare-exchange), by its worker when it wakes, or by the caller once lane 0 is
//!   done: a worker that is not scheduled in time (more lanes than free cores, a loaded
//!   machine) costs a lane's work on the calling thread instead of a stall. Either way a
//!   lane is run once, whole, by one thread, over the same worlds, so the results do not
//!   change;
//! - a worker marks its lane `done = e` after its last access to the job; the caller
//!   waits for every lane's mark the same way (spin, yield, then park; the worker wakes
//!   it when it is parked).
//!
//! No wake-up is lost, and the hot path takes no lock: a thread about to park announces
//! it (a `SeqCst` counter or flag) while holding the mutex, then rechecks its condition
//! before each wait; the other side changes the condition (`SeqCst`), then reads the
//! announcement and only if it is set takes the mutex and notifies. In the single total
//! order of `SeqCst` operations either the recheck sees the change or the read sees the
//! announcement, and the notify cannot fall between the recheck and the wait because
//! the sleeper holds the mutex across both. Spurious wake-ups are rechecked.
//!
//! Failures: a job returning an error or panicking never leaves a lane unfinished. Each
//! lane runs under `catch_unwind`, so a worker thread survives a panic and the caller
//! always waits for every lane; then it resumes the lowest lane's panic on the calling
//! thread (`resume_unwind`), or else returns the lowest lane's error.
//!
//! SAFETY of the one `unsafe` block: the job is a `&dyn Fn` borrowed from the caller's
//! stack for one run. Its address is published with the lifetime erased; a worker
//! dereferences it only between claiming its lane for the run (which succeeds only while
//! that run is in progress) and marking the lane done, and [`Pool::run`] (which holds the
//! borrow) returns only after every lane is marked done, with no code between publishing
//! and waiting that can unwind. So every dereference happens while the job is alive.
//! `run` takes `&mut self`, so two runs never overlap.
#![allow(unsafe_code)]

use crate::error::EnvError;
use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a waiting thread spins and yields before it parks: longer than the gap
/// between back-to-back steps, short enough not to hold a core while the caller does
/// other work.
pub(crate) const SPIN: Duration = Duration::from_micros(50);

/// Checks before a waiting thread starts yielding (a microsecond or two).
const PURE_SPINS: u32 = 256;

/// The job of one run: called once with each lane index `0..lanes`.
pub(crate) type Job<'a> = dyn Fn(usize) -> Result<(), EnvError> + Sync + 'a;

/// The published form of a job: a thin pointer to this names the `&dyn Fn` on the
/// caller's stack.
struct JobRef<'a> {
    job: &'a Job<'a>,
}

type Panic = Box<dyn Any + Send + 'static>;

/// What went wrong in one lane.
enum Failure {
    Error(EnvError),
    Panic(Panic),
}

/// One worker lane's state, on its own cache lines (workers write them concurrently).
#[repr(align(128))]
struct LaneState {
    /// The last run this lane was claimed for (by its worker or the caller).
    claimed: AtomicU64,
    /// The last run this lane finished.
    done: AtomicU64,
    /// This lane's failure in the current run, if any.
    failure: Mutex<Option<Failure>>,
}

struct Shared {
    /// The current run's number (runs count from 1); only the caller writes it.
    epoch: AtomicU64,
    /// The current run's job.
    job: AtomicPtr<JobRef<'static>>,
    /// Set (before a last epoch bump) when the workers are to exit.
    shutdown: AtomicBool,
    /// Some lane recorded a failure in the current run.
    failed: AtomicBool,
    /// Worker lanes `1..lanes` at `lanes[k - 1]`.
    lanes: Box<[LaneState]>,
    /// Held by a thread between announcing that it parks and waiting, and by a notifier.
    sleep: Mutex<()>,
    /// Workers parked (or about to park) on `wake`.
    parked_workers: AtomicUsize,
    /// The caller is parked (or about to park) on `done`.
    caller_parked: AtomicBool,
    /// Parked workers wait here for the next epoch.
    wake: Condvar,
    /// The parked caller waits here for the lanes to finish.
    done: Condvar,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // Nothing panics while holding these locks; a poisoned one is still consistent.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Spins until `ready()` or [`SPIN`] has passed; true when it became ready. After a short
/// pure spin it yields between checks, so that with more lanes than free cores the thread
/// being waited for gets the core.
fn spin_until(ready: impl Fn() -> bool) -> bool {
    for _ in 0..PURE_SPINS {
        if ready() {
            return true;
        }
        std::hint::spin_loop();
    }
    let start = Instant::now();
    loop {
        std::thread::yield_now();
        if ready() {
            return true;
        }
        if start.elapsed() >= SPIN {
            return ready();
        }
    }
}

impl Shared {
    /// Waits for an epoch other than `seen` and returns it.
    fn next_epoch(&self, seen: u64) -> u64 {
        let current = || self.epoch.load(Ordering::SeqCst);
        if spin_until(|| current() != seen) {
            return current();
        }
        let mut guard = lock(&self.sleep);
        self.parked_workers.fetch_add(1, Ordering::SeqCst);
        while current() == seen {
            guard = self
                .wake
                .wait(guard)
                .unwrap_or_else(PoisonError::into_inner);
        }
        self.parked_workers.fetch_sub(1, Ordering::SeqCst);
        current()
    }

    /// Claims worker lane `k` for run `e`; false when someone else has.
    fn claim(&self, k: usize, e: u64) -> bool {
        let claimed = &self.lanes[k - 1].claimed;
        claimed
            .compare_exchange(e - 1, e, Ordering::AcqRel, Ordering::Relaxed)
            .is_ok()
    }

    /// Runs lane `k` of `job`, records its failure, marks it done for run `e` and wakes a
    /// parked caller.
    fn run_lane(&self, job: &Job<'_>, k: usize, e: u64) {
        let lane = &self.lanes[k - 1];
        let failure = match catch_unwind(AssertUnwindSafe(|| job(k))) {
            Ok(Ok(())) => None,
            Ok(Err(e)) => Some(Failure::Error(e)),
            Err(p) => Some(Failure::Panic(p)),
        };
        if let Some(f) = failure {
            *lock(&lane.failure) = Some(f);
            self.failed.store(true, Ordering::Relaxed);
        }
        // Release (and more): the caller that sees the mark sees this lane's writes and
        // failure.
        lane.done.store(e, Ordering::SeqCst);
        if self.caller_parked.load(Ordering::SeqCst) {
            let _guard = lock(&self.sleep);
            self.done.notify_one();
        }
    }

    /// Waits until every worker lane has finished run `e`.
    fn wait_done(&self, e: u64) {
        let finished = || (self.lanes.iter()).all(|l| l.done.load(Ordering::SeqCst) == e);
        if spin_until(finished) {
            return;
        }
        let mut guard = lock(&self.sleep);
        self.caller_parked.store(true, Ordering::SeqCst);
        while !finished() {
            guard = self
                .done
                .wait(guard)
                .unwrap_or_else(PoisonError::into_inner);
        }
        self.caller_parked.store(false, Ordering::SeqCst);
    }

    /// Starts run `e` of `job` and wakes the parked workers.
    fn publish(&self, job: *mut JobRef<'static>, e: u64) {
        self.job.store(job, Ordering::Relaxed);
        self.failed.store(false, Ordering::Relaxed);
        // Release (and more): a worker that sees the new epoch sees the stores above.
        self.epoch.store(e, Ordering::SeqCst);
        if self.parked_workers.load(Ordering::SeqCst) > 0 {
            let _guard = lock(&self.sleep);
            self.wake.notify_all();
        }
    }
}

/// Worker `k`'s loop: serves lane `k` of every run it claims, until shutdown.
fn serve(shared: &Shared, k: usize) {
    let mut seen = 0;
    loop {
        seen = shared.next_epoch(seen);
        if shared.shutdown.load(Ordering::Relaxed) {
            return;
        }
        if !shared.claim(k, seen) {
            continue; // the caller ran it (this worker was late)
        }
        // SAFETY: see the module doc. The claim succeeded, so run `seen` is in progress
        // and its caller keeps this job alive until this lane is marked done, in
        // `run_lane`, after the job's last use.
        let job = unsafe { &*shared.job.load(Ordering::Relaxed) }.job;
        shared.run_lane(job, k, seen);
    }
}

/// `workers` persistent threads serving lanes `1..=workers`; the caller serves lane 0.
pub(crate) struct Pool {
    shared: Arc<Shared>,
    handles: Vec<JoinHandle<()>>,
    /// The last run's number.
    epoch: u64,
}

impl std::fmt::Debug for Pool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pool")
            .field("workers", &self.shared.lanes.len())
            .finish()
    }
}

impl Pool {
    /// Starts `workers` threads (named `socnav-vec-1`, ...). On a spawn failure the
    /// threads already started are stopped and joined.
    pub(crate) fn new(workers: usize) -> std::io::Result<Self> {
        Self::with_workers(workers, workers)
    }

    /// `workers` worker lanes, threads started for the first `spawn` of them (the
    /// others' lanes always fall to the caller: a test of the claims).
    fn with_workers(workers: usize, spawn: usize) -> std::io::Result<Self> {
        let lane = || LaneState {
            claimed: AtomicU64::new(0),
            done: AtomicU64::new(0),
            failure: Mutex::new(None),
        };
        let shared = Arc::new(Shared {
            epoch: AtomicU64::new(0),
            job: AtomicPtr::new(std::ptr::null_mut()),
            shutdown: AtomicBool::new(false),
            failed: AtomicBool::new(false),
            lanes: (0..workers).map(|_| lane()).collect(),
            sleep: Mutex::new(()),
            parked_workers: AtomicUsize::new(0),
            caller_parked: AtomicBool::new(false),
            wake: Condvar::new(),
            done: Condvar::new(),
        });
        let mut pool = Pool {
            shared,
            handles: Vec::with_capacity(workers),
            epoch: 0,
        };
        for k in 1..=spawn.min(workers) {
            let shared = Arc::clone(&pool.shared);
            let handle = std::thread::Builder::new()
                .name(format!("socnav-vec-{k}"))
                .spawn(move || serve(&shared, k))?;
            pool.handles.push(handle);
        }
        Ok(pool)
    }

    /// Number of lanes: the workers and the calling thread.
    pub(crate) fn lanes(&self) -> usize {
        self.shared.lanes.len() + 1
    }

    /// Calls `job(lane)` once for every lane `0..lanes()` (lane 0 on this thread, the
    /// others on their workers unless this thread gets to them first), and returns when
    /// all are done: the lowest lane's panic is resumed here, else the lowest lane's error
    /// is returned.
    pub(crate) fn run(&mut self, job: &Job<'_>) -> Result<(), EnvError> {
        self.epoch += 1;
        let (e, shared) = (self.epoch, &*self.shared);
        let published = JobRef { job };
        let ptr = std::ptr::from_ref(&published).cast_mut();
        shared.publish(ptr.cast::<JobRef<'static>>(), e);
        // Nothing from here to `wait_done` unwinds (the lanes' panics are caught), so
        // `published` and what it borrows outlive every worker's use.
        let first = catch_unwind(AssertUnwindSafe(|| job(0)));
        for k in 1..self.lanes() {
            if shared.claim(k, e) {
                shared.run_lane(job, k, e);
            }
        }
        shared.wait_done(e);
        let (mut panic, mut error) = match first {
            Ok(Ok(())) => (None, None),
            Ok(Err(e)) => (None, Some(e)),
            Err(p) => (Some(p), None),
        };
        if shared.failed.load(Ordering::Relaxed) {
            for lane in shared.lanes.iter() {
                match lock(&lane.failure).take() {
                    Some(Failure::Panic(p)) if panic.is_none() => panic = Some(p),
                    Some(Failure::Error(e)) if error.is_none() => error = Some(e),
                    _ => {}
                }
            }
        }
        if let Some(p) = panic {
            resume_unwind(p);
        }
        error.map_or(Ok(()), Err)
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        // No run is in flight (`run` holds `&mut self`).
        self.shared.shutdown.store(true, Ordering::Relaxed);
        self.shared.publish(std::ptr::null_mut(), self.epoch + 1);
        for h in self.handles.drain(..) {
            // A worker catches its jobs' panics, so it only ends by returning.
            let _ = h.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::thread::ThreadId;

    /// Runs `pool` `runs` times; returns each lane's thread per run and the call counts.
    fn lane_threads(pool: &mut Pool, runs: usize) -> (Vec<Vec<ThreadId>>, Vec<usize>) {
        let lanes = pool.lanes();
        let calls: Vec<AtomicUsize> = (0..lanes).map(|_| AtomicUsize::new(0)).collect();
        let ids: Vec<Mutex<Vec<ThreadId>>> = (0..lanes).map(|_| Mutex::new(Vec::new())).collect();
        for _ in 0..runs {
            pool.run(&|k| {
                calls[k].fetch_add(1, Ordering::Relaxed);
                lock(&ids[k]).push(std::thread::current().id());
                Ok(())
            })
            .unwrap();
        }
        let ids = ids.into_iter().map(|m| m.into_inner().unwrap()).collect();
        (
            ids,
            calls.into_iter().map(AtomicUsize::into_inner).collect(),
        )
    }

    #[test]
    fn every_lane_runs_once_per_run_on_its_worker_or_the_caller() {
        let mut pool = Pool::new(3).unwrap();
        assert_eq!(pool.lanes(), 4);
        let (ids, calls) = lane_threads(&mut pool, 2000);
        assert_eq!(calls, vec![2000; 4]);
        let me = std::thread::current().id();
        assert!(ids[0].iter().all(|id| *id == me));
        for (lane, l) in ids.iter().enumerate().skip(1) {
            let mut threads: Vec<_> = l.iter().filter(|id| **id != me).collect();
            threads.dedup();
            assert!(
                threads.len() <= 1,
                "lane {lane} ran on one worker: {threads:?}"
            );
        }
        let workers: std::collections::BTreeSet<_> = (ids.iter().skip(1))
            .filter_map(|l| l.iter().find(|id| **id != me))
            .map(|id| format!("{id:?}"))
            .collect();
        let served = ids.iter().skip(1).filter(|l| l.iter().any(|id| *id != me));
        assert_eq!(workers.len(), served.count(), "one worker per lane");
    }

    #[test]
    fn the_caller_runs_the_lanes_of_workers_that_do_not_come() {
        // Lanes 2 and 3 have no thread: every run still runs every lane once.
        let mut pool = Pool::with_workers(3, 1).unwrap();
        let (ids, calls) = lane_threads(&mut pool, 500);
        assert_eq!(calls, vec![500; 4]);
        let me = std::thread::current().id();
        assert!(ids[2].iter().chain(&ids[3]).all(|id| *id == me));
        let mut idle = Pool::with_workers(2, 0).unwrap();
        assert_eq!(lane_threads(&mut idle, 3).1, vec![3; 3]);
    }

    #[test]
    fn workers_and_caller_park_and_wake_without_losing_a_run() {
        let mut pool = Pool::new(2).unwrap();
        let done = AtomicUsize::new(0);
        for i in 0..20u64 {
            // Alternately: workers idle past the spin; lane 2 slower than the spin.
            if i % 2 == 0 {
                std::thread::sleep(SPIN * 4);
            }
            pool.run(&|k| {
                if k == 2 && i % 2 == 1 {
                    std::thread::sleep(SPIN * 4);
                }
                done.fetch_add(1, Ordering::Relaxed);
                Ok(())
            })
            .unwrap();
            assert_eq!(done.load(Ordering::Relaxed), 3 * (i as usize + 1));
        }
    }

    #[test]
    fn a_panic_is_resumed_after_every_lane_finished_and_beats_errors() {
        let mut pool = Pool::new(3).unwrap();
        let slow_finished = AtomicBool::new(false);
        let caught = catch_unwind(AssertUnwindSafe(|| {
            pool.run(&|k| match k {
                1 => Err(EnvError::NeedsReset),
                2 => panic!("lane 2"),
                3 => {
                    std::thread::sleep(SPIN * 20);
                    slow_finished.store(true, Ordering::Relaxed);
                    panic!("lane 3")
                }
                _ => Ok(()),
            })
        }));
        let payload = caught.unwrap_err();
        assert_eq!(payload.downcast_ref::<&str>(), Some(&"lane 2"));
        assert!(slow_finished.load(Ordering::Relaxed), "waited for lane 3");
        // Nothing stale is left: the next runs succeed, then the lowest error wins.
        let (_, calls) = lane_threads(&mut pool, 10);
        assert_eq!(calls, vec![10; 4]);
        let r = pool.run(&|k| match k {
            0 => Ok(()),
            k => Err(EnvError::option("lane", k, "none")),
        });
        assert!(matches!(r, Err(EnvError::InvalidOption { value, .. }) if value == "1"));
        let r = catch_unwind(AssertUnwindSafe(|| {
            pool.run(&|k| if k == 0 { panic!("caller") } else { Ok(()) })
        }));
        assert_eq!(r.unwrap_err().downcast_ref::<&str>(), Some(&"caller"));
        assert!(pool.run(&|_| Ok(())).is_ok());
    }

    #[test]
    fn dropping_the_pool_joins_its_workers() {
        let pool = Pool::new(4).unwrap();
        let shared = Arc::downgrade(&pool.shared);
        assert_eq!(shared.strong_count(), 5);
        drop(pool);
        assert_eq!(shared.strong_count(), 0, "every worker returned");
        drop(Pool::new(0).unwrap());
    }
}
