//! The learned controllers' inputs, shared by the supervised regressor and the DQN: an
//! observation's features, each reading's change over each of the last frames (`history`),
//! the odometry inputs, the input widths, and the per-frame loss weight near obstacles.

use socnav_goal::{Command, Observation};
use std::collections::VecDeque;

/// The features of `obs` with the reading changes over the last `frames` frames of `past`
/// (newest first), then `obs` joins `past`, which keeps `frames` observations (one
/// controller step; shared by the SL and DQN controllers).
pub fn step_features(
    obs: Observation,
    past: &mut VecDeque<Observation>,
    distance_scale: f64,
    range: f64,
    frames: usize,
) -> Vec<f32> {
    let f = sl_features(&obs, past.make_contiguous(), distance_scale, range, frames);
    if frames > 0 {
        past.push_front(obs);
        past.truncate(frames);
    }
    f
}

/// The regressor's input: the observation's features, then for each of the last `frames`
/// frames each reading's change over that frame, newest first (over the range, times 5:
/// a disc closing at 1.5 m/s over a 0.2 s step gives 0.5). `past` holds the previous
/// observations, newest first; a change reaching back before the episode's first frame
/// is zero. `frames = 0` gives the observation's features alone (the paper's inputs).
pub fn sl_features(
    obs: &Observation,
    past: &[Observation],
    distance_scale: f64,
    range: f64,
    frames: usize,
) -> Vec<f32> {
    let mut f = obs.features(distance_scale, range);
    for j in 0..frames {
        let newer = if j == 0 { Some(obs) } else { past.get(j - 1) };
        match (newer, past.get(j)) {
            (Some(n), Some(o)) => f.extend(
                n.readings
                    .iter()
                    .zip(&o.readings)
                    .map(|(r, p)| (5.0 * (r - p) / range) as f32),
            ),
            _ => f.extend(std::iter::repeat_n(0.0, obs.readings.len())),
        }
    }
    f
}

/// The loss weight of a frame with observation `obs` (see [`SlConfig::near_weight`](crate::SlConfig::near_weight)).
pub fn near_obstacle_weight(obs: &Observation, near_weight: f64, near_distance: f64) -> f32 {
    if near_weight == 0.0 {
        return 1.0;
    }
    let d = obs.readings.iter().copied().fold(f64::INFINITY, f64::min);
    if !d.is_finite() {
        return 1.0;
    }
    (1.0 + near_weight * (-d.max(0.0) / near_distance).exp()) as f32
}

/// Input width of the regressor for `rays` sensors and `frames` frames of reading changes.
pub fn sl_width(rays: usize, frames: usize) -> usize {
    Observation::feature_width(rays) + rays * frames
}

/// Inputs added by [`SlConfig::odometry`](crate::SlConfig::odometry).
pub const ODOMETRY_FEATURES: usize = 2;

/// The odometry inputs: the previous frame's executed command over the drive's limits
/// (zeros at the start of an episode, where the robot stands still).
pub fn odometry_features(last: Option<Command>, v_max: f64, omega_max: f64) -> [f32; 2] {
    last.map_or([0.0, 0.0], |c| {
        [(c.v / v_max) as f32, (c.omega / omega_max) as f32]
    })
}

/// Input width of the supervised regressor.
pub fn sl_input_width(rays: usize, frames: usize, odometry: bool) -> usize {
    sl_width(rays, frames) + if odometry { ODOMETRY_FEATURES } else { 0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_features_are_reading_changes_and_zero_on_first_frame() {
        let a = Observation {
            goal_distance: 2.0,
            heading_error: 0.0,
            readings: vec![3.0, 1.5],
        };
        let b = Observation {
            goal_distance: 1.8,
            heading_error: 0.0,
            readings: vec![3.0, 1.2],
        };
        let plain = sl_features(&b, std::slice::from_ref(&a), 10.0, 3.0, 0);
        assert_eq!(plain.len(), Observation::feature_width(2));
        let first = sl_features(&b, &[], 10.0, 3.0, 1);
        assert_eq!(first.len(), sl_width(2, 1));
        assert_eq!(&first[plain.len()..], &[0.0, 0.0]);
        let next = sl_features(&b, std::slice::from_ref(&a), 10.0, 3.0, 1);
        assert_eq!(next[plain.len()], 0.0);
        assert!((next[plain.len() + 1] + 0.5).abs() < 1e-6, "{next:?}");
    }

    #[test]
    fn multi_frame_history_gives_each_frames_change_newest_first_and_keeps_frames_observations() {
        let at = |r: f64| Observation {
            goal_distance: 2.0,
            heading_error: 0.0,
            readings: vec![r],
        };
        let mut past = VecDeque::new();
        let n = Observation::feature_width(1);
        // Frame 1: nothing before it.
        let f1 = step_features(at(3.0), &mut past, 10.0, 3.0, 3);
        assert_eq!(f1.len(), sl_width(1, 3));
        assert_eq!(&f1[n..], &[0.0, 0.0, 0.0]);
        // Frame 2: one change (3.0 -> 2.4), the older two unknown.
        let f2 = step_features(at(2.4), &mut past, 10.0, 3.0, 3);
        assert!(
            (f2[n] + 1.0).abs() < 1e-6 && f2[n + 1] == 0.0 && f2[n + 2] == 0.0,
            "{f2:?}"
        );
        // Frames 3, 4: the changes of the last three frames, newest first.
        step_features(at(2.1), &mut past, 10.0, 3.0, 3);
        let f4 = step_features(at(2.1), &mut past, 10.0, 3.0, 3);
        let want = [0.0, -0.5, -1.0];
        for (got, want) in f4[n..].iter().zip(want) {
            assert!((got - want).abs() < 1e-6, "{f4:?}");
        }
        assert_eq!(past.len(), 3);
        // No history: nothing is kept.
        let mut none = VecDeque::new();
        assert_eq!(step_features(at(1.0), &mut none, 10.0, 3.0, 0).len(), n);
        assert!(none.is_empty());
    }

    #[test]
    fn odometry_features_are_the_last_command_over_the_limits_and_zero_at_rest() {
        assert_eq!(odometry_features(None, 1.0, 2.0), [0.0, 0.0]);
        let c = Command {
            v: 0.5,
            omega: -1.0,
        };
        assert_eq!(odometry_features(Some(c), 1.0, 2.0), [0.5, -0.5]);
        assert_eq!(sl_input_width(6, 1, true), sl_width(6, 1) + 2);
        assert_eq!(sl_input_width(6, 2, false), sl_width(6, 2));
    }

    #[test]
    fn near_obstacle_weight_grows_as_the_nearest_reading_shrinks_and_is_one_when_off() {
        let at = |d: f64| Observation {
            goal_distance: 2.0,
            heading_error: 0.0,
            readings: vec![3.0, d],
        };
        assert_eq!(near_obstacle_weight(&at(0.1), 0.0, 0.5), 1.0);
        let close = near_obstacle_weight(&at(0.0), 4.0, 0.5);
        let mid = near_obstacle_weight(&at(0.5), 4.0, 0.5);
        let far = near_obstacle_weight(&at(3.0), 4.0, 0.5);
        assert!((close - 5.0).abs() < 1e-6, "{close}");
        assert!(
            (mid - (1.0 + 4.0 / std::f32::consts::E)).abs() < 1e-5,
            "{mid}"
        );
        assert!(close > mid && mid > far && far > 1.0);
    }
}
