//! The common interface of preferences over reward vectors, and the weighted-sum
//! scalarisation next to the lexicographic order, so callers (pair labelling, evaluation,
//! the objective-order study) take either.

use crate::ObjectiveOrder;
use socnav_sim::{Objective, RewardVector};
use std::cmp::Ordering;

/// A way to compare reward vectors: `Greater` when the first is preferred.
pub trait Preference: std::fmt::Debug + Send + Sync {
    /// A short name for logs and reports.
    fn name(&self) -> String;
    /// Compares two step vectors.
    fn compare(&self, a: &RewardVector, b: &RewardVector) -> Ordering;
    /// Compares two trajectories (segments) through their summed vectors.
    fn compare_trajectories(&self, a: &[RewardVector], b: &[RewardVector]) -> Ordering {
        self.compare(&sum_vectors(a), &sum_vectors(b))
    }
}

/// The component-wise sum of a trajectory's reward vectors.
pub fn sum_vectors(steps: &[RewardVector]) -> RewardVector {
    steps
        .iter()
        .fold(RewardVector::default(), |acc, s| acc.add(s))
}

impl Preference for ObjectiveOrder {
    fn name(&self) -> String {
        format!("lexicographic({})", self.names())
    }
    fn compare(&self, a: &RewardVector, b: &RewardVector) -> Ordering {
        ObjectiveOrder::compare(self, a, b)
    }
}

/// A fixed weighted sum of reward-vector components.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightedSum {
    /// (objective, weight) pairs.
    pub weights: Vec<(Objective, f64)>,
}

impl WeightedSum {
    /// The scalar value of a vector.
    pub fn scalar(&self, v: &RewardVector) -> f64 {
        self.weights.iter().map(|(o, w)| w * v.get(*o)).sum()
    }

    /// Parses `collision=1,discomfort=0.5,goal=1`; the error names the bad term.
    pub fn parse(spec: &str) -> Result<Self, String> {
        let mut weights = Vec::new();
        for term in spec.split(',').map(str::trim).filter(|t| !t.is_empty()) {
            let (name, w) = term
                .split_once('=')
                .ok_or_else(|| format!("weight term `{term}`: expected objective=weight"))?;
            let o = Objective::from_name(name.trim())?;
            let w: f64 = w
                .trim()
                .parse()
                .map_err(|_| format!("weight of `{}`: `{}` is not a number", name.trim(), w))?;
            if !w.is_finite() {
                return Err(format!("weight of `{}` must be finite", name.trim()));
            }
            if weights.iter().any(|(p, _)| *p == o) {
                return Err(format!("weight of `{}` given twice", o.name()));
            }
            weights.push((o, w));
        }
        if weights.is_empty() {
            return Err("weighted sum needs at least one objective=weight term".into());
        }
        Ok(Self { weights })
    }
}

impl Preference for WeightedSum {
    fn name(&self) -> String {
        let parts: Vec<String> = self
            .weights
            .iter()
            .map(|(o, w)| format!("{w}*{}", o.name()))
            .collect();
        format!("weighted({})", parts.join("+"))
    }
    fn compare(&self, a: &RewardVector, b: &RewardVector) -> Ordering {
        self.scalar(a).total_cmp(&self.scalar(b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_sum_parses_and_scores() {
        let w = WeightedSum::parse("collision=1, goal=0.5").unwrap();
        let v = RewardVector {
            collision: -1.0,
            goal: 1.0,
            ..Default::default()
        };
        assert_eq!(w.scalar(&v), -0.5);
        assert!(WeightedSum::parse("goal").is_err());
        assert!(WeightedSum::parse("goal=x").unwrap_err().contains("goal"));
        assert!(WeightedSum::parse("goal=1,goal=2").is_err());
        assert!(WeightedSum::parse("").is_err());
    }

    #[test]
    fn trajectories_compare_by_summed_vectors() {
        let o = ObjectiveOrder::sarl_f_default();
        let bump = RewardVector {
            discomfort: -0.02,
            ..Default::default()
        };
        let goal = RewardVector {
            goal: 1.0,
            ..Default::default()
        };
        // Two small discomforts lose to one, whatever the goal.
        assert_eq!(
            Preference::compare_trajectories(&o, &[bump, bump, goal], &[bump]),
            Ordering::Less
        );
        assert_eq!(
            Preference::compare_trajectories(&o, &[bump, goal], &[goal, bump]),
            Ordering::Equal
        );
    }
}
