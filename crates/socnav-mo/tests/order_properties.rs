//! Property tests of the lexicographic preference: a strict weak order (irreflexive,
//! asymmetric, transitive, with transitive ties) for any order and grid tolerances; large
//! differences are never hidden by a tolerance; one objective reduces to comparing it.

use proptest::prelude::*;
use socnav_mo::{ObjectiveOrder, Preference, WeightedSum};
use socnav_sim::{Objective, RewardVector};
use std::cmp::Ordering;

/// Values from a small grid (so ties and shared cells are common) or anywhere.
fn component() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![-1.0, -0.05, -0.0, 0.0, 0.02, 0.25, 1.0]),
        -2.0..2.0f64,
    ]
}

fn vector() -> impl Strategy<Value = RewardVector> {
    (
        component(),
        component(),
        component(),
        component(),
        component(),
    )
        .prop_map(
            |(collision, discomfort, goal, progress, time)| RewardVector {
                collision,
                discomfort,
                goal,
                progress,
                time,
            },
        )
}

/// Any non-empty order over a subset of the objectives, with grid tolerances.
fn order() -> impl Strategy<Value = ObjectiveOrder> {
    (
        Just(Objective::ALL.to_vec()).prop_shuffle(),
        1..=5usize,
        prop::collection::vec(prop::sample::select(vec![0.0, 0.01, 0.1, 0.5]), 5),
    )
        .prop_map(|(objectives, d, tols)| {
            ObjectiveOrder::new(objectives[..d].to_vec())
                .unwrap()
                .with_tolerances(tols[..d].to_vec())
                .unwrap()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn lexicographic_order_is_irreflexive_and_asymmetric(o in order(), a in vector(), b in vector()) {
        prop_assert_eq!(o.compare(&a, &a), Ordering::Equal);
        prop_assert_eq!(o.compare(&a, &b), o.compare(&b, &a).reverse());
    }

    #[test]
    fn lexicographic_preference_and_ties_are_transitive(
        o in order(), a in vector(), b in vector(), c in vector()
    ) {
        let (ab, bc, ac) = (o.compare(&a, &b), o.compare(&b, &c), o.compare(&a, &c));
        if ab == Ordering::Greater && bc == Ordering::Greater {
            prop_assert_eq!(ac, Ordering::Greater);
        }
        if ab == Ordering::Equal && bc == Ordering::Equal {
            prop_assert_eq!(ac, Ordering::Equal);
        }
        // Strict weak order: incomparability (a tie) with one side passes preference on.
        if ab == Ordering::Equal && bc == Ordering::Greater {
            prop_assert_eq!(ac, Ordering::Greater);
        }
    }

    #[test]
    fn a_difference_above_the_tolerance_on_the_first_objective_decides(
        o in order(), a in vector(), delta in 0.0..3.0f64
    ) {
        let first = o.objectives()[0];
        let tol = o.tolerances()[0];
        let mut b = a;
        let shift = tol + delta + 1e-9;
        match first {
            Objective::Collision => b.collision += shift,
            Objective::Discomfort => b.discomfort += shift,
            Objective::Goal => b.goal += shift,
            Objective::Progress => b.progress += shift,
            Objective::Time => b.time += shift,
        }
        // b beats a on the first objective by more than its tolerance, whatever follows.
        prop_assert_eq!(o.compare(&b, &a), Ordering::Greater);
        prop_assert_eq!(o.first_difference(&b, &a).map(|d| d.0), Some(first));
    }

    #[test]
    fn one_objective_reduces_to_comparing_that_component(a in vector(), b in vector(), i in 0..5usize) {
        let obj = Objective::ALL[i];
        let o = ObjectiveOrder::new(vec![obj]).unwrap();
        let expected = if a.get(obj) == b.get(obj) {
            Ordering::Equal
        } else if a.get(obj) > b.get(obj) {
            Ordering::Greater
        } else {
            Ordering::Less
        };
        prop_assert_eq!(o.compare(&a, &b), expected);
    }

    #[test]
    fn trajectory_preference_is_the_preference_of_summed_vectors(
        o in order(), xs in prop::collection::vec(vector(), 1..6), ys in prop::collection::vec(vector(), 1..6)
    ) {
        let sum = socnav_mo::sum_vectors;
        prop_assert_eq!(o.compare_trajectories(&xs, &ys), o.compare(&sum(&xs), &sum(&ys)));
        // The trait's default agrees with the order's own method.
        prop_assert_eq!(Preference::compare_trajectories(&o, &xs, &ys), o.compare_trajectories(&xs, &ys));
    }

    #[test]
    fn weighted_sum_preference_is_a_total_preorder(a in vector(), b in vector(), c in vector()) {
        let w = WeightedSum::parse("collision=10,discomfort=1,goal=0.5").unwrap();
        prop_assert_eq!(w.compare(&a, &b), w.compare(&b, &a).reverse());
        if w.compare(&a, &b) != Ordering::Less && w.compare(&b, &c) != Ordering::Less {
            prop_assert_ne!(w.compare(&a, &c), Ordering::Less);
        }
    }
}
