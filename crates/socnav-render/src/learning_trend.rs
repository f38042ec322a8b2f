//! Has a training's learning curve flattened? Results on a schedule shorter than a paper's
//! are only worth quoting once the curves have settled; this module turns a run's
//! `train.csv` into a verdict that the reports (`socnav report`, `socnav experiment sarl-f`)
//! print next to the learning curves.
//!
//! The test compares the last two quarters of the RL episodes: their training success
//! rates (exploration included) and mean discounted returns under the run's own reward.
//! The success change counts as flat when it is within `max(0.03, 95 % noise)`, the noise
//! being the two-proportion bound `1.96 sqrt(p1 (1 - p1) / n1 + p2 (1 - p2) / n2)`: a
//! change smaller than the episodes' own noise cannot be told from none, and 3 points is
//! about what separates two neighbouring validations of a converged run. The return's
//! change and its noise (standard errors of the two means) are reported, not judged: a
//! return can keep creeping up through shorter navigation times after success has
//! flattened.

use crate::train_csv::TrainLog;
use socnav_eval::{Z95, mean_ci};

/// Smallest success change that is called a trend, whatever the noise.
pub const FLAT_SUCCESS_TOLERANCE: f64 = 0.03;

/// Statistics of one window of RL episodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// First RL episode of the window.
    pub from: usize,
    /// Episodes in it.
    pub episodes: usize,
    /// Share that reached the goal.
    pub success: f64,
    /// Mean discounted return.
    pub return_mean: f64,
    /// Half-width of its 95 % interval.
    pub return_half: f64,
}

impl Window {
    fn of(episodes: &[crate::train_csv::Episode]) -> Self {
        let n = episodes.len().max(1) as f64;
        let success = episodes
            .iter()
            .filter(|e| e.outcome == "reach_goal")
            .count() as f64
            / n;
        let returns: Vec<f64> = episodes
            .iter()
            .filter_map(|e| e.discounted_return)
            .collect();
        let (return_mean, ci) = mean_ci(&returns).unwrap_or((0.0, [0.0, 0.0]));
        Self {
            from: episodes.first().map_or(0, |e| e.episode),
            episodes: episodes.len(),
            success,
            return_mean,
            return_half: (ci[1] - ci[0]) / 2.0,
        }
    }
}

/// Which way the training success moved over the last quarter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Within the tolerance: flattened.
    Flat,
    /// Up by more than the tolerance.
    Rising,
    /// Down by more than the tolerance.
    Falling,
}

impl Verdict {
    /// The verdict as the reports print it.
    pub fn label(self) -> &'static str {
        match self {
            Self::Flat => "flat",
            Self::Rising => "still rising",
            Self::Falling => "falling",
        }
    }
}

/// The last two quarters of a run and what they say.
#[derive(Clone, Debug, PartialEq)]
pub struct Trend {
    /// The third quarter of the RL episodes.
    pub earlier: Window,
    /// The last quarter.
    pub last: Window,
    /// 95 % noise bound of the success change.
    pub success_noise: f64,
    /// 95 % noise bound of the return change.
    pub return_noise: f64,
    /// The verdict on success.
    pub verdict: Verdict,
}

/// The trend of `log`'s RL episodes; `None` with fewer than 40 of them (no quarters worth
/// comparing).
pub fn trend(log: &TrainLog) -> Option<Trend> {
    let n = log.rl.len();
    let q = n / 4;
    if q < 10 {
        return None;
    }
    let earlier = Window::of(&log.rl[n - 2 * q..n - q]);
    let last = Window::of(&log.rl[n - q..]);
    let (p1, p2) = (earlier.success, last.success);
    let success_noise = Z95
        * (p1 * (1.0 - p1) / earlier.episodes as f64 + p2 * (1.0 - p2) / last.episodes as f64)
            .sqrt();
    // Independent windows: the 95 % half-widths add in quadrature.
    let return_noise = earlier.return_half.hypot(last.return_half);
    let change = p2 - p1;
    let tolerance = success_noise.max(FLAT_SUCCESS_TOLERANCE);
    // The margin keeps a change of exactly the tolerance (0.975 - 0.945) flat in floats.
    let verdict = if change.abs() <= tolerance + 1e-9 {
        Verdict::Flat
    } else if change > 0.0 {
        Verdict::Rising
    } else {
        Verdict::Falling
    };
    Some(Trend {
        earlier,
        last,
        success_noise,
        return_noise,
        verdict,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train_csv::Episode;

    fn log(outcomes: impl IntoIterator<Item = bool>) -> TrainLog {
        TrainLog {
            rl: outcomes
                .into_iter()
                .enumerate()
                .map(|(k, ok)| Episode {
                    episode: k,
                    outcome: if ok { "reach_goal" } else { "timeout" }.into(),
                    discounted_return: Some(if ok { 0.3 } else { -0.2 }),
                    epsilon: None,
                    loss: None,
                })
                .collect(),
            ..TrainLog::default()
        }
    }

    /// `n` episodes whose success rate is `p`, spread evenly.
    fn rate(n: usize, p: f64) -> Vec<bool> {
        (0..n)
            .map(|k| ((k + 1) as f64 * p).floor() > (k as f64 * p).floor())
            .collect()
    }

    #[test]
    fn a_constant_success_rate_is_flat_and_compares_the_last_two_quarters() {
        let t = trend(&log(rate(4000, 0.9))).unwrap();
        assert_eq!(t.verdict, Verdict::Flat);
        assert_eq!((t.earlier.from, t.earlier.episodes), (2000, 1000));
        assert_eq!((t.last.from, t.last.episodes), (3000, 1000));
        assert!((t.last.success - 0.9).abs() < 1e-3);
        assert!((t.last.return_mean - (0.9 * 0.3 - 0.1 * 0.2)).abs() < 1e-3);
    }

    #[test]
    fn a_rise_or_fall_beyond_tolerance_and_noise_is_called_a_trend() {
        let mut up = rate(3000, 0.6);
        up.extend(rate(1000, 0.8));
        assert_eq!(trend(&log(up)).unwrap().verdict, Verdict::Rising);
        let mut down = rate(3000, 0.9);
        down.extend(rate(1000, 0.8));
        assert_eq!(trend(&log(down)).unwrap().verdict, Verdict::Falling);
        // A 2-point change stays under the 3-point tolerance, and one of exactly 3 points
        // is on it.
        for p in [0.92, 0.93] {
            let mut small = rate(3000, 0.9);
            small.extend(rate(1000, p));
            assert_eq!(trend(&log(small)).unwrap().verdict, Verdict::Flat, "{p}");
        }
    }

    #[test]
    fn few_episodes_give_no_verdict_and_noise_widens_the_tolerance() {
        assert!(trend(&log(rate(39, 0.5))).is_none());
        // 100 episodes per quarter at p = 0.5: noise ~0.14, so a 10-point move is noise.
        let mut noisy = rate(300, 0.5);
        noisy.extend(rate(100, 0.6));
        let t = trend(&log(noisy)).unwrap();
        assert!(t.success_noise > 0.1, "{}", t.success_noise);
        assert_eq!(t.verdict, Verdict::Flat);
    }
}
