//! Objective orders: named objectives by priority, highest first, and the lexicographic
//! preference they induce on reward vectors (slide eq. 2) and on trajectories through their
//! summed vectors (slide eq. 4).
//!
//! Tolerances need care. The spec's reading, "a difference of at most `tol` counts as equal",
//! is not transitive, and combined lexicographically it is not even acyclic: with tol = 1 on
//! the first objective, (0, 1) > (0.6, 0) > (1.2, -1) > (0, 1) — each pair is equal on the
//! first objective except the last, which differs by 1.2. A preference that a learner is fitted
//! to must be a strict weak order, so the default [`ToleranceMode::Grid`] compares each value's
//! cell `floor(v / tol)`: a difference larger than `tol` always counts, values in one cell are
//! always tied, and the result is a strict weak order (proved by the property tests).
//! [`ToleranceMode::Threshold`] keeps the spec's literal reading for users who want it.

use socnav_sim::{Objective, RewardVector};
use std::cmp::Ordering;
use thiserror::Error;

/// How per-objective tolerances turn near-equal values into ties.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ToleranceMode {
    /// Values in the same cell `floor(v / tol)` tie (a strict weak order; the default).
    #[default]
    Grid,
    /// Values at most `tol` apart tie (the spec's wording; not transitive, see module docs).
    Threshold,
}

/// A bad objective order.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum OrderError {
    /// No objective listed.
    #[error(
        "objective order is empty: list at least one objective (e.g. collision,discomfort,goal)"
    )]
    Empty,
    /// A name that is not an objective.
    #[error("objective order: {0}")]
    Unknown(String),
    /// An objective listed twice.
    #[error("objective order lists `{0}` twice")]
    Duplicate(&'static str),
    /// Tolerances do not match the objectives one to one.
    #[error("objective order has {objectives} objectives but {tolerances} tolerances")]
    ToleranceCount {
        /// Objectives listed.
        objectives: usize,
        /// Tolerances given.
        tolerances: usize,
    },
    /// A negative or non-finite tolerance.
    #[error("tolerance of `{objective}` is {value}; allowed: a finite number >= 0")]
    BadTolerance {
        /// The objective.
        objective: &'static str,
        /// The rejected value.
        value: f64,
    },
}

/// Objectives by priority (highest first), with a tolerance per objective.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectiveOrder {
    objectives: Vec<Objective>,
    tolerances: Vec<f64>,
    mode: ToleranceMode,
}

impl ObjectiveOrder {
    /// An order without tolerances (exact comparison).
    pub fn new(objectives: Vec<Objective>) -> Result<Self, OrderError> {
        if objectives.is_empty() {
            return Err(OrderError::Empty);
        }
        for (i, o) in objectives.iter().enumerate() {
            if objectives[..i].contains(o) {
                return Err(OrderError::Duplicate(o.name()));
            }
        }
        let tolerances = vec![0.0; objectives.len()];
        Ok(Self {
            objectives,
            tolerances,
            mode: ToleranceMode::Grid,
        })
    }

    /// The framework's default, `collision > discomfort > goal` (`spec/sarl-f.md` 2).
    pub fn sarl_f_default() -> Self {
        Self::new(vec![
            Objective::Collision,
            Objective::Discomfort,
            Objective::Goal,
        ])
        .expect("the default order is valid")
    }

    /// Parses a comma-separated list of names, e.g. `collision,discomfort,goal`.
    pub fn parse(list: &str) -> Result<Self, OrderError> {
        let names: Vec<&str> = list
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .collect();
        Self::from_names(&names)
    }

    /// An order from objective names.
    pub fn from_names<S: AsRef<str>>(names: &[S]) -> Result<Self, OrderError> {
        let objectives = names
            .iter()
            .map(|n| Objective::from_name(n.as_ref()).map_err(OrderError::Unknown))
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(objectives)
    }

    /// The same order with one tolerance per objective (in order).
    pub fn with_tolerances(mut self, tolerances: Vec<f64>) -> Result<Self, OrderError> {
        if tolerances.len() != self.objectives.len() {
            return Err(OrderError::ToleranceCount {
                objectives: self.objectives.len(),
                tolerances: tolerances.len(),
            });
        }
        for (o, &t) in self.objectives.iter().zip(&tolerances) {
            if !(t.is_finite() && t >= 0.0) {
                return Err(OrderError::BadTolerance {
                    objective: o.name(),
                    value: t,
                });
            }
        }
        self.tolerances = tolerances;
        Ok(self)
    }

    /// The same order with another tolerance mode.
    pub fn with_mode(mut self, mode: ToleranceMode) -> Self {
        self.mode = mode;
        self
    }

    /// The objectives, highest priority first.
    pub fn objectives(&self) -> &[Objective] {
        &self.objectives
    }

    /// The tolerances, in objective order.
    pub fn tolerances(&self) -> &[f64] {
        &self.tolerances
    }

    /// The names joined by commas (the form [`ObjectiveOrder::parse`] reads).
    pub fn names(&self) -> String {
        let names: Vec<&str> = self.objectives.iter().map(|o| o.name()).collect();
        names.join(",")
    }

    /// The first objective on which `a` and `b` differ, and how: `Greater` when `a` is
    /// preferred. `None` when they tie on every listed objective.
    pub fn first_difference(
        &self,
        a: &RewardVector,
        b: &RewardVector,
    ) -> Option<(Objective, Ordering)> {
        self.objectives
            .iter()
            .zip(&self.tolerances)
            .find_map(|(&o, &tol)| {
                let ord = compare_component(a.get(o), b.get(o), tol, self.mode);
                (ord != Ordering::Equal).then_some((o, ord))
            })
    }

    /// `Greater` when `a` is preferred to `b`, `Less` when `b` is, `Equal` for a tie.
    pub fn compare(&self, a: &RewardVector, b: &RewardVector) -> Ordering {
        self.first_difference(a, b)
            .map_or(Ordering::Equal, |(_, ord)| ord)
    }

    /// Trajectory (segment) preference: the summed vectors compared (slide eq. 4).
    pub fn compare_trajectories(&self, a: &[RewardVector], b: &[RewardVector]) -> Ordering {
        self.compare(&crate::sum_vectors(a), &crate::sum_vectors(b))
    }
}

/// One component compared under a tolerance. `+ 0.0` maps -0.0 to 0.0 so that `total_cmp`
/// (a total order, used for transitivity) does not separate the two zeros.
fn compare_component(a: f64, b: f64, tol: f64, mode: ToleranceMode) -> Ordering {
    if tol == 0.0 {
        return (a + 0.0).total_cmp(&(b + 0.0));
    }
    match mode {
        ToleranceMode::Grid => ((a / tol).floor() + 0.0).total_cmp(&((b / tol).floor() + 0.0)),
        ToleranceMode::Threshold => {
            if (a - b).abs() <= tol {
                Ordering::Equal
            } else {
                a.total_cmp(&b)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(collision: f64, discomfort: f64, goal: f64) -> RewardVector {
        RewardVector {
            collision,
            discomfort,
            goal,
            ..Default::default()
        }
    }

    #[test]
    fn higher_priority_objectives_decide_first() {
        let o = ObjectiveOrder::sarl_f_default();
        // Reaching the goal does not make up for a collision.
        assert_eq!(
            o.compare(&v(0.0, 0.0, 0.0), &v(-1.0, 0.0, 1.0)),
            Ordering::Greater
        );
        // Equal collision: less discomfort wins over the goal.
        assert_eq!(
            o.compare(&v(0.0, -0.01, 1.0), &v(0.0, 0.0, 0.0)),
            Ordering::Less
        );
        assert_eq!(
            o.first_difference(&v(0.0, -0.01, 1.0), &v(0.0, 0.0, 0.0)),
            Some((Objective::Discomfort, Ordering::Less))
        );
        assert_eq!(
            o.compare(&v(0.0, -0.0, 1.0), &v(0.0, 0.0, 1.0)),
            Ordering::Equal
        );
    }

    #[test]
    fn bad_orders_are_refused_with_the_reason() {
        assert_eq!(ObjectiveOrder::parse(""), Err(OrderError::Empty));
        assert_eq!(
            ObjectiveOrder::parse("goal,goal"),
            Err(OrderError::Duplicate("goal"))
        );
        let e = ObjectiveOrder::parse("goal,speed").unwrap_err().to_string();
        assert!(e.contains("speed") && e.contains("collision"), "{e}");
        let o = ObjectiveOrder::parse("collision, goal").unwrap();
        assert_eq!(o.names(), "collision,goal");
        assert_eq!(
            o.clone().with_tolerances(vec![0.1]),
            Err(OrderError::ToleranceCount {
                objectives: 2,
                tolerances: 1
            })
        );
        assert!(matches!(
            o.with_tolerances(vec![0.0, -1.0]),
            Err(OrderError::BadTolerance {
                objective: "goal",
                ..
            })
        ));
    }

    #[test]
    fn threshold_tolerances_can_cycle_which_is_why_grid_is_the_default() {
        let o = ObjectiveOrder::parse("collision,discomfort")
            .unwrap()
            .with_tolerances(vec![1.0, 0.0])
            .unwrap()
            .with_mode(ToleranceMode::Threshold);
        let (a, b, c) = (v(0.0, 1.0, 0.0), v(0.6, 0.0, 0.0), v(1.2, -1.0, 0.0));
        assert_eq!(o.compare(&a, &b), Ordering::Greater);
        assert_eq!(o.compare(&b, &c), Ordering::Greater);
        assert_eq!(o.compare(&c, &a), Ordering::Greater);
    }
}
