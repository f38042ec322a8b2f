//! `Vector2`, the float32 2-D vector, and the scalar helpers RVO2 builds on.
//!
//! Every operation here rounds exactly as RVO2's `Vector2.h` / `Definitions.h` do, because
//! the whole crate aims at bit-for-bit agreement with the C++ library:
//!
//! - `v * w` between two vectors is the dot product `x*x' + y*y'` (left to right);
//! - `v / s` is computed as one rounded reciprocal `1/s` followed by two multiplications,
//!   so it is **not** the same as dividing each component by `s`;
//! - [`Vector2::normalize`] is `v / |v|` in that reciprocal form;
//! - `std_max` / `std_min` mirror C++'s `std::max` / `std::min` (which keep the first
//!   argument on ties and on NaN), not Rust's `f32::max` / `f32::min`.
//!
//! No operation uses fused multiply-add; Rust never contracts `a * b + c` on its own.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// RVO2's parallelism / side tolerance `RVO_EPSILON` (`0.00001f`).
pub(crate) const RVO_EPSILON: f32 = 0.00001;

/// A 2-D vector of `f32`, with RVO2's exact rounding behaviour.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Vector2 {
    /// The x component.
    pub x: f32,
    /// The y component.
    pub y: f32,
}

impl Vector2 {
    /// The zero vector.
    pub const ZERO: Vector2 = Vector2 { x: 0.0, y: 0.0 };

    /// Builds a vector from its components.
    #[inline]
    pub const fn new(x: f32, y: f32) -> Self {
        Vector2 { x, y }
    }

    /// Euclidean length, `sqrt(v·v)` with a correctly rounded float32 square root.
    #[inline]
    pub fn abs(self) -> f32 {
        self.abs_sq().sqrt()
    }

    /// Squared length `v·v`.
    #[inline]
    pub fn abs_sq(self) -> f32 {
        self * self
    }

    /// `v / |v|`, computed as RVO2 does (reciprocal of the length, then two products).
    ///
    /// The zero vector gives NaN components, exactly like RVO2; callers avoid that case.
    #[inline]
    pub fn normalize(self) -> Self {
        self / self.abs()
    }

    /// Dot product, identical to `self * other`.
    #[inline]
    pub fn dot(self, other: Vector2) -> f32 {
        self * other
    }

    /// Whether both components are finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }

    /// True when both components have identical bit patterns (`-0.0 != 0.0`, NaN equal to
    /// an identical NaN): the comparison the golden tests use.
    #[inline]
    pub fn bits_eq(self, other: Vector2) -> bool {
        self.x.to_bits() == other.x.to_bits() && self.y.to_bits() == other.y.to_bits()
    }
}

/// The 2-D cross product (determinant) `a.x * b.y - a.y * b.x`.
#[inline]
pub fn det(a: Vector2, b: Vector2) -> f32 {
    a.x * b.y - a.y * b.x
}

/// `x * x`.
#[inline]
pub(crate) fn sqr(x: f32) -> f32 {
    x * x
}

/// Signed area test of RVO2: positive when `c` lies to the left of the directed line
/// `a -> b`; computed as `det(a - c, b - a)`.
#[inline]
pub(crate) fn left_of(a: Vector2, b: Vector2, c: Vector2) -> f32 {
    det(a - c, b - a)
}

/// Squared distance from point `c` to the segment `a b`, in RVO2's operation order.
#[inline]
pub(crate) fn dist_sq_point_segment(a: Vector2, b: Vector2, c: Vector2) -> f32 {
    let r = ((c - a) * (b - a)) / (b - a).abs_sq();
    if r < 0.0 {
        (c - a).abs_sq()
    } else if r > 1.0 {
        (c - b).abs_sq()
    } else {
        (c - (a + r * (b - a))).abs_sq()
    }
}

/// C++ `std::max(a, b)`: `if a < b { b } else { a }`.
#[inline]
pub(crate) fn std_max(a: f32, b: f32) -> f32 {
    if a < b { b } else { a }
}

/// C++ `std::min(a, b)`: `if b < a { b } else { a }`.
#[inline]
pub(crate) fn std_min(a: f32, b: f32) -> f32 {
    if b < a { b } else { a }
}

impl Add for Vector2 {
    type Output = Vector2;
    #[inline]
    fn add(self, o: Vector2) -> Vector2 {
        Vector2::new(self.x + o.x, self.y + o.y)
    }
}

impl Sub for Vector2 {
    type Output = Vector2;
    #[inline]
    fn sub(self, o: Vector2) -> Vector2 {
        Vector2::new(self.x - o.x, self.y - o.y)
    }
}

impl AddAssign for Vector2 {
    #[inline]
    fn add_assign(&mut self, o: Vector2) {
        self.x += o.x;
        self.y += o.y;
    }
}

impl SubAssign for Vector2 {
    #[inline]
    fn sub_assign(&mut self, o: Vector2) {
        self.x -= o.x;
        self.y -= o.y;
    }
}

impl Neg for Vector2 {
    type Output = Vector2;
    #[inline]
    fn neg(self) -> Vector2 {
        Vector2::new(-self.x, -self.y)
    }
}

/// Dot product, as RVO2's `Vector2 * Vector2`.
impl Mul for Vector2 {
    type Output = f32;
    #[inline]
    fn mul(self, o: Vector2) -> f32 {
        self.x * o.x + self.y * o.y
    }
}

impl Mul<f32> for Vector2 {
    type Output = Vector2;
    #[inline]
    fn mul(self, s: f32) -> Vector2 {
        Vector2::new(self.x * s, self.y * s)
    }
}

impl Mul<Vector2> for f32 {
    type Output = Vector2;
    #[inline]
    fn mul(self, v: Vector2) -> Vector2 {
        Vector2::new(self * v.x, self * v.y)
    }
}

/// Division by a scalar through one rounded reciprocal, as RVO2 does.
impl Div<f32> for Vector2 {
    type Output = Vector2;
    #[inline]
    fn div(self, s: f32) -> Vector2 {
        let inv = 1.0 / s;
        Vector2::new(self.x * inv, self.y * inv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn division_uses_a_rounded_reciprocal() {
        // 1/3 rounded, then times 1: differs from a true division for some inputs.
        let v = Vector2::new(1.0, 7.0) / 3.0;
        let inv = 1.0f32 / 3.0;
        assert_eq!(v.x.to_bits(), inv.to_bits());
        assert_eq!(v.y.to_bits(), (7.0f32 * inv).to_bits());
        // Find a case where the two roundings really differ, so the test has teeth.
        let mut found = false;
        for k in 1..1000 {
            let s = k as f32 * 0.37;
            let a = (Vector2::new(1.3, 0.0) / s).x;
            if a.to_bits() != (1.3f32 / s).to_bits() {
                found = true;
                break;
            }
        }
        assert!(
            found,
            "reciprocal division should differ from true division somewhere"
        );
    }

    #[test]
    fn dot_det_and_lengths() {
        let a = Vector2::new(3.0, 4.0);
        let b = Vector2::new(-2.0, 1.0);
        assert_eq!(a * b, -2.0);
        assert_eq!(a.dot(b), -2.0);
        assert_eq!(det(a, b), 3.0 + 8.0);
        assert_eq!(a.abs(), 5.0);
        assert_eq!(a.abs_sq(), 25.0);
        let n = a.normalize();
        assert!((n.abs() - 1.0).abs() < 1e-6);
        assert_eq!(-a, Vector2::new(-3.0, -4.0));
        assert_eq!(a + b, Vector2::new(1.0, 5.0));
        assert_eq!(a - b, Vector2::new(5.0, 3.0));
        assert_eq!(2.0 * a, a * 2.0);
    }

    #[test]
    fn left_of_sign_and_segment_distance() {
        let a = Vector2::new(0.0, 0.0);
        let b = Vector2::new(1.0, 0.0);
        assert!(left_of(a, b, Vector2::new(0.5, 1.0)) > 0.0);
        assert!(left_of(a, b, Vector2::new(0.5, -1.0)) < 0.0);
        assert_eq!(dist_sq_point_segment(a, b, Vector2::new(0.5, 2.0)), 4.0);
        assert_eq!(dist_sq_point_segment(a, b, Vector2::new(-1.0, 0.0)), 1.0);
        assert_eq!(dist_sq_point_segment(a, b, Vector2::new(3.0, 0.0)), 4.0);
    }

    #[test]
    fn std_max_min_keep_first_argument_like_cpp() {
        assert_eq!(std_max(0.0, f32::NAN), 0.0);
        assert!(std_max(f32::NAN, 0.0).is_nan());
        assert_eq!(std_max(0.0, -0.0).to_bits(), 0.0f32.to_bits());
        assert_eq!(std_min(-0.0, 0.0).to_bits(), (-0.0f32).to_bits());
        assert_eq!(std_max(1.0, 2.0), 2.0);
        assert_eq!(std_min(1.0, 2.0), 1.0);
    }
}
