//! Consequence weighting of DAgger's labelled frames, after AggreVaTe (Ross & Bagnell,
//! 2014): plain DAgger weighs every disagreement with the expert alike, but most of them
//! are harmless (a slightly different turn in open space) and a few decide the episode
//! (braking in the path of a disc that the expert would have driven away from). For each
//! visited state where the learner's command differs from the expert's label, both are
//! tried on a copy of the world — the command held for [`Consequences::hold`], then the
//! expert for [`Consequences::horizon`] — and the frame weighs `1 + weight` when the
//! learner's command leads to a collision that the expert's avoids. The command is held
//! for a moment rather than one step because the robot is kinematic: after a single
//! 0.2 s step of almost anything the expert can still get away, so one-step deviations
//! would find next to no consequences.
//!
//! With [`Consequences::learner_continues`] the learner itself drives after the held
//! command instead of the expert (from its state at the frame, reading changes included):
//! the frame weighs up where the label would have saved the learner as it is, rather than
//! the expert, whose recovery from a poor position the learner may not be able to copy.
//!
//! It stays supervised learning from the expert: only the loss weights of the expert's
//! labels change, and the expert (not a reward) judges the consequences. The copies see
//! the same future obstacle motion as the real episode (the world's random state is
//! copied with it).

use crate::controller::GoalController;
use crate::error::LearnError;
use socnav_goal::{Command, Expert, GoalOutcome, GoalWorld};

/// Commands closer than this to the label (m/s in v, rad/s in omega, each) are taken to
/// have the same consequence and are not tried.
const SAME_COMMAND: (f64, f64) = (0.1, 0.2);

/// How DAgger weighs consequential mistakes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Consequences {
    /// Extra weight of a frame whose learner command collides where the expert's does not,
    /// in (0, 100].
    pub weight: f64,
    /// How long the tried command is held, seconds, in (0, 5].
    pub hold: f64,
    /// How long the expert drives on after it, seconds, in (0, 10].
    pub horizon: f64,
    /// Where the expert's own label collides within the hold and horizon, replace it by
    /// the command of the expert's search grid closest to it that does not (and weigh the
    /// frame up): the teacher looks further ahead where its one-step choice fails.
    pub relabel: bool,
    /// The learner, not the expert, drives after the held command (module docs); DAgger
    /// then calls [`Consequences::judge_learner_continuing`].
    pub learner_continues: bool,
}

/// What [`Consequences::judge`] decided for one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Judgement {
    /// The label to train on (the expert's, or its replacement).
    pub label: Command,
    /// The frame's training weight.
    pub weight: f32,
}

impl Consequences {
    /// Checks the ranges; the error names the field.
    pub fn validate(&self) -> Result<(), LearnError> {
        for (field, value, hi, allowed) in [
            (
                "dagger_consequence_weight",
                self.weight,
                100.0,
                "a number in (0, 100]",
            ),
            (
                "dagger_consequence_hold",
                self.hold,
                5.0,
                "seconds in (0, 5]",
            ),
            (
                "dagger_consequence_horizon",
                self.horizon,
                10.0,
                "seconds in (0, 10]",
            ),
        ] {
            if !(value.is_finite() && value > 0.0 && value <= hi) {
                return Err(LearnError::Config {
                    field,
                    value: value.to_string(),
                    allowed,
                });
            }
        }
        Ok(())
    }

    /// The label and training weight of the frame at `world` where the learner commanded
    /// `learner` and `expert` labels `label`: weighed up when the learner's command collides
    /// and the label's does not; with [`Consequences::relabel`] a label that collides itself
    /// is replaced (and weighed up).
    pub fn judge(
        &self,
        world: &GoalWorld,
        learner: Command,
        label: Command,
        expert: &Expert,
    ) -> Judgement {
        let (hold, steps) = self.steps(world);
        self.judge_by(world, learner, label, |c| {
            collides_after(world, c, hold, expert, steps)
        })
    }

    /// [`Consequences::judge`] with the learner driving after the held command:
    /// `snapshot` is the learner as it was before it acted on this frame (each tried
    /// command gets its own copy, fed every frame of the hold so its reading changes stay
    /// one step long).
    pub fn judge_learner_continuing<L: GoalController + Clone>(
        &self,
        world: &GoalWorld,
        learner: Command,
        label: Command,
        snapshot: &L,
    ) -> Judgement {
        let (hold, steps) = self.steps(world);
        self.judge_by(world, learner, label, |c| {
            collides_with_learner_after(world, c, hold, snapshot, steps)
        })
    }

    /// Steps of the hold and of the horizon on `world`'s time step.
    fn steps(&self, world: &GoalWorld) -> (usize, usize) {
        let dt = world.map().robot.time_step;
        let hold = ((self.hold / dt).round() as usize).max(1);
        (hold, (self.horizon / dt).ceil() as usize)
    }

    fn judge_by(
        &self,
        world: &GoalWorld,
        learner: Command,
        label: Command,
        collides: impl Fn(Command) -> bool,
    ) -> Judgement {
        let limits = world.map().robot.limits();
        let (a, b) = (limits.clamp(learner), limits.clamp(label));
        let up = (1.0 + self.weight) as f32;
        let plain = Judgement { label, weight: 1.0 };
        // Tried once, where relabelling needs it first.
        let label_collides = self.relabel.then(|| collides(b));
        if label_collides == Some(true) {
            return closest_safe_command(b, limits, collides).map_or(plain, |c| Judgement {
                label: c,
                weight: up,
            });
        }
        let same =
            (a.v - b.v).abs() <= SAME_COMMAND.0 && (a.omega - b.omega).abs() <= SAME_COMMAND.1;
        if !same && collides(a) && !label_collides.unwrap_or_else(|| collides(b)) {
            Judgement { label, weight: up }
        } else {
            plain
        }
    }
}

/// The command of a 6 x 11 grid over `[0, v_max] x [-omega_max, omega_max]` closest to
/// `label` (distances in units of the limits) that does not `collide`; `None` when all do.
fn closest_safe_command(
    label: Command,
    limits: socnav_goal::DriveLimits,
    collides: impl Fn(Command) -> bool,
) -> Option<Command> {
    let (nv, nw) = (6, 11);
    let mut best: Option<(f64, Command)> = None;
    for iv in 0..nv {
        for iw in 0..nw {
            let c = Command {
                v: limits.v_max.max(0.0) * iv as f64 / (nv - 1) as f64,
                omega: -limits.omega_max + 2.0 * limits.omega_max * iw as f64 / (nw - 1) as f64,
            };
            let d = (c.v - label.v).abs() / limits.v_max.max(1e-9)
                + (c.omega - label.omega).abs() / limits.omega_max.max(1e-9);
            // Only commands closer than the best so far are worth a rollout.
            if best.is_none_or(|(bd, _)| d < bd) && !collides(c) {
                best = Some((d, c));
            }
        }
    }
    best.map(|(_, c)| c)
}

/// Whether executing `cmd` for `hold` steps and then following `expert` for `steps`
/// steps collides.
fn collides_after(
    world: &GoalWorld,
    cmd: Command,
    hold: usize,
    expert: &Expert,
    steps: usize,
) -> bool {
    rollout_collides(world, cmd, hold, steps, |w, held| {
        held.unwrap_or_else(|| expert.act(w))
    })
}

/// Whether executing `cmd` for `hold` steps and then letting a copy of `learner` drive
/// for `steps` steps collides (the copy sees every frame, the held ones too).
fn collides_with_learner_after<L: GoalController + Clone>(
    world: &GoalWorld,
    cmd: Command,
    hold: usize,
    learner: &L,
    steps: usize,
) -> bool {
    let mut l = learner.clone();
    rollout_collides(world, cmd, hold, steps, |w, held| {
        let own = l.act(w);
        held.unwrap_or(own)
    })
}

/// The rollout both share, on a copy of `world`: `cmd` held for `hold` steps, then
/// `steps` more; `drive(world, held)` gives each step's command (`held` is `Some(cmd)`
/// during the hold, when it returns it).
fn rollout_collides(
    world: &GoalWorld,
    cmd: Command,
    hold: usize,
    steps: usize,
    mut drive: impl FnMut(&GoalWorld, Option<Command>) -> Command,
) -> bool {
    let mut w = world.clone();
    for k in 0..hold + steps {
        if w.outcome.is_terminal() {
            break;
        }
        let c = drive(&w, (k < hold).then_some(cmd));
        w.step(c);
    }
    w.outcome == GoalOutcome::Collision
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_goal::{ExpertParams, GoalMap, MapFile};
    use std::sync::Arc;

    /// A 10 x 4 m room with a wall segment 0.6 m ahead of the robot.
    fn world_facing_a_wall() -> (GoalWorld, Expert) {
        let toml = r#"
            name = "wall"
            [bounds]
            min = [0.0, 0.0]
            max = [10.0, 4.0]
            [start]
            min = [1.2, 1.9]
            max = [1.25, 1.95]
            heading = [0.0, 0.0]
            [goal]
            min = [8.0, 2.0]
            max = [8.05, 2.05]
            [[obstacles]]
            vertices = [[2.0, 0.5], [2.4, 0.5], [2.4, 3.5], [2.0, 3.5]]
        "#;
        let file: MapFile = toml::from_str(toml).expect("test map parses");
        let map = Arc::new(
            GoalMap::from_file(file, "test", std::path::Path::new(".")).expect("test map is valid"),
        );
        let world = GoalWorld::new(Arc::clone(&map), 0);
        let mut expert = Expert::new(&map, ExpertParams::default());
        expert.reset(&world);
        (world, expert)
    }

    #[test]
    fn driving_into_a_wall_the_expert_avoids_weighs_more_and_agreement_weighs_one() {
        let (world, expert) = world_facing_a_wall();
        let c = Consequences {
            weight: 4.0,
            hold: 0.6,
            horizon: 1.0,
            relabel: false,
            learner_continues: false,
        };
        let label = expert.act(&world);
        let full_ahead = Command { v: 1.0, omega: 0.0 };
        assert_eq!(c.judge(&world, full_ahead, label, &expert).weight, 5.0);
        assert_eq!(c.judge(&world, label, label, &expert).weight, 1.0);
        // Nearly the label: not tried.
        let near = Command {
            v: label.v + 0.05,
            omega: label.omega - 0.1,
        };
        assert_eq!(c.judge(&world, near, label, &expert).weight, 1.0);
    }

    /// A learner that drives straight ahead at full speed whatever it senses.
    #[derive(Clone)]
    struct Charger;
    impl GoalController for Charger {
        fn act(&mut self, _world: &GoalWorld) -> Command {
            Command { v: 1.0, omega: 0.0 }
        }
    }

    #[test]
    fn with_the_learner_continuing_a_label_weighs_up_only_where_it_saves_the_learner() {
        let (world, expert) = world_facing_a_wall();
        let c = Consequences {
            weight: 4.0,
            hold: 0.6,
            horizon: 1.0,
            relabel: false,
            learner_continues: true,
        };
        let label = expert.act(&world);
        let full_ahead = Command { v: 1.0, omega: 0.0 };
        // A learner that is the expert judges as the expert does.
        assert_eq!(
            c.judge_learner_continuing(&world, full_ahead, label, &expert),
            c.judge(&world, full_ahead, label, &expert)
        );
        assert_eq!(c.judge(&world, full_ahead, label, &expert).weight, 5.0);
        // A learner that charges into the wall after either command (3 s on): the label
        // cannot save it, so the frame weighs 1, though with the expert driving on it
        // weighs 5.
        let c = Consequences { horizon: 3.0, ..c };
        assert_eq!(c.judge(&world, full_ahead, label, &expert).weight, 5.0);
        assert_eq!(
            c.judge_learner_continuing(&world, full_ahead, label, &Charger)
                .weight,
            1.0
        );
        assert!(collides_with_learner_after(&world, label, 3, &Charger, 15));
        assert!(!collides_with_learner_after(&world, label, 3, &expert, 15));
    }

    #[test]
    fn a_label_that_collides_is_replaced_by_the_closest_grid_command_that_does_not() {
        let (world, expert) = world_facing_a_wall();
        let c = Consequences {
            weight: 4.0,
            hold: 0.6,
            horizon: 1.0,
            relabel: true,
            learner_continues: false,
        };
        let full_ahead = Command { v: 1.0, omega: 0.0 };
        // A label that drives into the wall (as if the expert had chosen it).
        let j = c.judge(&world, full_ahead, full_ahead, &expert);
        assert_eq!(j.weight, 5.0);
        assert_ne!(j.label, full_ahead);
        assert!(!collides_after(&world, j.label, 3, &expert, 5));
        // The expert's own label does not collide: kept, weighed by the learner's command.
        let label = expert.act(&world);
        let j = c.judge(&world, full_ahead, label, &expert);
        assert_eq!((j.label, j.weight), (label, 5.0));
    }

    #[test]
    fn weights_and_horizons_out_of_range_name_the_field() {
        let ok = Consequences {
            weight: 1.0,
            hold: 0.6,
            horizon: 1.0,
            relabel: false,
            learner_continues: false,
        };
        assert!(ok.validate().is_ok());
        for (bad, field) in [
            (
                Consequences { weight: 0.0, ..ok },
                "dagger_consequence_weight",
            ),
            (Consequences { hold: 9.0, ..ok }, "dagger_consequence_hold"),
            (
                Consequences {
                    horizon: f64::NAN,
                    ..ok
                },
                "dagger_consequence_horizon",
            ),
        ] {
            let e = bad.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }
}
