//! How the reward predictor's raw output f becomes the reward a value learner trains on
//! (`spec/sarl-f.md` 4: "normalise f's output ... \[choice\], document it").
//!
//! The preference losses fix f only up to what they can see: the *order* of states, and
//! logit-sized gaps between classes that keep growing as long as the classes stay
//! separable. The magnitudes between classes are therefore a choice, and they decide what
//! the learner does. Two calibrations:
//!
//! - [`Normalisation::Affine`]: `(f - q) / s`, with `q` the 90th percentile of f over
//!   uneventful (Other) steps and `s` such that the median Success and Collision steps are
//!   1.25 apart (CrowdNav's span), or larger so that Other's central 80 % spans at most 0.1.
//!   It keeps f's own gaps. Measured (5 humans, `configs/train/sarl-f-short.toml`): f put a
//!   discomfort step about as far below Other as a success above it, and SARL_f learnt to
//!   stay away from the crowd until the time ran out: 0.28 test success, 0.72 timeouts.
//! - [`Normalisation::Anchored`] (default): a monotone piecewise-linear map through anchors
//!   per class of step, so f's ranking is kept exactly and the magnitudes are stated in the
//!   config ([`AnchorLevels`]). Each eventful class's median goes to `±level` of its
//!   deciding objective (collision -1, discomfort -0.05, goal +1 by default; the sign is
//!   the class's). Uneventful (Other) steps get two anchors: their median at `-other`
//!   (default -0.02, so waiting is never free) and zero at the higher of Other's 99th
//!   percentile and the positive classes' 5th percentile, so (almost) no uneventful state
//!   earns a positive reward. That last point is what matters: a state-based reward that
//!   pays an uneventful state r > 0 pays r / (1 - gamma), about 38 r at CrowdNav's
//!   per-step discount, for hovering there, more than a success's +1 once r > 0.03. A
//!   first anchored map with zero at Other's 90th percentile paid the top tenth of
//!   uneventful states up to +0.2 per step, and SARL_f never reached the goal (0 %
//!   validation success, 5 humans). Beyond the outer anchors the reward stays at their
//!   level (CrowdNav's range, [-1, 1] by default). An anchor out of rank (a poorly fitted
//!   f) is dropped rather than bending the map backwards; when no eventful class keeps an
//!   anchor, the affine map is used.
//!
//! Both results are clipped to [-[`REWARD_CLIP`], [`REWARD_CLIP`]].
//!
//! Measured, SARL_f at 5 humans on `configs/train/sarl-f-short.toml` (seed 0, 500 test
//! cases; SARL on CrowdNav's reward, same schedule: success 0.998, timeout 0.000,
//! discomfort frequency 0.029, nav time 11.0 s):
//!
//! | calibration | success | timeout | discomfort freq. | nav time (s) |
//! |---|---|---|---|---|
//! | affine | 0.278 | 0.720 | 0.002 | 15.6 |
//! | anchored, first try: zero at Other's 90th percentile, no waiting cost | 0.000 | 0.996 | 0.014 | - |
//! | anchored, discomfort 0.05, other 0.005 (stopped at episode 1400; validation) | 0.22 | 0.76 | - | 14.6 |
//! | anchored, discomfort 0.025, other 0.005 | 0.222 | 0.776 | 0.018 | 14.5 |
//! | anchored, discomfort 0.05, other 0.02 (default) | 0.718 | 0.280 | 0.021 | 12.7 |
//!
//! Every variant waits more than SARL (the slides report the same tendency, less
//! strongly); what moved success was the cost of waiting, not the discomfort level.
//!
//! **Uneventful steps next to the goal.** f is a smooth function of the state, and a state
//! 0.35 m from the goal looks almost like one 0.25 m from it (inside the 0.3 m goal radius).
//! So the steps that end just outside the goal score near the Success class, and the
//! anchored map pays them up to the success level although they end nothing. Measured with
//! the example `goal_step_rewards` on the long-schedule SARL_f models, 100 test cases each:
//! of the steps that end nothing within 0.5 m of the goal, 10 of 13 (5 humans), 9 of 48
//! (10) and 39 of 44 (15) earned a positive reward, median +0.21 (5) and +0.50 (15), up to
//! +1.0; not one step that ends farther out did. Most timed-out test episodes
//! end with the robot parked just outside the goal: final distance median 0.63 / 0.84 /
//! 0.67 m, 75th percentile 0.71 / 1.62 / 0.86 m (5 / 10 / 15 humans; 60, 26, 67 timeouts).
//! In the three such 5-human cases the example prints, the value net rates the states
//! around the parked robot at V = +1.25 to +1.36, above anything reaching the goal pays
//! (+1 at most), and the state one full-speed step nearer the goal lower (+1.07 to
//! +1.14). The likely mechanism: a reward that pays for hovering near the goal (r / (1 -
//! gamma) again) inflates the values there during training, and the greedy look-ahead then
//! parks on the inflated values. `[reward.predictor]
//! nonterminal_max` bounds the reward of every step that neither reaches the goal nor
//! collides (0 guarantees no uneventful step pays); unset by default, so runs without it
//! are unchanged.

use serde::{Deserialize, Serialize};
use socnav_sim::Objective;

/// Bound on the calibrated reward. A guard for a barely fitted predictor: when the success
/// and collision medians are almost equal the affine scale is tiny and the rewards explode
/// (a 30-step warm-up drove a test run's TD targets, then its weights, to infinity).
/// CrowdNav's rewards lie in [-0.25, 1].
pub const REWARD_CLIP: f64 = 2.0;

/// Which calibration turns f into the training reward (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Normalisation {
    /// `(f - q_other) / s`.
    Affine,
    /// Piecewise linear through class anchors at configured levels.
    #[default]
    Anchored,
}

/// `[reward.predictor.levels]`: the reward magnitude at the median step of each class,
/// by the objective that decides the class (its sign is the class's).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AnchorLevels {
    /// Collision steps (default 1: -1, four times CrowdNav's -0.25, as collision comes first).
    pub collision: f64,
    /// Discomfort steps (default 0.05: twice CrowdNav's largest per-step penalty of 0.025,
    /// so discomfort costs clearly more than in SARL's reward and reaching the goal still
    /// pays for a few such steps).
    pub discomfort: f64,
    /// Goal steps (default 1, CrowdNav's success reward).
    pub goal: f64,
    /// Steps decided by progress (default 0.1).
    pub progress: f64,
    /// Steps decided by time (default 0.01).
    pub time: f64,
    /// Uneventful steps' median, as a cost (default 0.02: a timeout costs about -0.5
    /// discounted, so waiting is never free; at 0.005 SARL_f timed out 78 % of test cases).
    pub other: f64,
}

impl Default for AnchorLevels {
    fn default() -> Self {
        Self {
            collision: 1.0,
            discomfort: 0.05,
            goal: 1.0,
            progress: 0.1,
            time: 0.01,
            other: 0.02,
        }
    }
}

impl AnchorLevels {
    /// The magnitude for classes decided by `o`.
    pub fn get(&self, o: Objective) -> f64 {
        match o {
            Objective::Collision => self.collision,
            Objective::Discomfort => self.discomfort,
            Objective::Goal => self.goal,
            Objective::Progress => self.progress,
            Objective::Time => self.time,
        }
    }

    /// Every level must be finite and > 0; the error names the field.
    pub fn validate(&self) -> Result<(), (String, f64)> {
        for o in Objective::ALL {
            let v = self.get(o);
            if !(v.is_finite() && v > 0.0) {
                return Err((format!("reward.predictor.levels.{}", o.name()), v));
            }
        }
        if !(self.other.is_finite() && self.other > 0.0) {
            return Err(("reward.predictor.levels.other".into(), self.other));
        }
        Ok(())
    }
}

/// A fitted calibration: the affine part (always computed, the fallback) and the anchors
/// (`(raw f, reward)`, increasing in both; empty for the affine map).
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// Affine shift `q`.
    pub shift: f32,
    /// Affine scale `s` (> 0).
    pub scale: f32,
    /// Anchors of the piecewise map; empty means affine.
    pub anchors: Vec<(f32, f32)>,
}

impl Default for Calibration {
    fn default() -> Self {
        Self {
            shift: 0.0,
            scale: 1.0,
            anchors: Vec::new(),
        }
    }
}

/// Reads saved anchors (a model file's or checkpoint's `anchors` metadata): none for files
/// written before anchored calibration (the affine map), else pairs that must increase in
/// both f and reward. The error says what is wrong, not where (callers name the field).
pub fn anchors_from_json(value: Option<&serde_json::Value>) -> Result<Vec<(f32, f32)>, String> {
    let anchors: Vec<(f32, f32)> = match value {
        Some(a) => serde_json::from_value(a.clone()).map_err(|e| e.to_string())?,
        None => Vec::new(),
    };
    if anchors
        .windows(2)
        .any(|w| !(w[0].0 < w[1].0 && w[0].1 < w[1].1))
    {
        return Err("allowed: (f, reward) pairs increasing in both".into());
    }
    Ok(anchors)
}

/// Raw f of sampled steps of one class, with the reward its median should map to.
pub struct ClassSample {
    /// Signed level (`-levels.collision` for collisions, ...).
    pub level: f64,
    /// Raw f of the sampled steps.
    pub raw: Vec<f32>,
}

fn sorted(v: &[f32]) -> Vec<f32> {
    let mut v = v.to_vec();
    v.sort_by(f32::total_cmp);
    v
}

impl Calibration {
    /// The calibrated, clipped reward of raw output `f`.
    pub fn apply(&self, f: f32) -> f64 {
        let a = &self.anchors;
        let r = if a.len() < 2 {
            ((f - self.shift) / self.scale) as f64
        } else if f <= a[0].0 {
            a[0].1 as f64
        } else if f >= a[a.len() - 1].0 {
            a[a.len() - 1].1 as f64
        } else {
            let k = a.partition_point(|p| p.0 <= f).clamp(1, a.len() - 1);
            let ((x0, y0), (x1, y1)) = (a[k - 1], a[k]);
            (y0 + (f - x0) * (y1 - y0) / (x1 - x0)) as f64
        };
        r.clamp(-REWARD_CLIP, REWARD_CLIP)
    }

    /// Fits the calibration from raw f of Other steps and of the other classes (module
    /// docs). `success` and `collision` are the classes the affine scale uses.
    pub fn fit(
        mode: Normalisation,
        other: &[f32],
        other_level: f64,
        classes: &[ClassSample],
        success: Option<&[f32]>,
        collision: Option<&[f32]>,
    ) -> Self {
        let (shift, scale) = affine(other, success, collision);
        let mut c = Self {
            shift,
            scale,
            anchors: Vec::new(),
        };
        if mode == Normalisation::Anchored && !other.is_empty() {
            c.anchors = anchors(other, other_level, classes);
        }
        c
    }
}

/// The anchors of the module docs, keeping only those in rank going outwards from the
/// zero anchor (so the map is strictly increasing).
fn anchors(other: &[f32], other_level: f64, classes: &[ClassSample]) -> Vec<(f32, f32)> {
    let o = sorted(other);
    let at = |v: &[f32], q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    // Zero: above (almost) every uneventful step and below the bottom 5 % of each positive
    // class, unless that would reach a positive class's median (too few samples to tell).
    let mut zero = at(&o, 0.99);
    for c in classes
        .iter()
        .filter(|c| c.level > 0.0 && !c.raw.is_empty())
    {
        let v = sorted(&c.raw);
        if at(&v, 0.05) < at(&v, 0.5) {
            zero = zero.max(at(&v, 0.05));
        }
    }
    let mut points: Vec<(f32, f32)> = classes
        .iter()
        .filter(|c| !c.raw.is_empty())
        .map(|c| (at(&sorted(&c.raw), 0.5), c.level as f32))
        .collect();
    points.push((at(&o, 0.5), -other_level as f32));
    points.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut above = vec![(zero, 0.0f32)];
    for &p in points.iter().filter(|p| p.1 > 0.0) {
        if p.0 > above.last().expect("non-empty").0 {
            above.push(p);
        }
    }
    let mut below = Vec::new();
    let mut lowest = zero;
    for &p in points.iter().rev().filter(|p| p.1 < 0.0) {
        if p.0 < lowest {
            below.push(p);
            lowest = p.0;
        }
    }
    below.reverse();
    below.extend(above);
    // Other's two anchors alone would make a flat reward: use the affine map instead.
    if below.len() < 3 {
        below.clear();
    }
    below
}

/// `(shift, scale)` of the affine map (module docs).
fn affine(other: &[f32], success: Option<&[f32]>, collision: Option<&[f32]>) -> (f32, f32) {
    let median = |v: &[f32]| sorted(v).get(v.len() / 2).copied();
    let o = sorted(other);
    let quantile = |q: usize| o.get(o.len() * q / 10).copied();
    let shift = quantile(9).unwrap_or(0.0);
    // Uneventful steps' central 80 % may span at most 0.1 reward units: a barely fitted f
    // is wide there, and per-step rewards of -1 (seen after a 30-step warm-up) make TD
    // targets of -40 that blow the value network up.
    let other_spread = match (quantile(1), quantile(9)) {
        (Some(lo), Some(hi)) => (hi - lo) / 0.1,
        _ => 0.0,
    };
    let scale = match (success.and_then(median), collision.and_then(median)) {
        (Some(s), Some(c)) if s - c > 1e-6 => ((s - c) / 1.25).max(other_spread),
        _ if other.len() > 1 => {
            let mean = other.iter().sum::<f32>() / other.len() as f32;
            let var = other.iter().map(|v| (v - mean).powi(2)).sum::<f32>() / other.len() as f32;
            if var.sqrt() > 1e-6 { var.sqrt() } else { 1.0 }
        }
        _ => 1.0,
    };
    (shift, scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn class(level: f64, raw: &[f32]) -> ClassSample {
        ClassSample {
            level,
            raw: raw.to_vec(),
        }
    }

    #[test]
    fn anchored_map_hits_every_level_at_its_class_median_and_stays_in_range() {
        // Other: 0.00 .. 1.00 in steps of 0.01 (median 0.5, 99th percentile 0.99).
        let other: Vec<f32> = (0..=100).map(|i| i as f32 * 0.01).collect();
        let c = Calibration::fit(
            Normalisation::Anchored,
            &other,
            0.005,
            &[
                class(1.0, &[0.95, 2.0, 2.5]),
                class(-0.05, &[-0.3, -0.2, -0.1]),
                class(-1.0, &[-0.9, -0.8, -0.7]),
            ],
            None,
            None,
        );
        assert_eq!(c.anchors.len(), 5, "{:?}", c.anchors);
        assert!((c.apply(0.5) + 0.005).abs() < 1e-6);
        assert!(c.apply(0.99).abs() < 1e-6);
        assert!((c.apply(2.0) - 1.0).abs() < 1e-6);
        assert!((c.apply(-0.2) + 0.05).abs() < 1e-6);
        assert!((c.apply(-0.8) + 1.0).abs() < 1e-6);
        // Linear in between; the outer levels beyond the outer anchors.
        assert!((c.apply(-0.5) - (-0.05 - 0.95 * 0.5)).abs() < 1e-5);
        assert_eq!(c.apply(100.0), 1.0);
        assert_eq!(c.apply(-100.0), -1.0);
    }

    #[test]
    fn no_uneventful_state_below_the_99th_percentile_earns_a_positive_reward() {
        let other: Vec<f32> = (0..=100).map(|i| i as f32 * 0.01).collect();
        // The success class overlaps Other's top: zero moves up to its 5th percentile.
        let success: Vec<f32> = (0..=20).map(|i| 0.9 + i as f32 * 0.1).collect();
        let c = Calibration::fit(
            Normalisation::Anchored,
            &other,
            0.005,
            &[class(1.0, &success)],
            None,
            None,
        );
        assert!(other.iter().all(|&f| c.apply(f) <= 0.0));
        assert!((c.apply(1.9) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn anchored_map_is_monotone_and_drops_out_of_rank_anchors() {
        // Discomfort's median lies above the zero anchor: f misranks it, so it is dropped.
        let other = [0.0f32, 0.1, 0.2];
        let c = Calibration::fit(
            Normalisation::Anchored,
            &other,
            0.005,
            &[
                class(-0.05, &[0.5]),
                class(-1.0, &[-1.0]),
                class(1.0, &[1.0]),
            ],
            None,
            None,
        );
        assert_eq!(c.anchors.len(), 4, "{:?}", c.anchors);
        let mut last = f64::NEG_INFINITY;
        for i in -300..300 {
            let r = c.apply(i as f32 * 0.01);
            assert!(r >= last, "not monotone at {i}");
            last = r;
        }
    }

    #[test]
    fn affine_mode_uses_shift_and_scale() {
        let other = [0.25f32, 0.27, 0.28, 0.3];
        let s = [1.0f32, 1.2];
        let k = [-1.5f32, -1.4];
        let affine = Calibration::fit(
            Normalisation::Affine,
            &other,
            0.005,
            &[],
            Some(&s),
            Some(&k),
        );
        assert!(affine.anchors.is_empty());
        // shift = q90 of Other = 0.3; scale = (1.2 - -1.4) / 1.25.
        let expected = f64::from((0.5f32 - 0.3) / (2.6 / 1.25));
        assert!((affine.apply(0.5) - expected).abs() < 1e-6);
        // Anchored without any eventful class falls back to the same affine map.
        let lone = Calibration::fit(
            Normalisation::Anchored,
            &other,
            0.005,
            &[],
            Some(&s),
            Some(&k),
        );
        assert!(lone.anchors.is_empty());
        assert_eq!(lone.apply(0.5), affine.apply(0.5));
    }

    #[test]
    fn levels_must_be_positive_and_name_the_field() {
        let mut l = AnchorLevels::default();
        assert!(l.validate().is_ok());
        l.discomfort = 0.0;
        assert_eq!(
            l.validate().unwrap_err().0,
            "reward.predictor.levels.discomfort"
        );
    }
}
