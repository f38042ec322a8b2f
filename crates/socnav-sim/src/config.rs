//! The environment configuration: every CrowdNav default (`env.config`), typed, read from
//! TOML and validated once at load.
//!
//! Unknown keys are rejected (`deny_unknown_fields`) so a typo never silently falls back to a
//! default; every out-of-range value is reported with its dotted field name and the allowed
//! range. A validated [`EnvConfig`] is what the hot loop trusts: nothing is re-checked there.

use crate::error::ConfigError;
use crate::geometry::Vec2;
use crate::obstacles::Obstacles;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The whole environment configuration. `EnvConfig::default()` is CrowdNav's `env.config`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Episode timing, case counts and attribute randomisation.
    pub env: EnvSection,
    /// Scalar reward constants (CrowdNav's `[reward]`).
    pub reward: RewardSection,
    /// Scenario selection and geometry (CrowdNav's `[sim]`).
    pub sim: SimSection,
    /// Human agents (CrowdNav's `[humans]`).
    pub humans: HumansSection,
    /// The robot body (CrowdNav's `[robot]`).
    pub robot: RobotSection,
    /// ORCA parameters shared by the ORCA humans and the ORCA robot baseline.
    pub orca: OrcaSection,
    /// Static polygon obstacles (none in CrowdNav's scenarios).
    pub obstacles: Vec<ObstacleConfig>,
}

/// `[env]`: episode timing and case bookkeeping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvSection {
    /// Seconds per step. CrowdNav: 0.25.
    pub time_step: f64,
    /// Episode time limit in seconds; the episode times out once `time >= time_limit - 1`
    /// (CrowdNav's check, hence at most 97 steps with the defaults). CrowdNav: 25.
    pub time_limit: f64,
    /// Number of validation cases (seeds 0..val_size). CrowdNav: 100.
    pub val_size: u32,
    /// Number of test cases (seeds 1000..1000+test_size). CrowdNav: 500.
    pub test_size: u32,
    /// Draw each human's v_pref ~ U(0.5, 1.5) and radius ~ U(0.3, 0.5). CrowdNav: false.
    pub randomize_attributes: bool,
    /// Rejection-sampling budget per human before a scene is declared infeasible
    /// (socnav's guard; CrowdNav loops forever). Default 1,000,000 (a few tens of ms;
    /// some of CrowdNav's 20-human test cases need more than 10,000).
    pub max_sampling_attempts: u32,
    /// When a *training* case cannot be sampled within the budget, go on to the next
    /// training case instead of failing (counted: `CrowdEnv::skipped_train_cases`).
    /// Validation and test cases are fixed benchmarks and always fail loudly. Default true:
    /// CrowdNav hangs on such a case, and with circle crossing at 20 humans (radius 4)
    /// some of the first thousand training seeds have no room for every human.
    pub skip_infeasible_train_cases: bool,
}

impl Default for EnvSection {
    fn default() -> Self {
        Self {
            time_step: 0.25,
            time_limit: 25.0,
            val_size: 100,
            test_size: 500,
            randomize_attributes: false,
            max_sampling_attempts: 1_000_000,
            skip_infeasible_train_cases: true,
        }
    }
}

/// `[reward]`: CrowdNav's scalar reward constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardSection {
    /// Reward on reaching the goal. CrowdNav: 1.
    pub success_reward: f64,
    /// Reward on collision (negative). CrowdNav: -0.25.
    pub collision_penalty: f64,
    /// Gap below which the robot is "in danger" (discomfort). CrowdNav: 0.2 m.
    pub discomfort_dist: f64,
    /// Danger reward = (d_min - discomfort_dist) * factor * time_step. CrowdNav: 0.5.
    pub discomfort_penalty_factor: f64,
}

impl Default for RewardSection {
    fn default() -> Self {
        Self {
            success_reward: 1.0,
            collision_penalty: -0.25,
            discomfort_dist: 0.2,
            discomfort_penalty_factor: 0.5,
        }
    }
}

/// Where humans start and go.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScenarioKind {
    /// Humans on a circle of `circle_radius`, goal opposite (with noise).
    CircleCrossing,
    /// Humans start on one side of a square and cross to the other.
    SquareCrossing,
    /// CrowdNav's mixture: 20 % static crowds, else 1–5 humans, 2 circle + rest square.
    Mixed,
}

impl ScenarioKind {
    /// Every scenario.
    pub const ALL: [ScenarioKind; 3] = [
        ScenarioKind::CircleCrossing,
        ScenarioKind::SquareCrossing,
        ScenarioKind::Mixed,
    ];

    /// The snake_case name used in configs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioKind::CircleCrossing => "circle_crossing",
            ScenarioKind::SquareCrossing => "square_crossing",
            ScenarioKind::Mixed => "mixed",
        }
    }
}
crate::impl_from_name!(ScenarioKind, "scenario");

/// `[sim]`: scenario rules.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSection {
    /// Scenario of training and validation episodes. CrowdNav: circle_crossing.
    pub train_val_sim: ScenarioKind,
    /// Scenario of test episodes. CrowdNav: circle_crossing.
    pub test_sim: ScenarioKind,
    /// Side of the square_crossing square, metres. CrowdNav: 10.
    pub square_width: f64,
    /// Radius of the circle_crossing circle, metres; the robot starts at (0, -r). CrowdNav: 4.
    pub circle_radius: f64,
    /// Number of humans. CrowdNav: 5.
    pub human_num: u32,
}

impl Default for SimSection {
    fn default() -> Self {
        Self {
            train_val_sim: ScenarioKind::CircleCrossing,
            test_sim: ScenarioKind::CircleCrossing,
            square_width: 10.0,
            circle_radius: 4.0,
            human_num: 5,
        }
    }
}

/// How a human picks its velocity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HumanPolicyKind {
    /// ORCA (RVO2 semantics) towards the goal, avoiding the other humans (and a visible robot).
    Orca,
    /// Straight at the goal at v_pref, avoiding nobody (CrowdNav's `linear`).
    Linear,
    /// Never moves.
    Static,
}

impl HumanPolicyKind {
    /// Every human model.
    pub const ALL: [HumanPolicyKind; 3] = [
        HumanPolicyKind::Orca,
        HumanPolicyKind::Linear,
        HumanPolicyKind::Static,
    ];

    /// The config / serde name (`orca`, `linear`, `static`).
    pub fn name(self) -> &'static str {
        match self {
            HumanPolicyKind::Orca => "orca",
            HumanPolicyKind::Linear => "linear",
            HumanPolicyKind::Static => "static",
        }
    }
}
crate::impl_from_name!(HumanPolicyKind, "human policy");

/// `[humans]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HumansSection {
    /// Whether the robot observes humans (always true in CrowdNav).
    pub visible: bool,
    /// Human motion model. CrowdNav: orca.
    pub policy: HumanPolicyKind,
    /// Body radius, metres. CrowdNav: 0.3.
    pub radius: f64,
    /// Preferred speed, m/s. CrowdNav: 1.
    pub v_pref: f64,
}

impl Default for HumansSection {
    fn default() -> Self {
        Self {
            visible: true,
            policy: HumanPolicyKind::Orca,
            radius: 0.3,
            v_pref: 1.0,
        }
    }
}

/// Robot motion model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kinematics {
    /// Any velocity up to v_pref, instantly (CrowdNav's default).
    Holonomic,
    /// Turn by `r` then drive at speed `v` along the new heading.
    Unicycle,
}

impl Kinematics {
    /// Both kinematics.
    pub const ALL: [Kinematics; 2] = [Kinematics::Holonomic, Kinematics::Unicycle];

    /// The config / serde name (`holonomic`, `unicycle`).
    pub fn name(self) -> &'static str {
        match self {
            Kinematics::Holonomic => "holonomic",
            Kinematics::Unicycle => "unicycle",
        }
    }
}
crate::impl_from_name!(Kinematics, "kinematics");

/// `[robot]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSection {
    /// Whether humans see (and avoid) the robot. CrowdNav: false (invisible robot).
    pub visible: bool,
    /// Body radius, metres. CrowdNav: 0.3.
    pub radius: f64,
    /// Preferred (maximum) speed, m/s. CrowdNav: 1.
    pub v_pref: f64,
    /// Motion model. CrowdNav: holonomic.
    pub kinematics: Kinematics,
    /// Largest heading change per step of a unicycle robot, radians. CrowdNav's unicycle
    /// action space spans [-pi/4, pi/4].
    pub max_rotation: f64,
}

impl Default for RobotSection {
    fn default() -> Self {
        Self {
            visible: false,
            radius: 0.3,
            v_pref: 1.0,
            kinematics: Kinematics::Holonomic,
            max_rotation: std::f64::consts::FRAC_PI_4,
        }
    }
}

/// `[orca]`: the ORCA parameters CrowdNav hard-codes in its ORCA policy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OrcaSection {
    /// Neighbour search radius, metres. CrowdNav: 10.
    pub neighbor_dist: f64,
    /// At most this many agent neighbours. CrowdNav: 10.
    pub max_neighbors: u32,
    /// Agent–agent horizon, seconds. CrowdNav: 5.
    pub time_horizon: f64,
    /// Agent–obstacle horizon, seconds. CrowdNav: 5.
    pub time_horizon_obst: f64,
    /// Added to every radius inside the solver, metres. CrowdNav: 0.01.
    pub radius_margin: f64,
    /// Speed assumed for the other agents in each solve, m/s. CrowdNav: 1.
    pub others_max_speed: f64,
}

impl OrcaSection {
    /// The solver parameters of one agent: its body `radius` plus `radius_margin` plus
    /// `extra` (a safety space), as CrowdNav hands them to RVO2 (sum in f64, then float32).
    pub fn agent_params(
        &self,
        radius: f64,
        extra: f64,
        max_speed: f64,
    ) -> socnav_orca::AgentParams {
        socnav_orca::AgentParams {
            neighbor_dist: self.neighbor_dist as f32,
            max_neighbors: self.max_neighbors as usize,
            time_horizon: self.time_horizon as f32,
            time_horizon_obst: self.time_horizon_obst as f32,
            radius: (radius + self.radius_margin + extra) as f32,
            max_speed: max_speed as f32,
        }
    }
}

impl Default for OrcaSection {
    fn default() -> Self {
        Self {
            neighbor_dist: 10.0,
            max_neighbors: 10,
            time_horizon: 5.0,
            time_horizon_obst: 5.0,
            radius_margin: 0.01,
            others_max_speed: 1.0,
        }
    }
}

/// One static polygon obstacle, vertices counter-clockwise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleConfig {
    /// Vertices `[x, y]` in metres, counter-clockwise, implicitly closed.
    pub vertices: Vec<[f64; 2]>,
}

impl EnvConfig {
    /// The obstacles as a validated set (the error names `obstacles[i].vertices`).
    pub fn obstacle_set(&self) -> Result<Obstacles, ConfigError> {
        Obstacles::new(self.obstacles.iter().map(|o| o.points()).collect())
    }
}

impl ObstacleConfig {
    /// The vertices as vectors.
    pub fn points(&self) -> Vec<Vec2> {
        self.vertices
            .iter()
            .map(|v| Vec2::new(v[0], v[1]))
            .collect()
    }
}

fn check(
    ok: bool,
    field: &str,
    value: impl std::fmt::Display,
    allowed: &str,
) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange {
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        })
    }
}

pub use crate::limits::{MAX_HORIZON, MAX_LENGTH, MAX_REWARD, MAX_SPEED};

/// A length in `[0, MAX_LENGTH]` (`(0, MAX_LENGTH]` when `strict`).
fn length(v: f64, field: &str, strict: bool) -> Result<(), ConfigError> {
    let low_ok = if strict { v > 0.0 } else { v >= 0.0 };
    check(
        v.is_finite() && low_ok && v <= MAX_LENGTH,
        field,
        v,
        if strict {
            "a number in (0, 1e4] m"
        } else {
            "a number in [0, 1e4] m"
        },
    )
}

/// A speed in `[0, MAX_SPEED]` (`(0, MAX_SPEED]` when `strict`).
fn speed(v: f64, field: &str, strict: bool) -> Result<(), ConfigError> {
    let low_ok = if strict { v > 0.0 } else { v >= 0.0 };
    check(
        v.is_finite() && low_ok && v <= MAX_SPEED,
        field,
        v,
        if strict {
            "a number in (0, 100] m/s"
        } else {
            "a number in [0, 100] m/s"
        },
    )
}

/// A reward term of magnitude at most [`MAX_REWARD`].
fn magnitude(v: f64, field: &str) -> Result<(), ConfigError> {
    check(
        v.is_finite() && v.abs() <= MAX_REWARD,
        field,
        v,
        "a number in [-1e6, 1e6]",
    )
}

impl EnvConfig {
    /// Parses TOML text and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let config: EnvConfig = toml::from_str(text).map_err(|e| ConfigError::Parse {
            message: crate::error::shorten_message(&e.to_string()),
        })?;
        config.validate()?;
        Ok(config)
    }

    /// Reads, parses and validates a TOML file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = crate::error::read_config_text(path)?;
        Self::from_toml_str(&text).map_err(|e| e.in_file(path))
    }

    /// The TOML text of this configuration (every field, defaults included).
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# unserialisable config: {e}\n"))
    }

    /// Checks every value against its allowed range; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let e = &self.env;
        check(
            e.time_step.is_finite() && e.time_step > 0.0 && e.time_step <= 10.0,
            "env.time_step",
            e.time_step,
            "a number in (0, 10] s",
        )?;
        check(
            e.time_limit.is_finite() && e.time_limit > 1.0 + e.time_step,
            "env.time_limit",
            e.time_limit,
            "a finite number > 1 + env.time_step (the episode ends at time_limit - 1)",
        )?;
        check(
            e.time_limit / e.time_step <= 1e6,
            "env.time_limit",
            e.time_limit,
            "at most 1e6 steps of env.time_step",
        )?;
        check(
            e.val_size >= 1 && e.val_size <= 1000,
            "env.val_size",
            e.val_size,
            "1..=1000 (validation seeds 0..val_size must stay below the test offset 1000)",
        )?;
        check(
            e.test_size >= 1 && e.test_size <= 1000,
            "env.test_size",
            e.test_size,
            "1..=1000 (test seeds 1000..1000+test_size must stay below the train offset 2000)",
        )?;
        check(
            e.max_sampling_attempts >= 1,
            "env.max_sampling_attempts",
            e.max_sampling_attempts,
            ">= 1",
        )?;

        let r = &self.reward;
        magnitude(r.success_reward, "reward.success_reward")?;
        magnitude(r.collision_penalty, "reward.collision_penalty")?;
        length(r.discomfort_dist, "reward.discomfort_dist", false)?;
        check(
            r.discomfort_penalty_factor.is_finite()
                && (0.0..=MAX_REWARD).contains(&r.discomfort_penalty_factor),
            "reward.discomfort_penalty_factor",
            r.discomfort_penalty_factor,
            "a number in [0, 1e6]",
        )?;

        let s = &self.sim;
        length(s.square_width, "sim.square_width", true)?;
        length(s.circle_radius, "sim.circle_radius", true)?;
        check(
            s.human_num <= 1000,
            "sim.human_num",
            s.human_num,
            "0..=1000",
        )?;

        let h = &self.humans;
        length(h.radius, "humans.radius", true)?;
        if h.policy == HumanPolicyKind::Static {
            speed(h.v_pref, "humans.v_pref", false)?;
        } else {
            check(
                h.v_pref.is_finite() && h.v_pref > 0.0 && h.v_pref <= MAX_SPEED,
                "humans.v_pref",
                h.v_pref,
                "a number in (0, 100] m/s for moving humans (humans.policy = \"static\" \
                 for a crowd that stands still)",
            )?;
        }

        let rb = &self.robot;
        length(rb.radius, "robot.radius", true)?;
        speed(rb.v_pref, "robot.v_pref", true)?;
        check(
            rb.max_rotation.is_finite()
                && rb.max_rotation > 0.0
                && rb.max_rotation <= std::f64::consts::PI,
            "robot.max_rotation",
            rb.max_rotation,
            "a number in (0, pi]",
        )?;

        let o = &self.orca;
        check(
            o.neighbor_dist.is_finite() && o.neighbor_dist > 0.0 && o.neighbor_dist <= MAX_LENGTH,
            "orca.neighbor_dist",
            o.neighbor_dist,
            "a number in (0, 1e4] m (at 0 no human sees another: use humans.policy = \
             \"linear\" for humans that avoid nobody)",
        )?;
        check(
            (1..=1000).contains(&o.max_neighbors),
            "orca.max_neighbors",
            o.max_neighbors,
            "1..=1000 (at 0 no human avoids another: use humans.policy = \"linear\" for \
             humans that avoid nobody)",
        )?;
        check(
            o.time_horizon.is_finite() && o.time_horizon > 0.0 && o.time_horizon <= MAX_HORIZON,
            "orca.time_horizon",
            o.time_horizon,
            "a number in (0, 1e4] s",
        )?;
        check(
            o.time_horizon_obst.is_finite()
                && o.time_horizon_obst > 0.0
                && o.time_horizon_obst <= MAX_HORIZON,
            "orca.time_horizon_obst",
            o.time_horizon_obst,
            "a number in (0, 1e4] s",
        )?;
        length(o.radius_margin, "orca.radius_margin", false)?;
        speed(o.others_max_speed, "orca.others_max_speed", false)?;

        self.obstacle_set()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_crowdnav_and_valid() {
        let c = EnvConfig::default();
        c.validate().unwrap();
        assert_eq!(c.env.time_step, 0.25);
        assert_eq!(c.env.time_limit, 25.0);
        assert_eq!(c.reward.collision_penalty, -0.25);
        assert_eq!(c.sim.human_num, 5);
        assert!(!c.robot.visible);
    }

    #[test]
    fn toml_round_trip_keeps_every_field() {
        let c = EnvConfig::default();
        let back = EnvConfig::from_toml_str(&c.to_toml_string()).unwrap();
        assert_eq!(c, back);
    }

    #[test]
    fn unknown_key_is_rejected_with_its_name() {
        let err = EnvConfig::from_toml_str("[env]\ntime_stepp = 0.1\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("time_stepp"), "{err}");
    }

    #[test]
    fn out_of_range_value_names_field_and_range() {
        let err = EnvConfig::from_toml_str("[env]\ntime_step = -1.0\n")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("env.time_step") && err.contains("(0, 10] s"),
            "{err}"
        );
    }
}
