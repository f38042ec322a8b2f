//! Spaces: what Gymnasium's `observation_space` and `action_space` declare, in the three
//! shapes socnav's environments use: [`Space::Discrete`] (an index `0..n`, NumPy int64),
//! [`Space::Box`] (float32 with per-element bounds, possibly infinite) and [`Space::Dict`]
//! (named boxes).
//!
//! Every observation is written into one flat `f32` buffer of [`Space::flat_len`] values:
//! a box in row-major (C) order, a dict as its boxes concatenated in declaration order
//! ([`Space::field`] gives each box's range), so a binding can hand out zero-copy NumPy
//! views of one allocation.

use std::ops::Range;

/// A float32 box: `shape`, and a lower and upper bound per element (row-major).
#[derive(Clone, Debug, PartialEq)]
pub struct BoxSpace {
    /// Lower bound of each element (`-inf` for none).
    pub low: Vec<f32>,
    /// Upper bound of each element (`inf` for none).
    pub high: Vec<f32>,
    /// Dimensions, row-major.
    pub shape: Vec<usize>,
}

impl BoxSpace {
    /// A box whose elements all share the bounds `[low, high]`.
    pub fn uniform(low: f32, high: f32, shape: &[usize]) -> Self {
        let n = shape.iter().product();
        Self {
            low: vec![low; n],
            high: vec![high; n],
            shape: shape.to_vec(),
        }
    }

    /// A box of `rows` rows that each have the per-column bounds `columns` (`(low, high)`);
    /// with `rows = None` the box is the single row (shape `[columns.len()]`).
    pub fn rows(columns: &[(f32, f32)], rows: Option<usize>) -> Self {
        let n = rows.unwrap_or(1);
        let low = (0..n).flat_map(|_| columns.iter().map(|c| c.0)).collect();
        let high = (0..n).flat_map(|_| columns.iter().map(|c| c.1)).collect();
        let shape = match rows {
            Some(r) => vec![r, columns.len()],
            None => vec![columns.len()],
        };
        Self { low, high, shape }
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.low.len()
    }

    /// True for a box without elements (a zero dimension).
    pub fn is_empty(&self) -> bool {
        self.low.is_empty()
    }

    /// True when `x` has the box's length and every element lies within its bounds
    /// (NaN never does).
    pub fn contains(&self, x: &[f32]) -> bool {
        x.len() == self.len()
            && x.iter()
                .zip(self.low.iter().zip(&self.high))
                .all(|(v, (lo, hi))| *lo <= *v && *v <= *hi)
    }
}

/// An observation or action space.
#[derive(Clone, Debug, PartialEq)]
pub enum Space {
    /// An index `0..n` (NumPy int64; one value in a flat buffer).
    Discrete {
        /// Number of choices.
        n: usize,
    },
    /// A float32 box.
    Box(BoxSpace),
    /// Named float32 boxes, in declaration order.
    Dict(Vec<(String, BoxSpace)>),
}

impl Space {
    /// Values one element of the space takes in a flat buffer.
    pub fn flat_len(&self) -> usize {
        match self {
            Space::Discrete { .. } => 1,
            Space::Box(b) => b.len(),
            Space::Dict(fields) => fields.iter().map(|(_, b)| b.len()).sum(),
        }
    }

    /// The shape Gymnasium declares: `[]` for a discrete space, the box's shape, or
    /// `None` for a dict (each field has its own, [`Space::field`]).
    pub fn shape(&self) -> Option<&[usize]> {
        match self {
            Space::Discrete { .. } => Some(&[]),
            Space::Box(b) => Some(&b.shape),
            Space::Dict(_) => None,
        }
    }

    /// The number of choices of a discrete space.
    pub fn n(&self) -> Option<usize> {
        match self {
            Space::Discrete { n } => Some(*n),
            _ => None,
        }
    }

    /// A dict field's box and its range in the flat buffer.
    pub fn field(&self, name: &str) -> Option<(Range<usize>, &BoxSpace)> {
        let Space::Dict(fields) = self else {
            return None;
        };
        let mut start = 0;
        for (key, b) in fields {
            if key == name {
                return Some((start..start + b.len(), b));
            }
            start += b.len();
        }
        None
    }

    /// A dict field's values within a flat observation.
    pub fn slice<'a>(&self, name: &str, flat: &'a [f32]) -> Option<&'a [f32]> {
        let (range, _) = self.field(name)?;
        flat.get(range)
    }

    /// The dict's field names, in order (empty for other spaces).
    pub fn keys(&self) -> Vec<&str> {
        match self {
            Space::Dict(fields) => fields.iter().map(|(k, _)| k.as_str()).collect(),
            _ => Vec::new(),
        }
    }

    /// True when the flat values `x` are an element of the space: a discrete space takes
    /// one integral value in `0..n`, a box or dict its bounds element by element.
    pub fn contains(&self, x: &[f32]) -> bool {
        match self {
            Space::Discrete { n } => {
                x.len() == 1 && x[0].fract() == 0.0 && x[0] >= 0.0 && (x[0] as usize) < *n
            }
            Space::Box(b) => b.contains(x),
            Space::Dict(fields) => {
                if x.len() != self.flat_len() {
                    return false;
                }
                let mut start = 0;
                fields.iter().all(|(_, b)| {
                    let ok = b.contains(&x[start..start + b.len()]);
                    start += b.len();
                    ok
                })
            }
        }
    }

    /// True when the discrete index `i` is an element of the space.
    pub fn contains_index(&self, i: i64) -> bool {
        matches!(self, Space::Discrete { n } if i >= 0 && (i as u64) < *n as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dict_fields_are_concatenated_in_declaration_order() {
        let s = Space::Dict(vec![
            ("a".into(), BoxSpace::uniform(0.0, 1.0, &[2])),
            (
                "b".into(),
                BoxSpace::rows(&[(-1.0, 1.0), (0.0, 5.0)], Some(3)),
            ),
        ]);
        assert_eq!(s.flat_len(), 8);
        assert_eq!(s.field("b").unwrap().0, 2..8);
        assert_eq!(s.field("b").unwrap().1.shape, vec![3, 2]);
        assert_eq!(s.keys(), vec!["a", "b"]);
        let x = [0.5, 1.0, -1.0, 5.0, 0.0, 0.0, 1.0, 2.0];
        assert!(s.contains(&x));
        assert_eq!(s.slice("a", &x), Some(&x[..2]));
        let mut bad = x;
        bad[3] = 5.5;
        assert!(!s.contains(&bad));
        assert!(!s.contains(&x[..7]));
    }

    #[test]
    fn box_refuses_nan_and_discrete_refuses_fractions_and_out_of_range() {
        let b = Space::Box(BoxSpace::uniform(f32::NEG_INFINITY, f32::INFINITY, &[2]));
        assert!(b.contains(&[1e30, -1e30]));
        assert!(!b.contains(&[f32::NAN, 0.0]));
        assert_eq!(b.shape(), Some(&[2usize][..]));
        let d = Space::Discrete { n: 81 };
        assert!(d.contains(&[80.0]) && !d.contains(&[81.0]) && !d.contains(&[1.5]));
        assert!(d.contains_index(0) && !d.contains_index(-1) && !d.contains_index(81));
        assert_eq!((d.flat_len(), d.n()), (1, Some(81)));
    }
}
