//! The learner: a value network, its target copy, the optimiser and the replay memory, and
//! the two updates CrowdNav makes — a batch of MSE regression on value targets, and the
//! memory targets of a finished episode (discounted returns for imitation, one-step TD
//! targets from the target network for RL).
//!
//! A batch's gradient is computed in `batch_parts` equal parts, parts 1.. on worker threads
//! that live for a whole `optimize_*` call, and summed in a fixed order, so the weights depend on `batch_parts`, never on the number of
//! cores or on thread scheduling. (They can differ between CPU families: the sgemm kernel
//! is picked at run time, and FMA and non-FMA kernels round differently.)

use crate::memory::{ReplayMemory, Sample};
use crate::network::ValueNetwork;
use crate::state::StateBatch;
use socnav_nn::{Grads, Sgd, SplitMix64, Tape, TapePool};
use std::sync::{RwLock, mpsc};

/// The trainable state of a run.
#[derive(Clone, Debug)]
pub struct Learner {
    /// The network being trained.
    pub net: ValueNetwork,
    /// The target network (TD targets).
    pub target: ValueNetwork,
    /// The optimiser.
    pub sgd: Sgd,
    /// The replay memory.
    pub memory: ReplayMemory,
    /// Batch sampling.
    pub rng: SplitMix64,
    batch_parts: usize,
    parts: Vec<PartScratch>,
}

/// One stored step of an episode: the transformed state and the reward that followed.
#[derive(Clone, Debug)]
pub struct StepRecord {
    /// Transformed joint state rows.
    pub rows: Vec<f32>,
    /// Humans in the state.
    pub humans: usize,
    /// Reward of the step taken from this state.
    pub reward: f64,
}

/// Scratch of one batch part: its gradient and its tape buffers.
#[derive(Clone, Debug)]
struct PartScratch {
    grads: Grads,
    pool: TapePool,
}

impl PartScratch {
    fn empty() -> Self {
        Self {
            grads: Grads { values: Vec::new() },
            pool: TapePool::default(),
        }
    }
}

/// A batch part sent to a gradient worker, with the scratch it computes into.
struct Job {
    indices: Vec<usize>,
    total: usize,
    scratch: PartScratch,
}

/// The main thread's handle on one gradient worker.
struct Worker {
    jobs: mpsc::Sender<Job>,
    done: mpsc::Receiver<(f32, PartScratch)>,
    /// The worker's scratch while no job is out (`None` while it computes).
    scratch: Option<PartScratch>,
}

fn part_grads(
    net: &ValueNetwork,
    batch: &StateBatch,
    targets: &[f32],
    total: usize,
    s: &mut PartScratch,
) -> f32 {
    s.grads.zero();
    let mut tape = Tape::with_pool(&net.params, std::mem::take(&mut s.pool));
    let out = net.forward(&mut tape, batch);
    let loss = tape.sse_over(out.value, targets.to_vec(), total as f32);
    tape.backward(loss, &mut s.grads);
    let value = tape.value(loss).data[0];
    s.pool = tape.into_pool();
    value
}

/// Receives the next message, spinning briefly before parking: a batch part takes well under
/// a millisecond, and waking a parked thread costs tens of microseconds on a VM. `None`
/// once the sender is gone.
fn recv_spinning<T>(rx: &mpsc::Receiver<T>) -> Option<T> {
    for _ in 0..SPIN_TRIES {
        match rx.try_recv() {
            Ok(v) => return Some(v),
            Err(mpsc::TryRecvError::Disconnected) => return None,
            Err(mpsc::TryRecvError::Empty) => std::hint::spin_loop(),
        }
    }
    rx.recv().ok()
}

/// Polls before [`recv_spinning`] parks (about 0.46 ms of spinning, measured on the
/// project's machine; a batch part takes ~0.6 ms).
const SPIN_TRIES: usize = 20_000;

impl Learner {
    /// A learner with a fresh optimiser at `lr`.
    pub fn new(
        net: ValueNetwork,
        memory: ReplayMemory,
        lr: f64,
        momentum: f64,
        batch_parts: usize,
        seed: u64,
    ) -> Self {
        let target = net.clone();
        let sgd = Sgd::new(&net.params, lr as f32, momentum as f32);
        let parts = (0..batch_parts)
            .map(|_| PartScratch {
                grads: net.params.zeros_like(),
                pool: TapePool::default(),
            })
            .collect();
        Self {
            net,
            target,
            sgd,
            memory,
            rng: SplitMix64::new(seed),
            batch_parts,
            parts,
        }
    }

    /// Replaces the optimiser with a fresh one at `lr` (CrowdNav's `set_learning_rate`).
    pub fn reset_optimizer(&mut self, lr: f64) {
        self.sgd = Sgd::new(&self.net.params, lr as f32, self.sgd.momentum);
    }

    /// Copies the network into the target network.
    pub fn update_target(&mut self) {
        self.target.params.copy_from(&self.net.params);
    }

    /// One SGD step on the samples `indices` of the memory; returns the batch MSE.
    pub fn step_on(&mut self, indices: &[usize]) -> f32 {
        self.run_steps(&[indices.to_vec()])
    }

    /// `count` batches, each a fresh draw without replacement (CrowdNav's
    /// `optimize_batch`); returns the mean loss.
    pub fn optimize_batches(&mut self, count: usize, batch_size: usize) -> f32 {
        if self.memory.is_empty() || count == 0 {
            return 0.0;
        }
        // Sampling does not depend on the weights, so drawing every batch first is the same
        // draw sequence as drawing each before its step.
        let batches: Vec<Vec<usize>> = (0..count)
            .map(|_| self.memory.sample_indices(batch_size, &mut self.rng))
            .collect();
        self.run_steps(&batches) / count as f32
    }

    /// One epoch over the whole memory in shuffled batches (CrowdNav's `optimize_epoch`);
    /// returns the mean loss.
    pub fn optimize_epoch(&mut self, batch_size: usize) -> f32 {
        let batches = self.memory.epoch_batches(batch_size, &mut self.rng);
        if batches.is_empty() {
            return 0.0;
        }
        self.run_steps(&batches) / batches.len() as f32
    }

    /// Runs one SGD step per batch of memory indices, in order; returns the summed loss. Parts 1.. of every batch go to workers that live for the
    /// whole call (one thread spawn per call, not per batch); the network is behind a
    /// read-write lock that the workers read while computing and this thread writes for
    /// the SGD step, after every part has reported.
    fn run_steps(&mut self, batches: &[Vec<usize>]) -> f32 {
        let Self {
            net,
            sgd,
            memory,
            parts,
            batch_parts,
            ..
        } = self;
        let memory = &*memory;
        let (head, rest) = parts.split_at_mut(1);
        let head = &mut head[0];
        if *batch_parts == 1 {
            let mut total = 0.0;
            for idx in batches {
                if idx.is_empty() {
                    continue;
                }
                let (batch, targets) = memory.batch(idx);
                total += part_grads(net, &batch, &targets, idx.len(), head);
                sgd.step(&mut net.params, &head.grads);
            }
            return total;
        }
        let shared = RwLock::new(&mut *net);
        std::thread::scope(|scope| {
            let shared = &shared;
            let workers: Vec<Worker> = rest
                .iter_mut()
                .map(|slot| {
                    let (job_tx, job_rx) = mpsc::channel::<Job>();
                    let (done_tx, done_rx) = mpsc::channel::<(f32, PartScratch)>();
                    scope.spawn(move || {
                        while let Some(mut job) = recv_spinning(&job_rx) {
                            let (batch, targets) = memory.batch(&job.indices);
                            let net = shared.read().unwrap_or_else(|e| e.into_inner());
                            let loss =
                                part_grads(&net, &batch, &targets, job.total, &mut job.scratch);
                            drop(net);
                            if done_tx.send((loss, job.scratch)).is_err() {
                                break;
                            }
                        }
                    });
                    Worker {
                        jobs: job_tx,
                        done: done_rx,
                        scratch: Some(std::mem::replace(slot, PartScratch::empty())),
                    }
                })
                .collect();
            let mut workers = workers;
            let mut total = 0.0;
            for idx in batches {
                if idx.is_empty() {
                    continue;
                }
                let n = idx.len();
                let chunk = n.div_ceil(*batch_parts);
                let mut chunks = idx.chunks(chunk);
                let own = chunks.next().unwrap_or_default();
                let mut busy = Vec::with_capacity(workers.len());
                for (w, c) in workers.iter_mut().zip(chunks) {
                    let scratch = w
                        .scratch
                        .take()
                        .expect("worker scratch is home between batches");
                    w.jobs
                        .send(Job {
                            indices: c.to_vec(),
                            total: n,
                            scratch,
                        })
                        .expect("gradient worker stopped");
                    busy.push(w);
                }
                let (batch, targets) = memory.batch(own);
                let net_ref = shared.read().unwrap_or_else(|e| e.into_inner());
                let mut loss = part_grads(&net_ref, &batch, &targets, n, head);
                drop(net_ref);
                for w in busy {
                    let (l, scratch) = recv_spinning(&w.done).expect("gradient worker panicked");
                    loss += l;
                    for (a, b) in head.grads.values.iter_mut().zip(&scratch.grads.values) {
                        a.add_assign(b);
                    }
                    w.scratch = Some(scratch);
                }
                let mut net_mut = shared.write().unwrap_or_else(|e| e.into_inner());
                sgd.step(&mut net_mut.params, &head.grads);
                drop(net_mut);
                total += loss;
            }
            for (w, slot) in workers.into_iter().zip(rest.iter_mut()) {
                if let Some(s) = w.scratch {
                    *slot = s;
                }
            }
            total
        })
    }

    /// Stores an imitation episode: each state with its discounted return,
    /// `sum_t gamma_bar^(t - i) r_t` (gamma_bar = gamma^(dt * v_pref)).
    pub fn store_imitation(&mut self, steps: &[StepRecord], gamma_bar: f64) {
        let mut future = 0.0;
        let mut values = vec![0.0; steps.len()];
        for (i, s) in steps.iter().enumerate().rev() {
            future = s.reward + gamma_bar * future;
            values[i] = future;
        }
        for (s, v) in steps.iter().zip(values) {
            self.memory.push(Sample {
                rows: s.rows.clone(),
                humans: s.humans,
                value: v as f32,
            });
        }
    }

    /// Stores an RL episode with TD targets `r_i + gamma_bar * V_target(s_{i+1})` and `r`
    /// for the last state (CrowdNav computes them once, when the episode is stored).
    pub fn store_td(&mut self, steps: &[StepRecord], gamma_bar: f64) {
        self.store_td_from(steps, None, gamma_bar);
    }

    /// Stores an episode cut by the time limit (not ended): every target bootstraps,
    /// `r_i + gamma_bar * V_target(s_{i+1})`, the last one from `final_rows`, the state
    /// the limit cut at (its human count is the rows' count).
    pub fn store_truncated(&mut self, steps: &[StepRecord], final_rows: &[f32], gamma_bar: f64) {
        self.store_td_from(steps, Some(final_rows), gamma_bar);
    }

    /// The targets of [`Learner::store_td`]; with `cut`, the last step bootstraps from it.
    fn store_td_from(&mut self, steps: &[StepRecord], cut: Option<&[f32]>, gamma_bar: f64) {
        if steps.is_empty() {
            return;
        }
        let width = self.memory.width();
        let mut data: Vec<f32> = steps[1..]
            .iter()
            .flat_map(|s| s.rows.iter().copied())
            .collect();
        let mut sizes: Vec<usize> = steps[1..].iter().map(|s| s.humans).collect();
        if let Some(rows) = cut {
            data.extend_from_slice(rows);
            sizes.push(rows.len() / width);
        }
        let next: Vec<f32> = if sizes.is_empty() {
            Vec::new()
        } else {
            self.target.values(&StateBatch::new(data, width, &sizes)).0
        };
        for (i, s) in steps.iter().enumerate() {
            let value = match next.get(i) {
                Some(&v) => s.reward + gamma_bar * v as f64,
                None => s.reward,
            };
            self.memory.push(Sample {
                rows: s.rows.clone(),
                humans: s.humans,
                value: value as f32,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::NetKind;
    use socnav_sim::Kinematics;

    fn learner(parts: usize) -> Learner {
        let net = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 3);
        let width = net.encoding().row_width();
        let mut memory = ReplayMemory::new(64, width);
        let mut rng = SplitMix64::new(9);
        for i in 0..64 {
            let humans = 1 + i % 4;
            memory.push(Sample {
                rows: (0..humans * width).map(|_| rng.next_f64() as f32).collect(),
                humans,
                value: rng.next_f64() as f32,
            });
        }
        Learner::new(net, memory, 0.01, 0.9, parts, 5)
    }

    #[test]
    fn a_truncated_episode_bootstraps_its_last_step_where_an_ended_one_takes_the_reward() {
        let net = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 3);
        let width = net.encoding().row_width();
        let mut rng = SplitMix64::new(4);
        let mut rows =
            |n: usize| -> Vec<f32> { (0..n * width).map(|_| rng.next_f64() as f32).collect() };
        let steps: Vec<StepRecord> = [(2, -0.02), (2, -0.03)]
            .iter()
            .map(|&(humans, reward)| StepRecord {
                rows: rows(humans),
                humans,
                reward,
            })
            .collect();
        let cut = rows(2);
        let new = || Learner::new(net.clone(), ReplayMemory::new(8, width), 0.01, 0.9, 1, 5);
        let (mut ended, mut truncated) = (new(), new());
        ended.store_td(&steps, 0.97);
        truncated.store_truncated(&steps, &cut, 0.97);
        let v = |r: &[f32], h: usize| {
            ended
                .target
                .values(&StateBatch::new(r.to_vec(), width, &[h]))
                .0[0] as f64
        };
        let (e, t) = (ended.memory.items(), truncated.memory.items());
        assert_eq!((e.len(), t.len()), (2, 2));
        // The first step bootstraps in both; the last one only when the time limit cut it.
        // (Values batched differently differ in the last float bits.)
        let close = |a: f32, b: f64| (a as f64 - b).abs() < 1e-6;
        let first = -0.02 + 0.97 * v(&steps[1].rows, 2);
        assert!(close(e[0].value, first) && close(t[0].value, first));
        assert_eq!(e[1].value, -0.03);
        let last = -0.03 + 0.97 * v(&cut, 2);
        assert!(
            close(t[1].value, last) && (last + 0.03).abs() > 1e-4,
            "{last}"
        );
    }

    #[test]
    fn worker_threads_give_the_weights_of_the_same_parts_computed_in_sequence() {
        let mut threaded = learner(3);
        let mut reference = learner(3);
        let loss = threaded.optimize_batches(4, 20);
        // The reference: the same draws, each batch's three parts computed here, summed in
        // part order.
        let mut ref_loss = 0.0;
        let mut scratch: Vec<PartScratch> = (0..3)
            .map(|_| PartScratch {
                grads: reference.net.params.zeros_like(),
                pool: TapePool::default(),
            })
            .collect();
        for _ in 0..4 {
            let idx = reference.memory.sample_indices(20, &mut reference.rng);
            let chunk = idx.len().div_ceil(3);
            for (c, s) in idx.chunks(chunk).zip(scratch.iter_mut()) {
                let (b, t) = reference.memory.batch(c);
                ref_loss += part_grads(&reference.net, &b, &t, idx.len(), s);
            }
            let (head, tail) = scratch.split_at_mut(1);
            for p in tail.iter() {
                for (a, b) in head[0].grads.values.iter_mut().zip(&p.grads.values) {
                    a.add_assign(b);
                }
            }
            reference
                .sgd
                .step(&mut reference.net.params, &head[0].grads);
        }
        assert_eq!(loss, ref_loss / 4.0);
        for (a, b) in threaded
            .net
            .params
            .values()
            .iter()
            .zip(reference.net.params.values())
        {
            assert_eq!(a.data, b.data);
        }
    }
}
