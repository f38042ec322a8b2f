//! Interval estimates: Wilson score intervals for rates, normal-approximation intervals for
//! means, and a seeded cluster bootstrap (over episodes) for ratios of step counts.

use socnav_sim::NumpyRandom;

/// z for a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// 95 % Wilson score interval of `k` successes in `n` trials (`[0, 1]` when n = 0).
pub fn wilson(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (all, none) = (k == n, k == 0);
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    // The bounds at k = 0 and k = n are exactly 0 and 1 (rounding would leave ~1e-19).
    let lo = if none { 0.0 } else { (centre - half).max(0.0) };
    let hi = if all { 1.0 } else { (centre + half).min(1.0) };
    [lo, hi]
}

/// Mean and 95 % normal-approximation interval (`None` for an empty sample; a single value
/// has a zero-width interval).
pub fn mean_ci(values: &[f64]) -> Option<(f64, [f64; 2])> {
    if values.is_empty() {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return Some((mean, [mean, mean]));
    }
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
    let half = Z95 * (var / n).sqrt();
    Some((mean, [mean - half, mean + half]))
}

/// Ratio `sum(num) / sum(den)` with a 95 % percentile interval from a cluster bootstrap
/// over the clusters (episodes), 1000 resamples from a fixed seed. `None` when the total
/// denominator is 0.
pub fn ratio_bootstrap(num: &[f64], den: &[f64]) -> Option<(f64, [f64; 2])> {
    let total_den: f64 = den.iter().sum();
    if total_den == 0.0 || num.len() != den.len() {
        return None;
    }
    let point = num.iter().sum::<f64>() / total_den;
    let n = num.len() as u64;
    let mut rng = NumpyRandom::new(20_240_531);
    let mut samples = Vec::with_capacity(1000);
    for _ in 0..1000 {
        let (mut a, mut b) = (0.0, 0.0);
        for _ in 0..n {
            let i = rng.below(n) as usize;
            a += num[i];
            b += den[i];
        }
        if b > 0.0 {
            samples.push(a / b);
        }
    }
    if samples.is_empty() {
        return Some((point, [point, point]));
    }
    samples.sort_by(f64::total_cmp);
    let at = |q: f64| samples[((samples.len() - 1) as f64 * q).round() as usize];
    Some((point, [at(0.025), at(0.975)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_known_values() {
        let [lo, hi] = wilson(50, 100);
        assert!((lo - 0.4038).abs() < 1e-4 && (hi - 0.5962).abs() < 1e-4);
        let [lo, hi] = wilson(0, 500);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.00762).abs() < 1e-4);
        assert_eq!(wilson(0, 0), [0.0, 1.0]);
    }

    #[test]
    fn mean_ci_of_constant_sample_is_a_point() {
        let (m, [lo, hi]) = mean_ci(&[2.0, 2.0, 2.0]).unwrap();
        assert_eq!((m, lo, hi), (2.0, 2.0, 2.0));
        assert!(mean_ci(&[]).is_none());
    }

    #[test]
    fn ratio_bootstrap_brackets_the_point_estimate() {
        let num = [1.0, 0.0, 3.0, 2.0, 0.0, 1.0];
        let den = [10.0, 10.0, 12.0, 9.0, 11.0, 10.0];
        let (p, [lo, hi]) = ratio_bootstrap(&num, &den).unwrap();
        assert!(lo <= p && p <= hi);
        assert!(ratio_bootstrap(&[0.0], &[0.0]).is_none());
    }
}
