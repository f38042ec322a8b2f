//! The replay memory: a ring of (transformed state, value target) pairs, as CrowdNav's
//! `ReplayMemory` (capacity 100,000; the oldest entry is overwritten), plus batch sampling
//! without replacement from an explicit seeded generator.

use crate::state::StateBatch;
use socnav_nn::SplitMix64;

/// One stored state and its regression target.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Rows of the transformed joint state (`humans * width` values).
    pub rows: Vec<f32>,
    /// Number of rows (humans).
    pub humans: usize,
    /// The value target.
    pub value: f32,
}

/// A ring buffer of samples.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayMemory {
    capacity: usize,
    width: usize,
    items: Vec<Sample>,
    position: usize,
    /// Persistent index permutation for sampling without replacement.
    perm: Vec<u32>,
}

impl ReplayMemory {
    /// An empty memory for rows of `width` values.
    pub fn new(capacity: usize, width: usize) -> Self {
        Self {
            capacity,
            width,
            items: Vec::new(),
            position: 0,
            perm: Vec::new(),
        }
    }

    /// Capacity.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Row width.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Stored samples.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Next write position of the ring.
    pub fn position(&self) -> usize {
        self.position
    }

    /// All samples in storage order.
    pub fn items(&self) -> &[Sample] {
        &self.items
    }

    /// The sampling permutation (for checkpoints).
    pub fn permutation(&self) -> &[u32] {
        &self.perm
    }

    /// Rebuilds a memory from checkpointed parts.
    pub fn restore(
        capacity: usize,
        width: usize,
        items: Vec<Sample>,
        position: usize,
        perm: Vec<u32>,
    ) -> Self {
        Self {
            capacity,
            width,
            items,
            position,
            perm,
        }
    }

    /// Adds a sample (overwrites the oldest when full).
    pub fn push(&mut self, sample: Sample) {
        debug_assert_eq!(sample.rows.len(), sample.humans * self.width);
        if self.items.len() < self.capacity {
            self.items.push(sample);
            self.perm.push((self.items.len() - 1) as u32);
        } else {
            self.items[self.position] = sample;
        }
        self.position = (self.position + 1) % self.capacity;
    }

    /// `n` distinct indices, uniformly (a partial Fisher–Yates shuffle of the persistent
    /// permutation).
    pub fn sample_indices(&mut self, n: usize, rng: &mut SplitMix64) -> Vec<usize> {
        let len = self.perm.len();
        let n = n.min(len);
        for i in 0..n {
            let j = i + rng.below((len - i) as u64) as usize;
            self.perm.swap(i, j);
        }
        self.perm[..n].iter().map(|&i| i as usize).collect()
    }

    /// A full shuffle, then consecutive batches covering every sample once (an epoch, as a
    /// shuffled `DataLoader`; the last batch may be smaller).
    pub fn epoch_batches(&mut self, batch: usize, rng: &mut SplitMix64) -> Vec<Vec<usize>> {
        let len = self.perm.len();
        let all = self.sample_indices(len, rng);
        all.chunks(batch.max(1)).map(|c| c.to_vec()).collect()
    }

    /// The batch of the given samples and their targets.
    pub fn batch(&self, indices: &[usize]) -> (StateBatch, Vec<f32>) {
        let mut data = Vec::with_capacity(indices.iter().map(|&i| self.items[i].rows.len()).sum());
        let mut sizes = Vec::with_capacity(indices.len());
        let mut targets = Vec::with_capacity(indices.len());
        for &i in indices {
            let s = &self.items[i];
            data.extend_from_slice(&s.rows);
            sizes.push(s.humans);
            targets.push(s.value);
        }
        (StateBatch::new(data, self.width, &sizes), targets)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(v: f32) -> Sample {
        Sample {
            rows: vec![v; 2],
            humans: 1,
            value: v,
        }
    }

    #[test]
    fn ring_overwrites_the_oldest_sample() {
        let mut m = ReplayMemory::new(3, 2);
        for v in 0..5 {
            m.push(sample(v as f32));
        }
        let values: Vec<f32> = m.items().iter().map(|s| s.value).collect();
        assert_eq!(values, vec![3.0, 4.0, 2.0]);
        assert_eq!(m.position(), 2);
    }

    #[test]
    fn sampled_indices_are_distinct_and_in_range() {
        let mut m = ReplayMemory::new(1000, 2);
        for v in 0..500 {
            m.push(sample(v as f32));
        }
        let mut rng = SplitMix64::new(1);
        let mut idx = m.sample_indices(100, &mut rng);
        idx.sort_unstable();
        idx.dedup();
        assert_eq!(idx.len(), 100);
        assert!(idx.iter().all(|&i| i < 500));
        let epoch = m.epoch_batches(64, &mut rng);
        assert_eq!(epoch.iter().map(Vec::len).sum::<usize>(), 500);
        assert_eq!(epoch.last().map(Vec::len), Some(500 % 64));
    }
}
