//! socnav-mo: how a *vector* reward becomes a preference, the core of the priority-based
//! multi-objective framework (SARL_f, `spec/sarl-f.md` sections 1-2).
//!
//! - [`ObjectiveOrder`]: objectives by priority with optional tolerances; compares reward
//!   vectors lexicographically (slide eq. 2) and trajectories by their summed vectors
//!   (slide eq. 4). Ties are first-class ([`std::cmp::Ordering::Equal`]).
//! - [`Preference`]: the common interface of every way to compare reward vectors, also
//!   implemented by [`WeightedSum`], so code that needs "is this step better than that one"
//!   takes either a priority order or a scalarisation.
//!
//! No learning code here: the reward predictor that is fitted to these preferences lives in
//! `socnav-learn`.

mod order;
mod preference;

pub use order::{ObjectiveOrder, OrderError, ToleranceMode};
pub use preference::{Preference, WeightedSum, sum_vectors};
