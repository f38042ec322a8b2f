//! NumPy-compatible random stream (legacy `RandomState`, MT19937).
//!
//! CrowdNav seeds NumPy's global legacy generator at every reset with
//! `offset[phase] + case_counter[phase]` and draws the whole scene from it. Reproducing
//! that stream bit for bit makes socnav's test case *k* the very scene CrowdNav calls test
//! case *k*, so published numbers can be compared case for case. The exploring robot
//! policy of CrowdNav also draws from this stream, so it is owned by the environment and
//! lent to policies.
//!
//! Implemented here: MT19937 with `init_genrand` (integer seeding), `random()` as
//! `genrand_res53` (53-bit doubles), `uniform(low, high)` and the legacy masked
//! bounded-integer rule used by `randint` / `choice(n)`.

const N: usize = 624;
const M: usize = 397;
const MATRIX_A: u32 = 0x9908_b0df;
const UPPER_MASK: u32 = 0x8000_0000;
const LOWER_MASK: u32 = 0x7fff_ffff;

/// A NumPy legacy `RandomState` stream (MT19937) seeded from one integer.
#[derive(Clone, Debug)]
pub struct NumpyRandom {
    state: Box<[u32; N]>,
    index: usize,
}

impl NumpyRandom {
    /// Seeds the generator as `np.random.seed(seed)` does for an integer seed below 2^32.
    pub fn new(seed: u32) -> Self {
        let mut rng = Self {
            state: Box::new([0; N]),
            index: N,
        };
        rng.reseed(seed);
        rng
    }

    /// Re-seeds in place (no allocation), as `np.random.seed(seed)`.
    pub fn reseed(&mut self, seed: u32) {
        let mt = &mut self.state;
        mt[0] = seed;
        for i in 1..N {
            let prev = mt[i - 1];
            mt[i] = 1_812_433_253u32
                .wrapping_mul(prev ^ (prev >> 30))
                .wrapping_add(i as u32);
        }
        self.index = N;
    }

    fn twist(&mut self) {
        let mt = &mut self.state;
        for i in 0..N {
            let y = (mt[i] & UPPER_MASK) | (mt[(i + 1) % N] & LOWER_MASK);
            let mut next = mt[(i + M) % N] ^ (y >> 1);
            if y & 1 != 0 {
                next ^= MATRIX_A;
            }
            mt[i] = next;
        }
        self.index = 0;
    }

    /// The next raw 32-bit output (`genrand_int32`).
    pub fn next_u32(&mut self) -> u32 {
        if self.index >= N {
            self.twist();
        }
        let mut y = self.state[self.index];
        self.index += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9d2c_5680;
        y ^= (y << 15) & 0xefc6_0000;
        y ^= y >> 18;
        y
    }

    /// `np.random.random()`: a double in [0, 1) with 53 random bits (`genrand_res53`).
    pub fn random(&mut self) -> f64 {
        let a = (self.next_u32() >> 5) as f64;
        let b = (self.next_u32() >> 6) as f64;
        (a * 67_108_864.0 + b) / 9_007_199_254_740_992.0
    }

    /// `np.random.uniform(low, high)`: `low + (high - low) * random()`.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.random()
    }

    /// `np.random.randint(0, n)` / `np.random.choice(n)` for `1 <= n <= 2^32`: the legacy
    /// masked rejection rule (draw 32 bits, mask to the next power of two, retry above
    /// `n - 1`). `n == 0` returns 0 without drawing.
    pub fn below(&mut self, n: u64) -> u64 {
        if n <= 1 {
            return 0;
        }
        let max = n - 1;
        if max > u32::MAX as u64 {
            // Legacy 64-bit path: two 32-bit draws, high word first.
            let mask = mask_for(max);
            loop {
                let hi = self.next_u32() as u64;
                let lo = self.next_u32() as u64;
                let v = ((hi << 32) | lo) & mask;
                if v <= max {
                    return v;
                }
            }
        }
        let mask = mask_for(max) as u32;
        loop {
            let v = self.next_u32() & mask;
            if v as u64 <= max {
                return v as u64;
            }
        }
    }
}

/// Smallest all-ones bit mask covering `max`.
fn mask_for(max: u64) -> u64 {
    let mut mask = max;
    mask |= mask >> 1;
    mask |= mask >> 2;
    mask |= mask >> 4;
    mask |= mask >> 8;
    mask |= mask >> 16;
    mask |= mask >> 32;
    mask
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_1000_reproduces_numpy_random_check_values() {
        let mut rng = NumpyRandom::new(1000);
        let expected = [
            0.6535895854646095,
            0.11500694312440574,
            0.9502828643490245,
            0.4821914014279982,
        ];
        for e in expected {
            assert_eq!(rng.random().to_bits(), f64::to_bits(e));
        }
    }

    #[test]
    fn reseed_restarts_the_stream() {
        let mut rng = NumpyRandom::new(5);
        let a: Vec<f64> = (0..700).map(|_| rng.random()).collect();
        rng.reseed(5);
        let b: Vec<f64> = (0..700).map(|_| rng.random()).collect();
        assert_eq!(a, b);
    }

    #[test]
    fn below_stays_in_range_and_handles_degenerate_bounds() {
        let mut rng = NumpyRandom::new(7);
        assert_eq!(rng.below(0), 0);
        assert_eq!(rng.below(1), 0);
        for _ in 0..1000 {
            assert!(rng.below(81) < 81);
        }
    }
}

#[cfg(test)]
mod numpy_reference {
    //! Values printed by NumPy 2 (`np.random.RandomState(seed)`), pinned here.
    use super::NumpyRandom;

    #[test]
    fn randint_81_matches_numpy_legacy_masked_rule() {
        let mut rng = NumpyRandom::new(1000);
        let got: Vec<u64> = (0..8).map(|_| rng.below(81)).collect();
        assert_eq!(got, [51, 71, 64, 1, 61, 0, 45, 40]);
        let mut rng = NumpyRandom::new(3);
        let got: Vec<u64> = (0..8).map(|_| rng.below(81)).collect();
        assert_eq!(got, [24, 3, 56, 72, 0, 21, 19, 74]);
    }

    #[test]
    fn uniform_and_large_seed_match_numpy() {
        let mut rng = NumpyRandom::new(42);
        assert_eq!(rng.uniform(0.5, 1.5), 0.8745401188473625);
        assert_eq!(rng.random(), 0.9507143064099162);
        let mut rng = NumpyRandom::new(u32::MAX);
        assert_eq!(rng.random(), 0.0976320289940138);
    }
}
