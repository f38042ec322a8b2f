//! Proximity sensors: rays fanned from the robot at fixed angles to its heading, each
//! reading the distance to the first static or dynamic obstacle, clipped at the range.
//!
//! The paper's exception is built in: a ray that points at the goal (within
//! [`SensorLayout::goal_cone`]) and hits something *beyond* the goal reads its full range,
//! so a wall behind the goal never repels the robot from it.
//!
//! [`SensorProfile`] maps raw hardware readings (the paper's AmigoBot sonar: up to 4820)
//! to the simulated scale (the paper's game: [1, 20]) and combines a left and a right sweep
//! into one reading.

use serde::{Deserialize, Serialize};

/// Where the rays point and how far they see.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorLayout {
    /// Ray angles relative to the heading, radians (positive: left).
    pub angles: Vec<f64>,
    /// Maximum range, metres; readings are clipped here.
    pub range: f64,
    /// Half-angle of the cone around the goal direction inside which an obstacle beyond
    /// the goal is ignored, radians.
    pub goal_cone: f64,
    /// Width of the sector each sensor sweeps, radians (0: a single ray). A sweeping
    /// sensor reads the nearest hit over its sector, as the paper's sonars do.
    #[serde(default)]
    pub sweep: f64,
    /// Rays cast across each sensor's sector (1 with `sweep = 0`).
    #[serde(default = "one_ray")]
    pub sweep_rays: usize,
}

fn one_ray() -> usize {
    1
}

impl SensorLayout {
    /// Three sensors fanned ahead (-45, 0, +45 degrees), each sweeping 45 degrees with 5
    /// rays (together -67.5..67.5 degrees), 3 m: the paper's RL robot.
    pub fn front3() -> Self {
        let q = std::f64::consts::FRAC_PI_4;
        Self {
            angles: vec![q, 0.0, -q],
            range: 3.0,
            goal_cone: 0.35,
            sweep: q,
            sweep_rays: 5,
        }
    }

    /// Six sensors in six directions (every 60 degrees from straight ahead), each sweeping
    /// its 60 degrees with 5 rays (together all around), 3 m: the paper's supervised robot.
    pub fn around6() -> Self {
        Self::ring(6, 5)
    }

    /// `n` sensors evenly around the robot (the first straight ahead), each sweeping its
    /// share of the circle with `sweep_rays` rays, 3 m.
    fn ring(n: usize, sweep_rays: usize) -> Self {
        let s = std::f64::consts::TAU / n as f64;
        Self {
            angles: (0..n)
                .map(|i| i as f64 * s)
                .map(crate::diff_drive::wrap_angle)
                .collect(),
            range: 3.0,
            goal_cone: 0.35,
            sweep: s,
            sweep_rays,
        }
    }

    /// Six sensors fanned ahead (+-20, +-60, +-100 degrees), each sweeping 40 degrees with
    /// 5 rays (together -120..120 degrees), 3 m. The paper's "6 sensors in six
    /// directions" with two sensors straddling the heading, so the robot can tell on which
    /// side of its path an obstacle lies (with [`SensorLayout::around6`] one sensor covers
    /// the whole front).
    pub fn fan6() -> Self {
        let d = std::f64::consts::PI / 180.0;
        Self {
            angles: vec![
                100.0 * d,
                60.0 * d,
                20.0 * d,
                -20.0 * d,
                -60.0 * d,
                -100.0 * d,
            ],
            range: 3.0,
            goal_cone: 0.35,
            sweep: 40.0 * d,
            sweep_rays: 5,
        }
    }

    /// Twelve sensors fanned ahead (every 20 degrees from +-10 to +-110), each sweeping its
    /// 20 degrees with 3 rays (together -120..120 degrees, as [`SensorLayout::fan6`]), 3 m:
    /// twice fan6's bearing resolution, so an obstacle crossing in front moves from sensor
    /// to sensor while one on a collision course stays in its sector (the supervised
    /// regressor did not drive better with it; docs/goal-seeking.md).
    pub fn fan12() -> Self {
        let d = std::f64::consts::PI / 180.0;
        Self {
            angles: (0..12).map(|k| (110.0 - 20.0 * k as f64) * d).collect(),
            range: 3.0,
            goal_cone: 0.35,
            sweep: 20.0 * d,
            sweep_rays: 3,
        }
    }

    /// Twelve sensors all around (every 30 degrees from straight ahead), each sweeping its
    /// 30 degrees with 4 rays, 3 m: a ring with no blind side, for controllers that must
    /// also see what comes from the side and from behind.
    pub fn ring12() -> Self {
        Self::ring(12, 4)
    }

    /// Ray offsets of one sensor's sweep relative to its angle.
    pub fn sweep_offsets(&self) -> Vec<f64> {
        let n = self.sweep_rays.max(1);
        if n == 1 || self.sweep == 0.0 {
            return vec![0.0];
        }
        (0..n)
            .map(|k| -self.sweep / 2.0 + self.sweep * k as f64 / (n - 1) as f64)
            .collect()
    }

    /// The names [`SensorLayout::preset`] knows, in the order errors list them.
    pub const PRESET_NAMES: [&'static str; 5] = ["front3", "around6", "fan6", "fan12", "ring12"];

    /// A named preset: `front3`, `around6`, `fan6`, `fan12` or `ring12`.
    /// ([`LayoutPreset`](crate::LayoutPreset) by name).
    pub fn preset(name: &str) -> Option<Self> {
        name.parse::<crate::LayoutPreset>()
            .ok()
            .map(crate::LayoutPreset::layout)
    }

    /// Checks the layout: 1..=64 finite angles, range in (0, 100], goal_cone in [0, pi].
    pub fn validate(&self) -> Result<(), String> {
        if self.angles.is_empty()
            || self.angles.len() > 64
            || self.angles.iter().any(|a| !a.is_finite())
        {
            return Err(format!(
                "sensor angles: {} values, allowed 1..=64 finite radians",
                self.angles.len()
            ));
        }
        if !(self.range.is_finite() && self.range > 0.0 && self.range <= 100.0) {
            return Err(format!(
                "sensor range {}: allowed (0, 100] metres",
                self.range
            ));
        }
        if !(0.0..=std::f64::consts::TAU).contains(&self.sweep)
            || !(1..=64).contains(&self.sweep_rays)
        {
            return Err(format!(
                "sensor sweep {} with {} rays: allowed [0, 2 pi] radians and 1..=64 rays",
                self.sweep, self.sweep_rays
            ));
        }
        if !(0.0..=std::f64::consts::PI).contains(&self.goal_cone) {
            return Err(format!(
                "sensor goal_cone {}: allowed [0, pi] radians",
                self.goal_cone
            ));
        }
        Ok(())
    }

    /// Applies range clipping and the beyond-the-goal exception to a raw hit distance.
    /// `ray_to_goal` is the angle between the ray and the goal direction.
    pub fn reading(&self, hit: f64, goal_distance: f64, ray_to_goal: f64) -> f64 {
        let d = hit.clamp(0.0, self.range);
        if ray_to_goal.abs() <= self.goal_cone && d > goal_distance {
            self.range
        } else {
            d
        }
    }
}

/// A linear map from raw hardware readings to the simulated scale.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorProfile {
    /// Raw reading that means "nothing within range" (the AmigoBot's 4820).
    pub raw_max: f64,
    /// Simulated reading at raw 0.
    pub sim_min: f64,
    /// Simulated reading at `raw_max`.
    pub sim_max: f64,
}

impl SensorProfile {
    /// The paper's robot: raw 0..4820 to the game's 1..20.
    pub const AMIGOBOT: SensorProfile = SensorProfile {
        raw_max: 4820.0,
        sim_min: 1.0,
        sim_max: 20.0,
    };

    /// The simulated reading of a raw value (clipped to `[0, raw_max]` first).
    pub fn to_sim(&self, raw: f64) -> f64 {
        let f = if raw.is_nan() {
            1.0
        } else {
            (raw / self.raw_max).clamp(0.0, 1.0)
        };
        self.sim_min + f * (self.sim_max - self.sim_min)
    }

    /// The normalised reading in [0, 1] the networks see.
    pub fn to_normalised(&self, raw: f64) -> f64 {
        (self.to_sim(raw) - self.sim_min) / (self.sim_max - self.sim_min)
    }

    /// One reading from a left and a right sweep (their mean, as on the paper's robot).
    pub fn combine_sweeps(&self, left_raw: f64, right_raw: f64) -> f64 {
        self.to_sim(0.5 * (left_raw + right_raw))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn amigobot_profile_maps_raw_range_onto_game_scale() {
        let p = SensorProfile::AMIGOBOT;
        assert_eq!(p.to_sim(0.0), 1.0);
        assert_eq!(p.to_sim(4820.0), 20.0);
        assert_eq!(p.to_sim(99999.0), 20.0);
        assert!((p.to_sim(2410.0) - 10.5).abs() < 1e-12);
        assert!((p.combine_sweeps(0.0, 4820.0) - 10.5).abs() < 1e-12);
        assert!((p.to_normalised(2410.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn obstacle_beyond_goal_in_goal_direction_reads_full_range() {
        let l = SensorLayout::front3();
        assert_eq!(l.reading(2.0, 1.0, 0.1), 3.0);
        // In front of the goal it still counts; off the goal direction too.
        assert_eq!(l.reading(0.5, 1.0, 0.1), 0.5);
        assert_eq!(l.reading(2.0, 1.0, 1.0), 2.0);
    }

    #[test]
    fn presets_have_paper_sensor_counts() {
        assert_eq!(SensorLayout::front3().angles.len(), 3);
        assert_eq!(SensorLayout::around6().angles.len(), 6);
        assert_eq!(SensorLayout::fan6().angles.len(), 6);
        assert_eq!(SensorLayout::ring12().angles.len(), 12);
        assert!(SensorLayout::preset("nope").is_none());
        for name in SensorLayout::PRESET_NAMES {
            assert!(SensorLayout::preset(name).is_some(), "{name}");
        }
    }

    #[test]
    fn fan12_tiles_fan6s_field_of_view_at_twice_the_resolution() {
        let (f6, f12) = (SensorLayout::fan6(), SensorLayout::fan12());
        assert!(f12.validate().is_ok());
        assert_eq!(SensorLayout::preset("fan12"), Some(f12.clone()));
        let edges = |l: &SensorLayout| {
            let lo = l.angles.iter().copied().fold(f64::INFINITY, f64::min) - l.sweep / 2.0;
            let hi = l.angles.iter().copied().fold(f64::NEG_INFINITY, f64::max) + l.sweep / 2.0;
            (lo, hi)
        };
        let ((a, b), (c, d)) = (edges(&f6), edges(&f12));
        assert!((a - c).abs() < 1e-12 && (b - d).abs() < 1e-12);
        assert!((f12.sweep * 2.0 - f6.sweep).abs() < 1e-12);
        // Neighbouring sectors touch: no gap, no overlap.
        for w in f12.angles.windows(2) {
            assert!((w[0] - w[1] - f12.sweep).abs() < 1e-12);
        }
    }
}
