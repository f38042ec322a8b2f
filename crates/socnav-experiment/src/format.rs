//! Table cells both reports share: values with their 95 % intervals, the outcome cells
//! (success, collision, timeout, nav time, discomfort) and the "is the difference clear"
//! note.

use socnav_eval::Metrics;

/// `""` when both 95 % intervals are known and apart, else a note that the difference
/// is not clear (overlapping or unknown intervals).
pub(crate) fn clarity(x: Option<[f64; 2]>, y: Option<[f64; 2]>) -> &'static str {
    match (x, y) {
        (Some(x), Some(y)) if x[1] < y[0] || y[1] < x[0] => "",
        (Some(_), Some(_)) => "; no clear difference: the intervals overlap",
        _ => "; no interval to judge it by",
    }
}

/// A rate with its interval, three decimals.
pub(crate) fn ci(v: f64, c: [f64; 2]) -> String {
    format!("{v:.3} [{:.3}, {:.3}]", c[0], c[1])
}

/// A mean with its interval if known, two decimals; `-` without a value.
pub(crate) fn opt_ci(v: Option<f64>, c: Option<[f64; 2]>) -> String {
    match (v, c) {
        (Some(v), Some(c)) => format!("{v:.2} [{:.2}, {:.2}]", c[0], c[1]),
        (Some(v), None) => format!("{v:.2}"),
        _ => "-".into(),
    }
}

/// The cells both reports share: success, collision, timeout, nav time, discomfort.
pub(crate) fn outcome_cells(m: &Metrics) -> String {
    format!(
        "{} | {} | {:.3} | {} | {}",
        ci(m.success_rate, m.success_rate_ci),
        ci(m.collision_rate, m.collision_rate_ci),
        m.timeout_rate,
        opt_ci(Some(m.nav_time), m.nav_time_ci),
        // Three decimals: the methods and orders differ by thousandths here.
        m.discomfort_frequency_ci.map_or_else(
            || format!("{:.3}", m.discomfort_frequency),
            |c| ci(m.discomfort_frequency, c)
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_difference_is_clear_only_when_both_intervals_are_apart() {
        assert_eq!(clarity(Some([0.1, 0.2]), Some([0.3, 0.4])), "");
        assert_eq!(clarity(Some([0.3, 0.4]), Some([0.1, 0.2])), "");
        assert!(clarity(Some([0.1, 0.3]), Some([0.2, 0.4])).contains("overlap"));
        assert!(clarity(None, Some([0.2, 0.4])).contains("no interval"));
    }

    #[test]
    fn cells_show_values_with_their_intervals() {
        assert_eq!(ci(0.5, [0.25, 0.75]), "0.500 [0.250, 0.750]");
        assert_eq!(opt_ci(Some(1.0), None), "1.00");
        assert_eq!(opt_ci(None, Some([0.0, 1.0])), "-");
    }
}
