//! How the supervised network outputs a command: v and omega each either as a regression
//! (one output, squared error) or as a classification over evenly spaced values (soft
//! one-hot labels, cross-entropy, decoded as the probability-weighted mean of the winning
//! bin and its two neighbours on each side).
//!
//! Why bins: the expert passes an obstacle on the left or on the right depending on its
//! plan, which the observation does not show; a squared-error regressor averages the two
//! and drives straight into the obstacle (measured on the cluttered map: 20 % success with
//! regression). A classifier picks one side. v can be classified for the same reason
//! (the expert either waits for a moving obstacle or goes at full speed; the mean of the
//! two is neither); omega bins span [-1, 1] and v bins [0, 1] of the drive's limits. A
//! classified v can also be decoded risk-aversely, as a low quantile of its distribution
//! (`v_quantile`): where the regressor cannot tell whether the expert would wait or go,
//! it waits.
//!
//! Classified separately, v and omega can come from different modes — "wait, looking
//! ahead" and "go, turning hard" make "go straight at speed". `joint` classifies the pair
//! instead, over the `v_bins x omega_bins` grid (2-D soft labels, one softmax), and decodes
//! around the most likely cell, so the command is one the expert could have given.
//!
//! `socnav-nn`'s tape has no log-softmax, so the cross-entropy gradient (softmax - label)
//! is injected through its squared-error loss: with target `pred - (softmax - label) / 2`
//! the gradient of `sum (pred - target)^2 / B` is exactly `(softmax - label) / B`.

/// One output channel (v or omega) of the network.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Channel {
    /// Classes; 0 means regression.
    bins: usize,
    /// Value of the first class centre (normalised units).
    lo: f32,
    /// Value of the last class centre.
    hi: f32,
}

impl Channel {
    fn outputs(&self) -> usize {
        if self.bins == 0 { 1 } else { self.bins }
    }

    fn centre(&self, k: usize) -> f32 {
        self.lo + (self.hi - self.lo) * k as f32 / (self.bins - 1) as f32
    }

    fn softmax(logits: &[f32]) -> Vec<f32> {
        let m = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let e: Vec<f32> = logits.iter().map(|l| (l - m).exp()).collect();
        let s: f32 = e.iter().sum();
        e.into_iter().map(|x| x / s).collect()
    }

    /// The q-quantile of the class distribution (the centre of the first class whose
    /// cumulative probability reaches q).
    fn quantile(&self, row: &[f32], q: f32) -> f32 {
        let p = Self::softmax(row);
        let mut cum = 0.0;
        for (k, pk) in p.iter().enumerate() {
            cum += pk;
            if cum >= q {
                return self.centre(k);
            }
        }
        self.hi
    }

    fn decode(&self, row: &[f32]) -> f32 {
        if self.bins == 0 {
            return row[0];
        }
        let p = Self::softmax(row);
        let mut best = 0;
        for (k, v) in p.iter().enumerate() {
            if *v > p[best] {
                best = k;
            }
        }
        // A window centred on the most likely class, narrowed at the ends of the range so
        // it stays symmetric: a one-sided window would pull a "stop" (class 0) up to a
        // creep of a few cm/s, and a robot waiting beside a box creeps into it.
        let r = 2.min(best).min(self.bins - 1 - best);
        let (lo, hi) = (best - r, best + r);
        let w: f32 = p[lo..=hi].iter().sum();
        (lo..=hi).map(|k| p[k] * self.centre(k)).sum::<f32>() / w
    }

    /// The soft one-hot label of `value`: a Gaussian of one class width over the class
    /// centres, summing to 1.
    fn label(&self, value: f32) -> Vec<f32> {
        let sigma = (self.hi - self.lo) / (self.bins - 1) as f32;
        let label: Vec<f32> = (0..self.bins)
            .map(|k| (-(value - self.centre(k)).powi(2) / (2.0 * sigma * sigma)).exp())
            .collect();
        let z: f32 = label.iter().sum();
        label.into_iter().map(|l| l / z).collect()
    }

    fn targets(&self, row: &[f32], value: f32, out: &mut Vec<f32>) {
        if self.bins == 0 {
            out.push(value);
            return;
        }
        let label = self.label(value);
        let p = Self::softmax(row);
        for k in 0..self.bins {
            out.push(row[k] - 0.5 * (p[k] - label[k]));
        }
    }
}

/// The command output of the supervised network: v's outputs, then omega's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandHead {
    /// Classes of v over [0, v_max]; 0 means plain regression of v.
    pub v_bins: usize,
    /// With classified v: 0 decodes v like omega (around the most likely class), q in
    /// (0, 1) as the q-quantile of its distribution (risk-averse: slower when unsure).
    pub v_quantile: f32,
    /// Classes of omega over [-omega_max, omega_max]; 0 means plain regression.
    pub omega_bins: usize,
    /// Classify (v, omega) jointly over the `v_bins x omega_bins` grid (both > 0,
    /// `v_quantile` 0): one logit per cell, v-major.
    pub joint: bool,
}

impl CommandHead {
    fn v(&self) -> Channel {
        Channel {
            bins: self.v_bins,
            lo: 0.0,
            hi: 1.0,
        }
    }

    fn omega(&self) -> Channel {
        Channel {
            bins: self.omega_bins,
            lo: -1.0,
            hi: 1.0,
        }
    }

    /// Network outputs: v's (one value or `v_bins` logits), then omega's; with `joint`
    /// one logit per (v, omega) cell.
    pub fn outputs(&self) -> usize {
        if self.joint {
            return self.v_bins * self.omega_bins;
        }
        self.v().outputs() + self.omega().outputs()
    }

    /// (v, omega) in normalised units (v / v_max, omega / omega_max) from one output row.
    pub fn decode(&self, row: &[f32]) -> (f32, f32) {
        if self.joint {
            return self.decode_joint(row);
        }
        let nv = self.v().outputs();
        let v = if self.v_bins > 0 && self.v_quantile > 0.0 {
            self.v().quantile(&row[..nv], self.v_quantile)
        } else {
            self.v().decode(&row[..nv])
        };
        (v, self.omega().decode(&row[nv..]))
    }

    /// Appends the squared-error targets for one row whose gradient is that of the
    /// squared error (regressed channels) plus the cross-entropy (classified channels).
    pub fn targets(&self, row: &[f32], v: f32, omega: f32, out: &mut Vec<f32>) {
        if self.joint {
            let (cv, cw) = (self.v(), self.omega());
            let (lv, lw) = (cv.label(v), cw.label(omega));
            let p = Channel::softmax(row);
            for (i, a) in lv.iter().enumerate() {
                for (j, b) in lw.iter().enumerate() {
                    let k = i * self.omega_bins + j;
                    out.push(row[k] - 0.5 * (p[k] - a * b));
                }
            }
            return;
        }
        let nv = self.v().outputs();
        self.v().targets(&row[..nv], v, out);
        self.omega().targets(&row[nv..], omega, out);
    }

    /// The most likely cell, refined by the probability-weighted mean of the cells within
    /// one v class and two omega classes of it (narrowed at the ends, as in
    /// [`Channel::decode`], so the window stays symmetric).
    fn decode_joint(&self, row: &[f32]) -> (f32, f32) {
        let (cv, cw) = (self.v(), self.omega());
        let p = Channel::softmax(row);
        let mut best = 0;
        for (k, v) in p.iter().enumerate() {
            if *v > p[best] {
                best = k;
            }
        }
        let (bi, bj) = (best / self.omega_bins, best % self.omega_bins);
        let ri = 1.min(bi).min(self.v_bins - 1 - bi);
        let rj = 2.min(bj).min(self.omega_bins - 1 - bj);
        let (mut w, mut sv, mut sw) = (0.0, 0.0, 0.0);
        for i in bi - ri..=bi + ri {
            for j in bj - rj..=bj + rj {
                let pk = p[i * self.omega_bins + j];
                w += pk;
                sv += pk * cv.centre(i);
                sw += pk * cw.centre(j);
            }
        }
        (sv / w, sw / w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confident_logits_decode_to_their_bin_centre() {
        let h = CommandHead {
            v_bins: 0,
            v_quantile: 0.0,
            omega_bins: 5,
            joint: false,
        };
        let mut row = vec![0.3, -10.0, -10.0, -10.0, 10.0, -10.0];
        assert_eq!(h.outputs(), 6);
        let (v, w) = h.decode(&row);
        assert!((v - 0.3).abs() < 1e-6 && (w - 0.5).abs() < 1e-3, "{w}");
        row[1] = 10.0;
        row[4] = -10.0;
        assert!((h.decode(&row).1 + 1.0).abs() < 1e-3);
    }

    #[test]
    fn classified_v_spans_zero_to_one_and_comes_first() {
        let h = CommandHead {
            v_bins: 3,
            v_quantile: 0.0,
            omega_bins: 0,
            joint: false,
        };
        assert_eq!(h.outputs(), 4);
        let (v, w) = h.decode(&[-10.0, 10.0, -10.0, 0.25]);
        assert!((v - 0.5).abs() < 1e-3 && (w - 0.25).abs() < 1e-6, "{v} {w}");
        let (v, _) = h.decode(&[10.0, -10.0, -10.0, 0.0]);
        assert!(v.abs() < 1e-3, "{v}");
    }

    #[test]
    fn a_likely_stop_decodes_to_a_standstill_not_a_creep() {
        // 70 % stop, 20 % 0.1 v_max, 10 % 0.2 v_max: a window reaching only upwards from
        // class 0 would give 0.04 v_max, a creep that drives a waiting robot into a box.
        let h = CommandHead {
            v_bins: 11,
            v_quantile: 0.0,
            omega_bins: 5,
            joint: false,
        };
        let mut row = vec![-50.0f32; 16];
        (row[0], row[1], row[2]) = (0.7f32.ln(), 0.2f32.ln(), 0.1f32.ln());
        // omega: most likely hard right (class 0), some of the next two.
        (row[11], row[12], row[13]) = (0.7f32.ln(), 0.2f32.ln(), 0.1f32.ln());
        assert_eq!(h.decode(&row), (0.0, -1.0));
        // The same shape at the top end: full speed, hard left.
        row[..11].reverse();
        row[11..].reverse();
        assert_eq!(h.decode(&row), (1.0, 1.0));
        // Away from the ends the window still averages two classes each side.
        let mut mid = vec![-50.0f32; 16];
        (mid[4], mid[5], mid[6]) = (0.25f32.ln(), 0.5f32.ln(), 0.25f32.ln());
        (mid[13], mid[14]) = (0.5f32.ln(), 0.5f32.ln());
        let (v, w) = h.decode(&mid);
        assert!((v - 0.5).abs() < 1e-5 && (w - 0.25).abs() < 1e-5, "{v} {w}");
        // Joint classes: a likely (stop, straight) cell decodes to v = 0 exactly.
        let j = CommandHead {
            v_bins: 3,
            v_quantile: 0.0,
            omega_bins: 3,
            joint: true,
        };
        let mut cells = [-50.0f32; 9];
        (cells[1], cells[4]) = (0.8f32.ln(), 0.2f32.ln());
        assert_eq!(j.decode(&cells).0, 0.0);
    }

    #[test]
    fn bimodal_probabilities_pick_one_side_instead_of_the_mean() {
        let h = CommandHead {
            v_bins: 0,
            v_quantile: 0.0,
            omega_bins: 9,
            joint: false,
        };
        let row = vec![0.5, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.1];
        assert!(h.decode(&row).1 > 0.5);
        let hv = CommandHead {
            v_bins: 9,
            v_quantile: 0.0,
            omega_bins: 0,
            joint: false,
        };
        let row = vec![2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.1, 0.0];
        assert!(hv.decode(&row).0 > 0.75, "waits or goes, never the mean");
    }

    #[test]
    fn quantile_decoding_of_v_waits_when_waiting_is_likely() {
        let mut h = CommandHead {
            v_bins: 5,
            v_quantile: 0.3,
            omega_bins: 0,
            joint: false,
        };
        // 40 % "stop" (class 0), 60 % "full speed" (class 4).
        let (l0, l4) = (0.4f32.ln(), 0.6f32.ln());
        let row = [l0, -50.0, -50.0, -50.0, l4, 0.0];
        assert!(
            h.decode(&row).0.abs() < 1e-6,
            "the 0.3-quantile is the stop class"
        );
        h.v_quantile = 0.5;
        assert!(
            (h.decode(&row).0 - 1.0).abs() < 1e-6,
            "the median is full speed"
        );
        h.v_quantile = 0.0;
        assert!(h.decode(&row).0 > 0.9, "mode decoding");
    }

    #[test]
    fn joint_classes_keep_v_and_omega_from_the_same_mode() {
        let h = CommandHead {
            v_bins: 3,
            v_quantile: 0.0,
            omega_bins: 3,
            joint: true,
        };
        assert_eq!(h.outputs(), 9);
        // 45 % (wait, straight) = cell (0, 1); 55 % split between (go, hard left) and
        // (go, hard right). Separate marginals would say "go" (v: 0.55) and "straight"
        // (omega: 0.45 vs 0.275 a side): full speed straight ahead, which no mode is.
        let mut row = [-50.0f32; 9];
        row[1] = 0.45f32.ln();
        row[2 * 3] = 0.275f32.ln();
        row[2 * 3 + 2] = 0.275f32.ln();
        let (v, w) = h.decode(&row);
        assert!(v < 0.05 && w.abs() < 0.05, "the wait cell wins: {v} {w}");
        // Cross-entropy through the injected targets: sums to zero, pulls up the label.
        let mut t = Vec::new();
        h.targets(&[0.0; 9], 1.0, -1.0, &mut t);
        let grad: Vec<f32> = t.iter().map(|t| -2.0 * t).collect();
        assert!(grad.iter().sum::<f32>().abs() < 1e-5);
        let low = (0..9).min_by(|&a, &b| grad[a].total_cmp(&grad[b])).unwrap();
        assert_eq!(
            low,
            2 * 3,
            "the label cell (v 1, omega -1) gets the most negative gradient"
        );
    }

    #[test]
    fn injected_targets_give_cross_entropy_gradient() {
        let h = CommandHead {
            v_bins: 3,
            v_quantile: 0.0,
            omega_bins: 3,
            joint: false,
        };
        let row = vec![0.0; 6];
        let mut t = Vec::new();
        h.targets(&row, 0.0, 1.0, &mut t);
        // d/dpred of (pred - target)^2 = 2 (pred - target) = softmax - label.
        let grad: Vec<f32> = row.iter().zip(&t).map(|(p, t)| 2.0 * (p - t)).collect();
        assert!(grad[0] < 0.0 && grad[2] > 0.0, "v label at 0: {grad:?}");
        assert!(grad[5] < 0.0 && grad[3] > 0.0, "omega label at 1: {grad:?}");
        assert!(grad[..3].iter().sum::<f32>().abs() < 1e-6);
        assert!(grad[3..].iter().sum::<f32>().abs() < 1e-6);
    }
}
