//! Named parameter tensors (PyTorch `state_dict` names and shapes), their gradients, and
//! seeded PyTorch-style initialisation.

use crate::matrix::Matrix;

/// Index of a parameter in its [`ParamSet`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ParamId(pub usize);

/// A set of named parameters. A weight is stored `[out, in]` (as `torch.nn.Linear`), a
/// bias as one row and saved with the 1-D shape `[out]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParamSet {
    names: Vec<String>,
    values: Vec<Matrix>,
    vector: Vec<bool>,
}

impl ParamSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a zero parameter; `vector` marks a 1-D tensor (bias) of `cols` values.
    pub fn add(&mut self, name: &str, rows: usize, cols: usize, vector: bool) -> ParamId {
        debug_assert!(!vector || rows == 1);
        self.names.push(name.to_string());
        self.values.push(Matrix::zeros(rows, cols));
        self.vector.push(vector);
        ParamId(self.values.len() - 1)
    }

    /// Number of tensors.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Total number of scalars.
    pub fn num_scalars(&self) -> usize {
        self.values.iter().map(Matrix::len).sum()
    }

    /// A tensor.
    pub fn get(&self, id: ParamId) -> &Matrix {
        &self.values[id.0]
    }

    /// A tensor, mutably.
    pub fn get_mut(&mut self, id: ParamId) -> &mut Matrix {
        &mut self.values[id.0]
    }

    /// Name of a tensor.
    pub fn name(&self, id: ParamId) -> &str {
        &self.names[id.0]
    }

    /// The PyTorch shape of a tensor (`[out]` for a bias, `[rows, cols]` otherwise).
    pub fn shape(&self, id: ParamId) -> Vec<usize> {
        let m = &self.values[id.0];
        if self.vector[id.0] {
            vec![m.cols]
        } else {
            vec![m.rows, m.cols]
        }
    }

    /// All ids in insertion order.
    pub fn ids(&self) -> impl Iterator<Item = ParamId> + use<> {
        (0..self.values.len()).map(ParamId)
    }

    /// Looks a tensor up by name.
    pub fn find(&self, name: &str) -> Option<ParamId> {
        self.names.iter().position(|n| n == name).map(ParamId)
    }

    /// Zero gradients shaped like these parameters.
    pub fn zeros_like(&self) -> Grads {
        Grads {
            values: self
                .values
                .iter()
                .map(|m| Matrix::zeros(m.rows, m.cols))
                .collect(),
        }
    }

    /// Copies all values from a set with the same layout (e.g. into a target network).
    pub fn copy_from(&mut self, other: &ParamSet) {
        debug_assert_eq!(self.names, other.names);
        for (a, b) in self.values.iter_mut().zip(&other.values) {
            a.data.copy_from_slice(&b.data);
        }
    }

    /// Fills a tensor with U(-bound, bound) draws from `rng`.
    pub fn init_uniform(&mut self, id: ParamId, bound: f32, rng: &mut SplitMix64) {
        for v in &mut self.values[id.0].data {
            *v = (rng.next_f64() as f32 * 2.0 - 1.0) * bound;
        }
    }

    /// Flat views of every tensor (for optimisers).
    pub fn values_mut(&mut self) -> &mut [Matrix] {
        &mut self.values
    }

    /// Flat views of every tensor.
    pub fn values(&self) -> &[Matrix] {
        &self.values
    }
}

/// Gradients of a [`ParamSet`], same layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Grads {
    /// One matrix per parameter.
    pub values: Vec<Matrix>,
}

impl Grads {
    /// Sets every gradient to zero.
    pub fn zero(&mut self) {
        for m in &mut self.values {
            m.data.iter_mut().for_each(|v| *v = 0.0);
        }
    }

    /// The gradient of one parameter.
    pub fn get(&self, id: ParamId) -> &Matrix {
        &self.values[id.0]
    }

    /// The gradient of one parameter, mutably.
    pub fn get_mut(&mut self, id: ParamId) -> &mut Matrix {
        &mut self.values[id.0]
    }
}

/// SplitMix64: a tiny, well-mixed seeded generator for weight initialisation and
/// sampling (every random draw in socnav comes from an explicit seed).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The internal state (for checkpoints).
    pub fn state(&self) -> u64 {
        self.state
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A double in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// An integer in `0..n` (n > 0), unbiased by rejection.
    pub fn below(&mut self, n: u64) -> u64 {
        debug_assert!(n > 0);
        let zone = u64::MAX - u64::MAX % n;
        loop {
            let v = self.next_u64();
            if v < zone {
                return v % n;
            }
        }
    }
}
