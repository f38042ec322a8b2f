//! Plane geometry in f64: the vector type of the world and the distance queries the step
//! needs (point–segment, segment–segment, segment–polygon, point in polygon).
//!
//! `point_to_segment_dist` follows CrowdNav's arithmetic operation for operation (it decides
//! collisions and the Danger distance), so outcomes agree with CrowdNav at the last bit.

use serde::{Deserialize, Serialize};
use std::ops::{Add, Mul, Neg, Sub};

/// A 2-D vector / point in metres (or m/s), f64.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vec2 {
    /// x component.
    pub x: f64,
    /// y component.
    pub y: f64,
}

impl Vec2 {
    /// The zero vector.
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    /// Builds a vector.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// Euclidean length, computed as NumPy's `norm` does: `sqrt(x*x + y*y)`.
    pub fn norm(self) -> f64 {
        (self.x * self.x + self.y * self.y).sqrt()
    }

    /// Squared length.
    pub fn norm_sq(self) -> f64 {
        self.x * self.x + self.y * self.y
    }

    /// Dot product.
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }

    /// 2-D cross product (z of the 3-D cross product).
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }

    /// Distance to another point.
    pub fn distance(self, o: Vec2) -> f64 {
        (self - o).norm()
    }

    /// Rotates the vector by `angle` radians (counter-clockwise).
    pub fn rotated(self, angle: f64) -> Vec2 {
        let (s, c) = angle.sin_cos();
        Vec2::new(self.x * c - self.y * s, self.x * s + self.y * c)
    }

    /// True when both components are finite.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }

    /// The float32 vector handed to ORCA (each component rounded to nearest, as Python-RVO2 does).
    pub fn to_orca(self) -> socnav_orca::Vector2 {
        socnav_orca::Vector2::new(self.x as f32, self.y as f32)
    }

    /// Widens an ORCA float32 vector.
    pub fn from_orca(v: socnav_orca::Vector2) -> Vec2 {
        Vec2::new(v.x as f64, v.y as f64)
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, s: f64) -> Vec2 {
        Vec2::new(self.x * s, self.y * s)
    }
}

/// Distance from point `p` to the segment `[a, b]`, with CrowdNav's operation order
/// (projection parameter clamped to [0, 1]; a degenerate segment is a point).
pub fn point_to_segment_dist(a: Vec2, b: Vec2, p: Vec2) -> f64 {
    let px = b.x - a.x;
    let py = b.y - a.y;
    if px == 0.0 && py == 0.0 {
        return Vec2::new(p.x - a.x, p.y - a.y).norm();
    }
    let u = ((p.x - a.x) * px + (p.y - a.y) * py) / (px * px + py * py);
    let u = u.clamp(0.0, 1.0);
    let x = a.x + u * px;
    let y = a.y + u * py;
    Vec2::new(x - p.x, y - p.y).norm()
}

/// True when the closed segments `[a, b]` and `[c, d]` intersect.
pub fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let d1 = (b - a).cross(c - a);
    let d2 = (b - a).cross(d - a);
    let d3 = (d - c).cross(a - c);
    let d4 = (d - c).cross(b - c);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2, cr: f64| {
        cr == 0.0
            && r.x >= p.x.min(q.x)
            && r.x <= p.x.max(q.x)
            && r.y >= p.y.min(q.y)
            && r.y <= p.y.max(q.y)
    };
    on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4)
}

/// Smallest distance between the closed segments `[a, b]` and `[c, d]` (0 if they cross).
pub fn segment_segment_dist(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> f64 {
    if segments_intersect(a, b, c, d) {
        return 0.0;
    }
    point_to_segment_dist(c, d, a)
        .min(point_to_segment_dist(c, d, b))
        .min(point_to_segment_dist(a, b, c))
        .min(point_to_segment_dist(a, b, d))
}

/// True when `p` lies inside the polygon (even–odd rule; boundary points may go either way).
pub fn point_in_polygon(p: Vec2, vertices: &[Vec2]) -> bool {
    let mut inside = false;
    let n = vertices.len();
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (vi, vj) = (vertices[i], vertices[j]);
        if (vi.y > p.y) != (vj.y > p.y) {
            let x_cross = vj.x + (p.y - vj.y) / (vi.y - vj.y) * (vi.x - vj.x);
            if p.x < x_cross {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Smallest distance from the segment `[a, b]` to a closed polygon (0 when the segment
/// touches or lies inside it).
pub fn segment_polygon_dist(a: Vec2, b: Vec2, vertices: &[Vec2]) -> f64 {
    if point_in_polygon(a, vertices) || point_in_polygon(b, vertices) {
        return 0.0;
    }
    let n = vertices.len();
    let mut best = f64::INFINITY;
    for i in 0..n {
        let (c, d) = (vertices[i], vertices[(i + 1) % n]);
        best = best.min(segment_segment_dist(a, b, c, d));
    }
    best
}

/// Twice the signed area of a polygon (positive for counter-clockwise vertex order).
pub fn signed_area2(vertices: &[Vec2]) -> f64 {
    let n = vertices.len();
    (0..n)
        .map(|i| vertices[i].cross(vertices[(i + 1) % n]))
        .sum()
}

/// True when two non-adjacent edges of the polygon cross (a self-intersecting outline).
pub fn polygon_self_intersects(vertices: &[Vec2]) -> bool {
    let n = vertices.len();
    for i in 0..n {
        for j in (i + 1)..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                continue;
            }
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            let (c, d) = (vertices[j], vertices[(j + 1) % n]);
            if segments_intersect(a, b, c, d) {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_to_segment_distance_known_values() {
        let a = Vec2::new(0.0, 0.0);
        let b = Vec2::new(2.0, 0.0);
        assert_eq!(point_to_segment_dist(a, b, Vec2::new(1.0, 1.0)), 1.0);
        assert_eq!(point_to_segment_dist(a, b, Vec2::new(-3.0, 4.0)), 5.0);
        assert_eq!(point_to_segment_dist(a, b, Vec2::new(5.0, 4.0)), 5.0);
        assert_eq!(point_to_segment_dist(a, a, Vec2::new(3.0, 4.0)), 5.0);
    }

    #[test]
    fn segment_distances_and_crossings() {
        let o = Vec2::ZERO;
        assert!(segments_intersect(
            o,
            Vec2::new(2.0, 2.0),
            Vec2::new(0.0, 2.0),
            Vec2::new(2.0, 0.0)
        ));
        assert_eq!(
            segment_segment_dist(
                o,
                Vec2::new(1.0, 0.0),
                Vec2::new(0.0, 1.0),
                Vec2::new(1.0, 1.0)
            ),
            1.0
        );
        assert!(segments_intersect(
            o,
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(2.0, 0.0)
        ));
    }

    #[test]
    fn polygon_queries_on_unit_square() {
        let sq = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        assert!(point_in_polygon(Vec2::new(0.5, 0.5), &sq));
        assert!(!point_in_polygon(Vec2::new(1.5, 0.5), &sq));
        assert_eq!(signed_area2(&sq), 2.0);
        assert_eq!(
            segment_polygon_dist(Vec2::new(2.0, 0.5), Vec2::new(3.0, 0.5), &sq),
            1.0
        );
        assert_eq!(
            segment_polygon_dist(Vec2::new(0.2, 0.2), Vec2::new(0.3, 0.3), &sq),
            0.0
        );
        assert!(!polygon_self_intersects(&sq));
        let bow = [sq[0], sq[2], sq[1], sq[3]];
        assert!(polygon_self_intersects(&bow));
    }
}
