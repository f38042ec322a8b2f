//! Actions at the environment boundary: [`EnvAction`] (one world's action, as a binding
//! receives it), [`ActionBatch`] (a vector env's actions, borrowed from the caller's
//! buffer), and CrowdNav's robot action spaces ([`CrowdActions`]): `Discrete(81)` over
//! socnav-policy's CrowdNav action set, or a continuous `Box(2)`.
//!
//! A continuous command is clipped, never refused, once finite: holonomic `(vx, vy)` is
//! scaled down to speed `v_pref` keeping its direction (CrowdNav++'s `clip_action`);
//! unicycle `(v, rotation)` is clamped to `[0, v_pref] x [-max_rotation, max_rotation]`, the
//! span of CrowdNav's discrete unicycle set (which never reverses).

use crate::error::EnvError;
use crate::space::{BoxSpace, Space};
use serde::{Deserialize, Serialize};
use socnav_policy::action_space;
use socnav_sim::{Action, EnvConfig, Kinematics};

/// One world's action.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EnvAction {
    /// An index into a discrete action space.
    Discrete(usize),
    /// A continuous two-component command.
    Continuous([f64; 2]),
}

impl EnvAction {
    fn kind(&self) -> &'static str {
        match self {
            EnvAction::Discrete(_) => "discrete",
            EnvAction::Continuous(_) => "continuous",
        }
    }
}

/// The actions of every world of a vector env, borrowed from the caller's buffer.
#[derive(Clone, Copy, Debug)]
pub enum ActionBatch<'a> {
    /// One index per world (NumPy int64).
    Discrete(&'a [i64]),
    /// Two values per world, world-major (NumPy float32 of shape `(n, 2)`).
    Continuous(&'a [f32]),
}

impl ActionBatch<'_> {
    /// Checks the batch for `n` worlds against `space` (lengths, ranges, finiteness).
    pub fn validate(&self, n: usize, space: &Space) -> Result<(), EnvError> {
        match (self, space) {
            (ActionBatch::Discrete(a), Space::Discrete { n: choices }) => {
                crate::error::check_len("actions", n, a.len())?;
                match a.iter().find(|&&i| !space.contains_index(i)) {
                    Some(&index) => Err(EnvError::ActionOutOfRange { index, n: *choices }),
                    None => Ok(()),
                }
            }
            (ActionBatch::Continuous(a), Space::Box(_)) => {
                crate::error::check_len("actions", 2 * n, a.len())?;
                match a.chunks_exact(2).find(|c| !c.iter().all(|v| v.is_finite())) {
                    Some(c) => Err(EnvError::ActionNotFinite {
                        values: [c[0] as f64, c[1] as f64],
                    }),
                    None => Ok(()),
                }
            }
            (ActionBatch::Discrete(_), _) => Err(EnvError::ActionKind {
                expected: "continuous",
                got: "discrete",
            }),
            (ActionBatch::Continuous(_), _) => Err(EnvError::ActionKind {
                expected: "discrete",
                got: "continuous",
            }),
        }
    }

    /// World `i`'s action (after [`ActionBatch::validate`]).
    pub fn get(&self, i: usize) -> EnvAction {
        match self {
            ActionBatch::Discrete(a) => EnvAction::Discrete(a[i] as usize),
            ActionBatch::Continuous(a) => {
                EnvAction::Continuous([a[2 * i] as f64, a[2 * i + 1] as f64])
            }
        }
    }
}

/// Which action space a [`CrowdNavEnv`](crate::CrowdNavEnv) declares.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionKind {
    /// `Discrete(81)`: CrowdNav's action set for the configured kinematics (index 0 stops).
    #[default]
    Discrete,
    /// `Box(2)`: holonomic `(vx, vy)` m/s, or unicycle `(v m/s, rotation rad)`.
    Continuous,
}

socnav_sim::impl_from_name!(ActionKind, "action");

impl ActionKind {
    /// Both action spaces.
    pub const ALL: [ActionKind; 2] = [ActionKind::Discrete, ActionKind::Continuous];

    /// Lower-case name (`discrete`, `continuous`).
    pub fn name(self) -> &'static str {
        match self {
            ActionKind::Discrete => "discrete",
            ActionKind::Continuous => "continuous",
        }
    }
}

/// CrowdNav's robot actions for one configuration: the discrete set and the clipping of
/// continuous commands.
#[derive(Clone, Debug)]
pub struct CrowdActions {
    kind: ActionKind,
    kinematics: Kinematics,
    v_pref: f64,
    max_rotation: f64,
    set: Vec<Action>,
    space: Space,
}

impl CrowdActions {
    /// The actions of a validated configuration.
    pub fn new(kind: ActionKind, config: &EnvConfig) -> Self {
        let (v_pref, max_rotation) = (config.robot.v_pref, config.robot.max_rotation);
        let kinematics = config.robot.kinematics;
        let set = match kinematics {
            Kinematics::Holonomic => action_space::holonomic(v_pref),
            Kinematics::Unicycle => action_space::unicycle(v_pref, max_rotation),
        };
        let (v, r) = (v_pref as f32, max_rotation as f32);
        let space = match (kind, kinematics) {
            (ActionKind::Discrete, _) => Space::Discrete { n: set.len() },
            (ActionKind::Continuous, Kinematics::Holonomic) => {
                Space::Box(BoxSpace::uniform(-v, v, &[2]))
            }
            (ActionKind::Continuous, Kinematics::Unicycle) => Space::Box(BoxSpace {
                low: vec![0.0, -r],
                high: vec![v, r],
                shape: vec![2],
            }),
        };
        Self {
            kind,
            kinematics,
            v_pref,
            max_rotation,
            set,
            space,
        }
    }

    /// The declared action space.
    pub fn space(&self) -> &Space {
        &self.space
    }

    /// CrowdNav's discrete set (81 actions, index 0 stops), also used by the look-ahead
    /// whatever the declared space.
    pub fn discrete_set(&self) -> &[Action] {
        &self.set
    }

    /// Checks that `a` belongs to the declared space (a continuous command only needs to
    /// be finite: it is clipped).
    pub fn check(&self, a: EnvAction) -> Result<(), EnvError> {
        match (self.kind, a) {
            (ActionKind::Discrete, EnvAction::Discrete(i)) if i < self.set.len() => Ok(()),
            (ActionKind::Discrete, EnvAction::Discrete(i)) => Err(EnvError::ActionOutOfRange {
                index: i64::try_from(i).unwrap_or(i64::MAX),
                n: self.set.len(),
            }),
            (ActionKind::Continuous, EnvAction::Continuous(v))
                if v.iter().all(|x| x.is_finite()) =>
            {
                Ok(())
            }
            (ActionKind::Continuous, EnvAction::Continuous(values)) => {
                Err(EnvError::ActionNotFinite { values })
            }
            (ActionKind::Discrete, other) => Err(EnvError::ActionKind {
                expected: "discrete",
                got: other.kind(),
            }),
            (ActionKind::Continuous, other) => Err(EnvError::ActionKind {
                expected: "continuous",
                got: other.kind(),
            }),
        }
    }

    /// The simulator command of a checked action (continuous commands clipped).
    pub fn resolve(&self, a: EnvAction) -> Action {
        match a {
            EnvAction::Discrete(i) => self.set[i],
            EnvAction::Continuous([a, b]) => match self.kinematics {
                Kinematics::Holonomic => {
                    let speed = (a * a + b * b).sqrt();
                    if speed > self.v_pref {
                        let k = self.v_pref / speed;
                        Action::Holonomic {
                            vx: a * k,
                            vy: b * k,
                        }
                    } else {
                        Action::Holonomic { vx: a, vy: b }
                    }
                }
                Kinematics::Unicycle => Action::Unicycle {
                    v: a.clamp(0.0, self.v_pref),
                    r: b.clamp(-self.max_rotation, self.max_rotation),
                },
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn continuous_holonomic_commands_are_scaled_to_v_pref_keeping_direction() {
        let a = CrowdActions::new(ActionKind::Continuous, &EnvConfig::default());
        match a.resolve(EnvAction::Continuous([3.0, 4.0])) {
            Action::Holonomic { vx, vy } => {
                assert!((vx - 0.6).abs() < 1e-12 && (vy - 0.8).abs() < 1e-12)
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(
            a.resolve(EnvAction::Continuous([0.1, -0.2])),
            Action::Holonomic { vx: 0.1, vy: -0.2 }
        );
        assert!(a.check(EnvAction::Continuous([f64::NAN, 0.0])).is_err());
        assert!(a.check(EnvAction::Discrete(0)).is_err());
    }

    #[test]
    fn continuous_unicycle_commands_are_clamped_to_the_discrete_sets_span() {
        let mut c = EnvConfig::default();
        c.robot.kinematics = Kinematics::Unicycle;
        let a = CrowdActions::new(ActionKind::Continuous, &c);
        let r = c.robot.max_rotation;
        assert_eq!(
            a.resolve(EnvAction::Continuous([-1.0, 9.0])),
            Action::Unicycle { v: 0.0, r }
        );
        let d = CrowdActions::new(ActionKind::Discrete, &c);
        assert_eq!(d.space(), &Space::Discrete { n: 81 });
        assert_eq!(d.resolve(EnvAction::Discrete(80)), d.discrete_set()[80]);
        assert!(matches!(
            d.check(EnvAction::Discrete(81)),
            Err(EnvError::ActionOutOfRange { index: 81, n: 81 })
        ));
    }

    #[test]
    fn action_batches_are_validated_before_any_world_steps() {
        let space = Space::Discrete { n: 81 };
        assert!(ActionBatch::Discrete(&[0, 80]).validate(2, &space).is_ok());
        assert!(ActionBatch::Discrete(&[0, -1]).validate(2, &space).is_err());
        assert!(ActionBatch::Discrete(&[0]).validate(2, &space).is_err());
        assert!(
            ActionBatch::Continuous(&[0.0, 0.0])
                .validate(1, &space)
                .is_err()
        );
        let b = Space::Box(BoxSpace::uniform(-1.0, 1.0, &[2]));
        assert!(
            ActionBatch::Continuous(&[0.0, f32::NAN])
                .validate(1, &b)
                .is_err()
        );
        let ok = ActionBatch::Continuous(&[0.5, 2.0, 0.0, 0.0]);
        assert!(ok.validate(2, &b).is_ok());
        assert_eq!(ok.get(0), EnvAction::Continuous([0.5, 2.0]));
    }
}
