//! VecEnv's worker pool: the default thread rule, panics and errors in worker lanes
//! reaching the caller without a deadlock, workers parked between slow steps, slow
//! worlds that make the caller park, and vector envs that move between threads or are
//! cloned. A small probe env makes chosen worlds panic, fail or sleep.

use super::vec::crowd;
use socnav_env::{
    ActionBatch, AutoresetMode, CrowdNavEnv, Env, EnvAction, EnvError, GoalSeekingEnv,
    MIN_WORLDS_PER_THREAD, Space, StepResult, VecBuffers, VecEnv, VecEnvOptions, world_seed,
};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Duration;

const SEED: u64 = 17;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Fault {
    Panic,
    Error,
    Sleep,
}

/// A tiny env whose episodes last 5 steps; the worlds listed in `faults` misbehave on
/// every step `at` of their first episode (a world knows itself by its reset seed).
#[derive(Clone, Debug)]
struct Probe {
    obs: Space,
    act: Space,
    seed: u64,
    t: u64,
    at: u64,
    faults: Vec<(usize, Fault)>,
    world: Option<usize>,
}

impl Probe {
    fn new(at: u64, faults: &[(usize, Fault)]) -> Self {
        Self {
            obs: Space::Box(socnav_env::BoxSpace::uniform(-1e9, 1e9, &[2])),
            act: Space::Discrete { n: 3 },
            seed: 0,
            t: 0,
            at,
            faults: faults.to_vec(),
            world: None,
        }
    }
}

impl Env for Probe {
    type ResetInfo = u64;
    type Info = u64;
    type RewardVector = ();

    fn observation_space(&self) -> &Space {
        &self.obs
    }
    fn action_space(&self) -> &Space {
        &self.act
    }
    fn check_action(&self, _action: EnvAction) -> Result<(), EnvError> {
        Ok(())
    }
    fn reset_seeded_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<u64, EnvError> {
        if let Some(s) = seed {
            self.world = (0..64).find(|&i| world_seed(SEED, i) == s);
        }
        self.seed = seed.unwrap_or(self.seed.wrapping_add(1));
        self.t = 0;
        obs.copy_from_slice(&[(self.seed % 1000) as f32, 0.0]);
        Ok(self.seed)
    }
    fn step_into(
        &mut self,
        action: EnvAction,
        obs: &mut [f32],
    ) -> Result<StepResult<u64, ()>, EnvError> {
        self.t += 1;
        let fault = self.faults.iter().find(|f| Some(f.0) == self.world);
        match fault {
            Some(&(world, Fault::Panic)) if self.t == self.at => panic!("probe panic {world}"),
            Some(&(world, Fault::Error)) if self.t == self.at => {
                return Err(EnvError::BufferSize {
                    what: "probe",
                    expected: world,
                    got: 0,
                });
            }
            Some((_, Fault::Sleep)) => std::thread::sleep(Duration::from_millis(2)),
            _ => {}
        }
        let EnvAction::Discrete(a) = action else {
            unreachable!()
        };
        obs[1] = (self.t * 10 + a as u64) as f32;
        Ok(StepResult {
            reward: self.t as f64,
            reward_vector: (),
            terminated: self.t == 5,
            truncated: false,
            info: self.t,
        })
    }
}

fn probe_vec(n: usize, threads: usize, at: u64, faults: &[(usize, Fault)]) -> VecEnv<Probe> {
    let options = VecEnvOptions {
        threads,
        ..Default::default()
    };
    VecEnv::new(Probe::new(at, faults), n, options).unwrap()
}

fn step_all<E: Env>(v: &mut VecEnv<E>, buf: &mut VecBuffers) -> Result<(), EnvError> {
    let actions: Vec<i64> = (0..v.len() as i64).map(|i| i % 3).collect();
    v.step(ActionBatch::Discrete(&actions), buf)
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<String>().cloned().unwrap_or_default()
}

#[test]
fn vec_env_default_threads_follow_the_documented_rule() {
    let auto = VecEnvOptions::default();
    assert_eq!(auto.threads, 0);
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    for n in [
        1,
        MIN_WORLDS_PER_THREAD - 1,
        2 * MIN_WORLDS_PER_THREAD,
        65_536,
    ] {
        let want = cores.min(n / MIN_WORLDS_PER_THREAD).clamp(1, 256);
        assert_eq!(auto.threads_for(n), want, "{n} worlds");
    }
    let three = VecEnvOptions { threads: 3, ..auto };
    assert_eq!((three.threads_for(2), three.threads_for(1000)), (2, 3));
    assert_eq!(probe_vec(2, 0, 0, &[]).threads(), 1);
    assert_eq!(probe_vec(2, 3, 0, &[]).threads(), 2);
    assert_eq!(probe_vec(9, 1, 0, &[]).threads(), 1);
}

#[test]
fn a_panic_in_any_lane_reaches_the_caller_and_the_pool_stays_usable() {
    // 6 worlds on 3 lanes: world 0 is the calling thread's, 3 and 5 are workers'.
    for world in [5, 3, 0] {
        let mut v = probe_vec(6, 3, 2, &[(world, Fault::Panic)]);
        let mut buf = VecBuffers::for_env(&v);
        v.reset(Some(SEED), &mut buf).unwrap();
        step_all(&mut v, &mut buf).unwrap();
        let p = catch_unwind(AssertUnwindSafe(|| step_all(&mut v, &mut buf))).unwrap_err();
        assert_eq!(panic_message(p), format!("probe panic {world}"));
        // The other worlds stepped; every world steps again afterwards.
        let other = (world + 2) % 6; // in another lane

        assert_eq!(buf.rewards[other], 2.0);
        step_all(&mut v, &mut buf).unwrap();
        assert_eq!(buf.rewards[other], 3.0);
        assert_eq!(buf.rewards[world], 3.0);
    }
    // Two panicking lanes: the lowest world's panic is the one resumed.
    let mut v = probe_vec(6, 3, 1, &[(4, Fault::Panic), (2, Fault::Panic)]);
    let mut buf = VecBuffers::for_env(&v);
    v.reset(Some(SEED), &mut buf).unwrap();
    let p = catch_unwind(AssertUnwindSafe(|| step_all(&mut v, &mut buf))).unwrap_err();
    assert_eq!(panic_message(p), "probe panic 2");
}

#[test]
fn an_error_in_a_worker_lane_is_returned_lowest_world_first() {
    for threads in [1, 2, 3, 6] {
        let mut v = probe_vec(6, threads, 2, &[(5, Fault::Error), (3, Fault::Error)]);
        let mut buf = VecBuffers::for_env(&v);
        v.reset(Some(SEED), &mut buf).unwrap();
        step_all(&mut v, &mut buf).unwrap();
        match step_all(&mut v, &mut buf) {
            Err(EnvError::BufferSize { expected: 3, .. }) => {}
            other => panic!("{threads} threads: {other:?}"),
        }
        assert_eq!(buf.rewards[0], 2.0, "the other lanes finished");
        if threads >= 3 {
            // Both failing worlds were reached (each leads its lane): all step again.
            step_all(&mut v, &mut buf).unwrap();
        }
    }
}

#[test]
fn workers_park_between_slow_steps_and_the_caller_parks_on_slow_worlds() {
    // Steps further apart than the spin, and a worker-lane world slower than it.
    let run = |threads: usize, pause: bool| {
        let mut v = probe_vec(5, threads, 0, &[(4, Fault::Sleep)]);
        let mut buf = VecBuffers::for_env(&v);
        v.reset(Some(SEED), &mut buf).unwrap();
        let mut out = vec![buf.clone()];
        for _ in 0..12 {
            if pause {
                std::thread::sleep(Duration::from_millis(3));
            }
            step_all(&mut v, &mut buf).unwrap();
            out.push(buf.clone());
        }
        out
    };
    let one = run(1, false);
    assert_eq!(one, run(3, true));
    assert_eq!(one, run(2, false));
}

#[test]
fn a_vec_env_moves_to_another_thread_and_its_clone_steps_alike() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<VecEnv<CrowdNavEnv>>(); // what a PyO3 class needs
    send_sync::<VecEnv<GoalSeekingEnv>>();
    let options = VecEnvOptions {
        threads: 2,
        autoreset: AutoresetMode::SameStep,
    };
    let mut v = VecEnv::new(crowd(5), 5, options).unwrap();
    let mut buf = VecBuffers::for_env(&v);
    v.reset(Some(SEED), &mut buf).unwrap();
    for _ in 0..5 {
        step_all(&mut v, &mut buf).unwrap();
    }
    let mut copy = v.clone();
    assert_eq!(copy.threads(), 2);
    let mut copy_buf = buf.clone();
    let moved = std::thread::spawn(move || {
        for _ in 0..30 {
            step_all(&mut v, &mut buf).unwrap();
        }
        (v, buf)
    });
    for _ in 0..30 {
        step_all(&mut copy, &mut copy_buf).unwrap();
    }
    let (v, buf) = moved.join().unwrap();
    assert_eq!(buf, copy_buf);
    assert_eq!(v.env(3).world().steps(), copy.env(3).world().steps());
    drop(v);
    // The whole run equals a one-thread run's.
    let one = VecEnvOptions {
        threads: 1,
        ..options
    };
    let mut straight = VecEnv::new(crowd(5), 5, one).unwrap();
    let mut straight_buf = VecBuffers::for_env(&straight);
    straight.reset(Some(SEED), &mut straight_buf).unwrap();
    let mut resets = 0;
    for _ in 0..35 {
        step_all(&mut straight, &mut straight_buf).unwrap();
        resets += straight_buf.has_final.iter().filter(|f| **f).count();
    }
    assert_eq!(straight_buf, copy_buf);
    assert!(
        resets > 0,
        "35 steps of these worlds include same-step resets"
    );
}
