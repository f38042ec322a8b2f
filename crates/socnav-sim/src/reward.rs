//! Rewards: CrowdNav's scalar reward and the named reward *vector* of the multi-objective
//! framework (`spec/sarl-f.md` section 1), both computed on every step.
//!
//! The vector has one named component per [`Objective`]; each is a pure function of the
//! step's outcome and geometry. Adding an objective means adding a variant, a field and one
//! line in [`RewardVector::from_step`].

use serde::{Deserialize, Serialize};

/// A named objective (one component of the reward vector).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// -1 on the step the robot collides, else 0.
    Collision,
    /// -(discomfort_dist - d_min) * time_step when the closest gap is below discomfort_dist.
    Discomfort,
    /// +1 on the step the robot reaches its goal, else 0.
    Goal,
    /// Decrease of the robot's distance to its goal over the step, metres.
    Progress,
    /// -time_step on every step.
    Time,
}

impl Objective {
    /// All objectives, in vector order.
    pub const ALL: [Objective; 5] = [
        Objective::Collision,
        Objective::Discomfort,
        Objective::Goal,
        Objective::Progress,
        Objective::Time,
    ];

    /// The objective's name in configs, logs and CSV columns.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Collision => "collision",
            Objective::Discomfort => "discomfort",
            Objective::Goal => "goal",
            Objective::Progress => "progress",
            Objective::Time => "time",
        }
    }

    /// Parses a name; the error lists the allowed names.
    pub fn from_name(name: &str) -> Result<Objective, String> {
        Objective::ALL
            .into_iter()
            .find(|o| o.name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = Objective::ALL.iter().map(|o| o.name()).collect();
                format!("unknown objective `{name}` (allowed: {})", names.join(", "))
            })
    }
}

/// The reward vector of one step (or a sum over steps).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RewardVector {
    /// See [`Objective::Collision`].
    pub collision: f64,
    /// See [`Objective::Discomfort`].
    pub discomfort: f64,
    /// See [`Objective::Goal`].
    pub goal: f64,
    /// See [`Objective::Progress`].
    pub progress: f64,
    /// See [`Objective::Time`].
    pub time: f64,
}

/// The geometric facts of one step that rewards are computed from.
#[derive(Clone, Copy, Debug)]
pub struct StepFacts {
    /// The robot collided (with a human or an obstacle) during the step.
    pub collided: bool,
    /// The robot's end-of-step position is within its radius of the goal.
    pub reached_goal: bool,
    /// The episode hits the time limit on this step.
    pub timed_out: bool,
    /// Closest robot–human gap during the step (infinite without humans).
    pub d_min: f64,
    /// Distance to goal before the step.
    pub goal_distance_before: f64,
    /// Distance to goal after the step.
    pub goal_distance_after: f64,
}

impl RewardVector {
    /// The component of one objective.
    pub fn get(&self, objective: Objective) -> f64 {
        match objective {
            Objective::Collision => self.collision,
            Objective::Discomfort => self.discomfort,
            Objective::Goal => self.goal,
            Objective::Progress => self.progress,
            Objective::Time => self.time,
        }
    }

    /// Component-wise sum.
    pub fn add(&self, o: &RewardVector) -> RewardVector {
        RewardVector {
            collision: self.collision + o.collision,
            discomfort: self.discomfort + o.discomfort,
            goal: self.goal + o.goal,
            progress: self.progress + o.progress,
            time: self.time + o.time,
        }
    }

    /// The vector of one step. Terminal components follow CrowdNav's check order (timeout
    /// first, then collision, then goal): a step that times out earns neither -1 collision
    /// nor +1 goal. Discomfort is charged whenever the robot did not collide and the gap is
    /// below `discomfort_dist`, also on a terminal step (a documented choice, `spec/sarl-f.md` section 1).
    pub fn from_step(facts: &StepFacts, discomfort_dist: f64, time_step: f64) -> RewardVector {
        let collision_outcome = !facts.timed_out && facts.collided;
        let goal_outcome = !facts.timed_out && !facts.collided && facts.reached_goal;
        let discomfort = if !facts.collided && facts.d_min < discomfort_dist {
            -(discomfort_dist - facts.d_min) * time_step
        } else {
            0.0
        };
        RewardVector {
            collision: if collision_outcome { -1.0 } else { 0.0 },
            discomfort,
            goal: if goal_outcome { 1.0 } else { 0.0 },
            progress: facts.goal_distance_before - facts.goal_distance_after,
            time: -time_step,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn facts() -> StepFacts {
        StepFacts {
            collided: false,
            reached_goal: false,
            timed_out: false,
            d_min: 1.0,
            goal_distance_before: 5.0,
            goal_distance_after: 4.75,
        }
    }

    #[test]
    fn plain_step_has_progress_and_time_only() {
        let v = RewardVector::from_step(&facts(), 0.2, 0.25);
        assert_eq!(
            v,
            RewardVector {
                progress: 0.25,
                time: -0.25,
                ..Default::default()
            }
        );
    }

    #[test]
    fn danger_step_charges_discomfort_by_gap() {
        let f = StepFacts {
            d_min: 0.1,
            ..facts()
        };
        let v = RewardVector::from_step(&f, 0.2, 0.25);
        assert!((v.discomfort - (-0.025)).abs() < 1e-15);
    }

    #[test]
    fn timeout_suppresses_terminal_components() {
        let f = StepFacts {
            collided: true,
            timed_out: true,
            ..facts()
        };
        let v = RewardVector::from_step(&f, 0.2, 0.25);
        assert_eq!(v.collision, 0.0);
        let f = StepFacts {
            collided: true,
            ..facts()
        };
        assert_eq!(RewardVector::from_step(&f, 0.2, 0.25).collision, -1.0);
        let f = StepFacts {
            reached_goal: true,
            ..facts()
        };
        assert_eq!(RewardVector::from_step(&f, 0.2, 0.25).goal, 1.0);
    }

    #[test]
    fn objective_names_round_trip() {
        for o in Objective::ALL {
            assert_eq!(Objective::from_name(o.name()).unwrap(), o);
        }
        assert!(
            Objective::from_name("speed")
                .unwrap_err()
                .contains("collision")
        );
    }
}
