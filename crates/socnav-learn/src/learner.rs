//! The learner: a value network, its target copy, the optimiser and the replay memory, and
//! the two updates CrowdNav makes — a batch of MSE regression on value targets, and the
//! memory targets of a finished episode (discounted returns for imitation, one-step TD
//! targets from the target network for RL).
//!
//! A batch's gradient is computed in `batch_parts` equal parts on their own threads and
//! summed in a fixed order, so the weights depend on `batch_parts`, never on the number of
//! cores or on thread scheduling. (They can differ between CPU families: the sgemm kernel
//! is picked at run time, and FMA and non-FMA kernels round differently.)

use crate::memory::{ReplayMemory, Sample};
use crate::network::ValueNetwork;
use crate::state::StateBatch;
use socnav_nn::{Grads, Sgd, SplitMix64, Tape, TapePool};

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
        let n = indices.len();
        if n == 0 {
            return 0.0;
        }
        let parts = self.batch_parts.min(n);
        let chunk = n.div_ceil(parts);
        let batches: Vec<(StateBatch, Vec<f32>)> = indices
            .chunks(chunk)
            .map(|c| self.memory.batch(c))
            .collect();
        let net = &self.net;
        let (first, rest) = self.parts.split_at_mut(1);
        let losses: Vec<f32> = std::thread::scope(|scope| {
            let handles: Vec<_> = batches[1..]
                .iter()
                .zip(rest.iter_mut())
                .map(|((b, t), g)| scope.spawn(move || part_grads(net, b, t, n, g)))
                .collect();
            let mut losses = vec![part_grads(
                net,
                &batches[0].0,
                &batches[0].1,
                n,
                &mut first[0],
            )];
            losses.extend(
                handles
                    .into_iter()
                    .map(|h| h.join().expect("gradient worker panicked")),
            );
            losses
        });
        let (head, tail) = self.parts.split_at_mut(1);
        for p in tail.iter().take(batches.len() - 1) {
            for (a, b) in head[0].grads.values.iter_mut().zip(&p.grads.values) {
                a.add_assign(b);
            }
        }
        self.sgd.step(&mut self.net.params, &head[0].grads);
        losses.iter().sum()
    }

    /// `count` batches, each a fresh draw without replacement (CrowdNav's
    /// `optimize_batch`); returns the mean loss.
    pub fn optimize_batches(&mut self, count: usize, batch_size: usize) -> f32 {
        if self.memory.is_empty() || count == 0 {
            return 0.0;
        }
        let mut total = 0.0;
        for _ in 0..count {
            let idx = self.memory.sample_indices(batch_size, &mut self.rng);
            total += self.step_on(&idx);
        }
        total / count as f32
    }

    /// One epoch over the whole memory in shuffled batches (CrowdNav's `optimize_epoch`);
    /// returns the mean loss.
    pub fn optimize_epoch(&mut self, batch_size: usize) -> f32 {
        let batches = self.memory.epoch_batches(batch_size, &mut self.rng);
        if batches.is_empty() {
            return 0.0;
        }
        let mut total = 0.0;
        for b in &batches {
            total += self.step_on(b);
        }
        total / batches.len() as f32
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
        if steps.is_empty() {
            return;
        }
        let width = self.memory.width();
        let next: Vec<f32> = if steps.len() > 1 {
            let data: Vec<f32> = steps[1..]
                .iter()
                .flat_map(|s| s.rows.iter().copied())
                .collect();
            let sizes: Vec<usize> = steps[1..].iter().map(|s| s.humans).collect();
            self.target.values(&StateBatch::new(data, width, &sizes)).0
        } else {
            Vec::new()
        };
        for (i, s) in steps.iter().enumerate() {
            let value = if i + 1 == steps.len() {
                s.reward
            } else {
                s.reward + gamma_bar * next[i] as f64
            };
            self.memory.push(Sample {
                rows: s.rows.clone(),
                humans: s.humans,
                value: value as f32,
            });
        }
    }
}
