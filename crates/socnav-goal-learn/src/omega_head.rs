//! How the supervised network outputs omega: as a regression (one output, squared error)
//! or as a classification over `bins` evenly spaced values of omega (soft one-hot labels,
//! cross-entropy, decoded as the probability-weighted mean of the winning bin and its
//! neighbours).
//!
//! Why bins: the expert passes an obstacle on the left or on the right depending on its
//! plan, which the observation does not show; a squared-error regressor averages the two
//! and drives straight into the obstacle (measured on the cluttered map: 20 % success with
//! regression). A classifier picks one side. v stays a regression in both modes.
//!
//! `socnav-nn`'s tape has no log-softmax, so the cross-entropy gradient (softmax - label)
//! is injected through its squared-error loss: with target `pred - (softmax - label) / 2`
//! the gradient of `sum (pred - target)^2 / B` is exactly `(softmax - label) / B`.

/// The omega output of the supervised network.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OmegaHead {
    /// Number of omega classes; 0 means plain regression.
    pub bins: usize,
}

impl OmegaHead {
    /// Network outputs: v, then one omega value or `bins` logits.
    pub fn outputs(&self) -> usize {
        1 + if self.bins == 0 { 1 } else { self.bins }
    }

    fn centre(&self, k: usize) -> f32 {
        -1.0 + 2.0 * k as f32 / (self.bins - 1) as f32
    }

    fn softmax(logits: &[f32]) -> Vec<f32> {
        let m = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let e: Vec<f32> = logits.iter().map(|l| (l - m).exp()).collect();
        let s: f32 = e.iter().sum();
        e.into_iter().map(|x| x / s).collect()
    }

    /// (v, omega) in normalised units (v / v_max, omega / omega_max) from one output row.
    pub fn decode(&self, row: &[f32]) -> (f32, f32) {
        if self.bins == 0 {
            return (row[0], row[1]);
        }
        let p = Self::softmax(&row[1..]);
        let mut best = 0;
        for (k, v) in p.iter().enumerate() {
            if *v > p[best] {
                best = k;
            }
        }
        let lo = best.saturating_sub(2);
        let hi = (best + 2).min(self.bins - 1);
        let w: f32 = p[lo..=hi].iter().sum();
        let omega = (lo..=hi).map(|k| p[k] * self.centre(k)).sum::<f32>() / w;
        (row[0], omega)
    }

    /// Appends the squared-error targets for one row whose gradient is that of
    /// `(v_pred - v)^2 + CE(omega)` (or `+ (omega_pred - omega)^2` for regression).
    pub fn targets(&self, row: &[f32], v: f32, omega: f32, out: &mut Vec<f32>) {
        out.push(v);
        if self.bins == 0 {
            out.push(omega);
            return;
        }
        let sigma = 2.0 / (self.bins - 1) as f32;
        let label: Vec<f32> = (0..self.bins)
            .map(|k| (-(omega - self.centre(k)).powi(2) / (2.0 * sigma * sigma)).exp())
            .collect();
        let z: f32 = label.iter().sum();
        let p = Self::softmax(&row[1..]);
        for k in 0..self.bins {
            out.push(row[1 + k] - 0.5 * (p[k] - label[k] / z));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confident_logits_decode_to_their_bin_centre() {
        let h = OmegaHead { bins: 5 };
        let mut row = vec![0.3, -10.0, -10.0, -10.0, 10.0, -10.0];
        assert_eq!(h.outputs(), 6);
        let (v, w) = h.decode(&row);
        assert!((v - 0.3).abs() < 1e-6 && (w - 0.5).abs() < 1e-3, "{w}");
        row[1] = 10.0;
        row[4] = -10.0;
        assert!((h.decode(&row).1 + 1.0).abs() < 1e-3);
    }

    #[test]
    fn bimodal_probabilities_pick_one_side_instead_of_the_mean() {
        let h = OmegaHead { bins: 9 };
        let row = vec![0.5, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.1];
        assert!(h.decode(&row).1 > 0.5);
    }

    #[test]
    fn injected_targets_give_cross_entropy_gradient() {
        let h = OmegaHead { bins: 3 };
        let row = vec![0.0, 0.0, 0.0, 0.0];
        let mut t = Vec::new();
        h.targets(&row, 1.0, 1.0, &mut t);
        // d/dpred of (pred - target)^2 = 2 (pred - target) = softmax - label.
        let grad: Vec<f32> = row[1..]
            .iter()
            .zip(&t[1..])
            .map(|(p, t)| 2.0 * (p - t))
            .collect();
        assert!(grad[2] < 0.0 && grad[0] > 0.0, "{grad:?}");
        assert!(grad.iter().sum::<f32>().abs() < 1e-6);
    }
}
