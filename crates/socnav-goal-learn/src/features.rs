//! The learned controllers' inputs, shared by the supervised regressor and the DQN: an
//! observation's features, each reading's change since the previous frame (`history`),
//! the odometry inputs, the input widths, and the per-frame loss weight near obstacles.

use socnav_goal::{Command, Observation};

/// The features of `obs` with the change since `prev`, which becomes `obs` (one
/// controller step; shared by the SL and DQN controllers).
pub fn step_features(
    obs: Observation,
    prev: &mut Option<Observation>,
    distance_scale: f64,
    range: f64,
    history: bool,
) -> Vec<f32> {
    let f = sl_features(&obs, prev.as_ref(), distance_scale, range, history);
    *prev = Some(obs);
    f
}

/// The regressor's input: the observation's features, then with `history` each reading's
/// change since `prev` (over the range, times 5: a disc closing at 1.5 m/s over a 0.2 s
/// step gives 0.5), zeros without a previous frame.
pub fn sl_features(
    obs: &Observation,
    prev: Option<&Observation>,
    distance_scale: f64,
    range: f64,
    history: bool,
) -> Vec<f32> {
    let mut f = obs.features(distance_scale, range);
    if history {
        f.extend(
            obs.readings
                .iter()
                .enumerate()
                .map(|(i, r)| prev.map_or(0.0, |p| 5.0 * (r - p.readings[i]) / range) as f32),
        );
    }
    f
}

/// The loss weight of a frame with observation `obs` (see [`SlConfig::near_weight`]).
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

/// Input width of the regressor for `rays` sensors.
pub fn sl_width(rays: usize, history: bool) -> usize {
    Observation::feature_width(rays) + if history { rays } else { 0 }
}

/// Inputs added by [`SlConfig::odometry`].
pub const ODOMETRY_FEATURES: usize = 2;

/// The odometry inputs: the previous frame's executed command over the drive's limits
/// (zeros at the start of an episode, where the robot stands still).
pub fn odometry_features(last: Option<Command>, v_max: f64, omega_max: f64) -> [f32; 2] {
    last.map_or([0.0, 0.0], |c| {
        [(c.v / v_max) as f32, (c.omega / omega_max) as f32]
    })
}

/// Input width of the supervised regressor.
pub fn sl_input_width(rays: usize, history: bool, odometry: bool) -> usize {
    sl_width(rays, history) + if odometry { ODOMETRY_FEATURES } else { 0 }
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
        let plain = sl_features(&b, Some(&a), 10.0, 3.0, false);
        assert_eq!(plain.len(), Observation::feature_width(2));
        let first = sl_features(&b, None, 10.0, 3.0, true);
        assert_eq!(first.len(), sl_width(2, true));
        assert_eq!(&first[plain.len()..], &[0.0, 0.0]);
        let next = sl_features(&b, Some(&a), 10.0, 3.0, true);
        assert_eq!(next[plain.len()], 0.0);
        assert!((next[plain.len() + 1] + 0.5).abs() < 1e-6, "{next:?}");
    }

    #[test]
    fn odometry_features_are_the_last_command_over_the_limits_and_zero_at_rest() {
        assert_eq!(odometry_features(None, 1.0, 2.0), [0.0, 0.0]);
        let c = Command {
            v: 0.5,
            omega: -1.0,
        };
        assert_eq!(odometry_features(Some(c), 1.0, 2.0), [0.5, -0.5]);
        assert_eq!(sl_input_width(6, true, true), sl_width(6, true) + 2);
        assert_eq!(sl_input_width(6, true, false), sl_width(6, true));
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
