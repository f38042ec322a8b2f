//! Acting on an observation instead of a simulator: a [`RobotPolicy`] deciding for a
//! robot state and the humans it observes (tracked people on a real robot, an observation
//! received from Python), with no `World` of its own.
//!
//! The policies look one step ahead on the humans' next states. In the simulator those
//! come from the humans' own ORCA plan (CrowdNav's `query_env`); here nothing knows the
//! humans' goals, so each human keeps its observed velocity for the step (CrowdNav's
//! `propagate`, what its value policies do without `query_env`, as on a robot). A decision
//! is therefore the simulator's decision exactly when the humans keep their velocities.
//!
//! The scene is checked once ([`ObservedScene::new`], the error naming the field); acting
//! on a checked scene cannot fail.

use crate::policy::{ActContext, Decision, RobotPolicy};
use socnav_sim::{
    EnvConfig, FullState, Human, HumanPlan, NumpyRandom, ObservableState, Obstacles, Vec2, World,
    WorldParams,
};
use std::sync::Arc;

/// Largest coordinate or speed accepted in an observation (metres, m/s): beyond it a
/// value is a unit or sensor error, not a scene.
pub const MAX_OBSERVED_MAGNITUDE: f64 = 1e6;

/// Why an observation cannot be acted on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// A value out of its range; `field` is e.g. `robot.radius` or `humans[2].vx`.
    #[error("{field}: {value} is out of range: allowed {allowed}")]
    Value {
        /// The field, as `robot.<name>` or `humans[i].<name>`.
        field: String,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
}

/// A robot's state and the humans it observes, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct ObservedScene {
    robot: FullState,
    humans: Vec<ObservableState>,
}

const FINITE: &str = "a finite number within 1e6";
const POSITIVE: &str = "a finite number in (0, 1e6]";

fn check(field: impl FnOnce() -> String, value: f64, positive: bool) -> Result<(), SceneError> {
    let ok =
        value.is_finite() && value.abs() <= MAX_OBSERVED_MAGNITUDE && (!positive || value > 0.0);
    if ok {
        Ok(())
    } else {
        Err(SceneError::Value {
            field: field(),
            value,
            allowed: if positive { POSITIVE } else { FINITE },
        })
    }
}

impl ObservedScene {
    /// The scene of `robot` (CrowdNav's FullState: position, velocity, radius, goal,
    /// preferred speed, heading) among `humans` (ObservableState each). Radii and the
    /// preferred speed must be positive, every value finite.
    pub fn new(robot: FullState, humans: Vec<ObservableState>) -> Result<Self, SceneError> {
        let r = &robot;
        for (name, v, positive) in [
            ("px", r.px, false),
            ("py", r.py, false),
            ("vx", r.vx, false),
            ("vy", r.vy, false),
            ("radius", r.radius, true),
            ("gx", r.gx, false),
            ("gy", r.gy, false),
            ("v_pref", r.v_pref, true),
            ("theta", r.theta, false),
        ] {
            check(|| format!("robot.{name}"), v, positive)?;
        }
        for (i, h) in humans.iter().enumerate() {
            for (name, v, positive) in [
                ("px", h.px, false),
                ("py", h.py, false),
                ("vx", h.vx, false),
                ("vy", h.vy, false),
                ("radius", h.radius, true),
            ] {
                check(|| format!("humans[{i}].{name}"), v, positive)?;
            }
        }
        Ok(Self { robot, humans })
    }

    /// The robot's state.
    pub fn robot(&self) -> &FullState {
        &self.robot
    }

    /// The observed humans.
    pub fn humans(&self) -> &[ObservableState] {
        &self.humans
    }
}

/// A robot policy that decides on observed scenes, for worlds of one configuration (its
/// time step, kinematics, reward constants and static obstacles).
pub struct ObservedActor {
    policy: Box<dyn RobotPolicy>,
    params: Arc<WorldParams>,
    obstacles: Arc<Obstacles>,
    human_v_pref: f64,
    rng: NumpyRandom,
    plan: HumanPlan,
}

impl ObservedActor {
    /// `policy` deciding for worlds of `config` (validated; its obstacles must be valid,
    /// as [`EnvConfig::obstacle_set`] checks). A greedy policy never draws from `rng`'s
    /// stream; an exploring one does, from `seed`.
    pub fn new(
        policy: Box<dyn RobotPolicy>,
        config: &EnvConfig,
        seed: u32,
    ) -> Result<Self, socnav_sim::ConfigError> {
        Ok(Self {
            policy,
            params: Arc::new(WorldParams::from_config(config)),
            obstacles: Arc::new(config.obstacle_set()?),
            human_v_pref: config.humans.v_pref,
            rng: NumpyRandom::new(seed),
            plan: HumanPlan::default(),
        })
    }

    /// The policy's name.
    pub fn name(&self) -> &str {
        self.policy.name()
    }

    /// The policy.
    pub fn policy(&self) -> &dyn RobotPolicy {
        self.policy.as_ref()
    }

    /// The decision for `scene`, each human keeping its velocity for the step. Every call
    /// is a fresh decision (the policy is reset first), so calls do not depend on each
    /// other.
    pub fn act(&mut self, scene: &ObservedScene) -> Decision {
        let humans = scene
            .humans
            .iter()
            .map(|h| Human {
                state: FullState {
                    px: h.px,
                    py: h.py,
                    vx: h.vx,
                    vy: h.vy,
                    radius: h.radius,
                    gx: h.px,
                    gy: h.py,
                    v_pref: self.human_v_pref,
                    theta: 0.0,
                },
                policy: socnav_sim::HumanPolicyKind::Orca,
            })
            .collect();
        let world = World::new(
            Arc::clone(&self.params),
            Arc::clone(&self.obstacles),
            scene.robot,
            humans,
        );
        constant_velocity_plan(&scene.humans, self.params.time_step, &mut self.plan);
        self.policy.reset(&world);
        self.policy.act(&mut ActContext {
            world: &world,
            plan: &self.plan,
            rng: &mut self.rng,
        })
    }
}

/// The plan in which every human keeps its velocity for one step of `dt` seconds.
pub fn constant_velocity_plan(humans: &[ObservableState], dt: f64, plan: &mut HumanPlan) {
    plan.velocities.clear();
    plan.velocities
        .extend(humans.iter().map(|h| Vec2::new(h.vx, h.vy)));
    plan.next_states.clear();
    plan.next_states
        .extend(humans.iter().map(|h| ObservableState {
            px: h.px + h.vx * dt,
            py: h.py + h.vy * dt,
            ..*h
        }));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LinearRobot, OrcaRobot};
    use socnav_sim::{Action, CrowdEnv, Phase, ResetOptions};

    fn robot() -> FullState {
        FullState {
            px: 0.0,
            py: -4.0,
            vx: 0.0,
            vy: 0.0,
            radius: 0.3,
            gx: 0.0,
            gy: 4.0,
            v_pref: 1.0,
            theta: std::f64::consts::FRAC_PI_2,
        }
    }

    #[test]
    fn scene_errors_name_the_field_and_range() {
        let mut r = robot();
        r.radius = 0.0;
        let e = ObservedScene::new(r, vec![]).unwrap_err().to_string();
        assert!(e.starts_with("robot.radius: 0"), "{e}");
        assert!(e.contains("(0, 1e6]"), "{e}");
        let h = ObservableState {
            px: 1.0,
            py: f64::NAN,
            vx: 0.0,
            vy: 0.0,
            radius: 0.3,
        };
        let e = ObservedScene::new(robot(), vec![h, h])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("humans[0].py: NaN"), "{e}");
    }

    #[test]
    fn linear_robot_heads_for_the_goal_of_the_observed_robot() {
        let config = EnvConfig::default();
        let mut actor = ObservedActor::new(Box::new(LinearRobot), &config, 0).unwrap();
        let d = actor.act(&ObservedScene::new(robot(), vec![]).unwrap());
        match d.action {
            Action::Holonomic { vx, vy } => {
                assert!(vx.abs() < 1e-12 && (vy - 1.0).abs() < 1e-12, "{vx} {vy}")
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn orca_on_the_observed_scene_equals_orca_in_the_world_it_was_observed_in() {
        // ORCA plans on the humans' current observable states only, so deciding on the
        // observation of a simulated world gives the world's own decision.
        let config = EnvConfig::default();
        let mut env = CrowdEnv::new(config.clone()).unwrap();
        env.reset(ResetOptions {
            phase: Phase::Test,
            case: Some(3),
            multiagent: true,
        })
        .unwrap();
        let make = || OrcaRobot::new(0.0, config.orca.clone(), config.env.time_step);
        let mut actor = ObservedActor::new(Box::new(make()), &config, 0).unwrap();
        let mut rng = NumpyRandom::new(0);
        for _ in 0..20 {
            let world = env.world().clone();
            let scene =
                ObservedScene::new(*world.robot(), world.human_observations().collect()).unwrap();
            let observed = actor.act(&scene).action;
            let mut direct = make();
            let mut w = world.clone();
            let plan = w.plan();
            direct.reset(&w);
            let simulated = direct
                .act(&mut ActContext {
                    world: &w,
                    plan: &plan,
                    rng: &mut rng,
                })
                .action;
            assert_eq!(observed, simulated);
            env.world_mut().step(observed);
        }
    }
}
