//! The supervised regressor's settings ([`SlConfig`], the `configs/goal/sl.toml` format):
//! network, optimiser, how v and omega are output (regressed or classified), which inputs
//! it sees (reading changes, odometry) and how frames are weighted; validated once at load.

use crate::error::{LearnError, check, check_hidden};
use serde::{Deserialize, Serialize};

/// Supervised training settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlConfig {
    /// Hidden layer widths. Default [64, 64].
    pub hidden: Vec<usize>,
    /// Passes over the training frames. Default 40.
    pub epochs: usize,
    /// Frames per batch. Default 128.
    pub batch: usize,
    /// Adam learning rate. Default 1e-3.
    pub lr: f64,
    /// Share of episodes held out for testing, in (0, 0.9]. Default 0.2.
    pub test_fraction: f64,
    /// Omega classes (0: plain regression of omega); see [`CommandHead`](crate::command_head::CommandHead). Default 21.
    pub omega_bins: usize,
    /// v classes over [0, v_max] (0: plain regression of v, the default); see
    /// [`CommandHead`](crate::command_head::CommandHead). Needs demonstrations that never reverse.
    pub v_bins: usize,
    /// With `v_bins`: decode v as this quantile of its class distribution (0: around the
    /// most likely class, the default); see [`CommandHead`](crate::command_head::CommandHead). In [0, 1).
    pub v_quantile: f64,
    /// Classify (v, omega) as one pair over the `v_bins x omega_bins` grid (both > 0,
    /// `v_quantile` 0) instead of each on its own; see [`CommandHead`](crate::command_head::CommandHead). Default false.
    pub joint: bool,
    /// Also feed how each reading changed since the previous frame (how fast obstacles
    /// approach, which a single frame cannot show). Default false (the paper's inputs).
    pub history: bool,
    /// With `history`: how many frames of reading changes are fed, newest first (1: the
    /// last frame's change only; 3: also the two before it, so the regressor sees how an
    /// obstacle moved over 0.6 s, not 0.2 s). In 1..=8. Default 1.
    pub history_frames: usize,
    /// Also feed the command executed in the previous frame (v / v_max, omega /
    /// omega_max; zeros at the start, where the robot stands), what wheel odometry
    /// reports on a real robot. With `history` it separates the robot's own approach
    /// from an obstacle's. Default false.
    pub odometry: bool,
    /// Extra loss weight of frames near obstacles: a frame weighs
    /// `1 + near_weight * exp(-d / near_distance)`, d its smallest reading, so the rare
    /// frames where a wrong command collides count more than the many in free space.
    /// Default 0 (every frame weighs 1).
    pub near_weight: f64,
    /// Distance scale of `near_weight`, metres, in (0, 10]. Default 0.5.
    pub near_distance: f64,
    /// Seed of initialisation, split and shuffling.
    pub seed: u64,
}

impl Default for SlConfig {
    fn default() -> Self {
        Self {
            hidden: vec![64, 64],
            epochs: 40,
            batch: 128,
            lr: 1e-3,
            test_fraction: 0.2,
            omega_bins: 21,
            v_bins: 0,
            v_quantile: 0.0,
            joint: false,
            history: false,
            history_frames: 1,
            odometry: false,
            near_weight: 0.0,
            near_distance: 0.5,
            seed: 0,
        }
    }
}

impl SlConfig {
    /// Frames of reading changes fed to the regressor (0 without `history`).
    pub fn frames(&self) -> usize {
        if self.history { self.history_frames } else { 0 }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<(), LearnError> {
        check_hidden(&self.hidden)?;
        check(
            (1..=8).contains(&self.history_frames),
            "history_frames",
            self.history_frames,
            "1..=8",
        )?;
        check(
            (1..=100_000).contains(&self.epochs),
            "epochs",
            self.epochs,
            "1..=100000",
        )?;
        check(
            (1..=65_536).contains(&self.batch),
            "batch",
            self.batch,
            "1..=65536",
        )?;
        check(
            self.lr.is_finite() && self.lr > 0.0 && self.lr <= 1.0,
            "lr",
            self.lr,
            "(0, 1]",
        )?;
        check(
            self.omega_bins == 0 || (3..=255).contains(&self.omega_bins),
            "omega_bins",
            self.omega_bins,
            "0 (regression) or 3..=255",
        )?;
        check(
            self.v_bins == 0 || (3..=255).contains(&self.v_bins),
            "v_bins",
            self.v_bins,
            "0 (regression) or 3..=255",
        )?;
        check(
            (0.0..1.0).contains(&self.v_quantile),
            "v_quantile",
            self.v_quantile,
            "[0, 1)",
        )?;
        check(
            !self.joint || (self.v_bins > 0 && self.omega_bins > 0 && self.v_quantile == 0.0),
            "joint",
            self.joint,
            "false, or true with v_bins and omega_bins > 0 and v_quantile = 0",
        )?;
        check(
            self.near_weight.is_finite() && (0.0..=100.0).contains(&self.near_weight),
            "near_weight",
            self.near_weight,
            "[0, 100]",
        )?;
        check(
            self.near_distance.is_finite()
                && self.near_distance > 0.0
                && self.near_distance <= 10.0,
            "near_distance",
            self.near_distance,
            "(0, 10] m",
        )?;
        check(
            self.test_fraction > 0.0 && self.test_fraction <= 0.9,
            "test_fraction",
            self.test_fraction,
            "(0, 0.9]",
        )
    }
}
