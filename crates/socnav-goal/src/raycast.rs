//! Ray casts against the shapes of a goal-seeking map: segments, discs, polygons and the
//! inside of the map's bounding box. A ray is `origin + t * dir` with `dir` a unit vector
//! and `t >= 0`; each query returns the smallest `t` at which the ray meets the shape.
//!
//! A ray that starts inside a disc or a polygon hits it at `t = 0` (a sensor pressed
//! against an obstacle reads zero).

use socnav_sim::Vec2;
use socnav_sim::point_in_polygon;

/// Distance along the ray to the closed segment `[a, b]`, if the ray meets it.
pub fn ray_segment(origin: Vec2, dir: Vec2, a: Vec2, b: Vec2) -> Option<f64> {
    let e = b - a;
    let denom = dir.cross(e);
    let w = a - origin;
    if denom.abs() < 1e-12 {
        // Parallel: a hit only when collinear, at the nearer end point in front.
        if w.cross(dir).abs() > 1e-12 {
            return None;
        }
        let (ta, tb) = (w.dot(dir), (b - origin).dot(dir));
        let (lo, hi) = (ta.min(tb), ta.max(tb));
        return if hi < 0.0 { None } else { Some(lo.max(0.0)) };
    }
    let t = w.cross(e) / denom;
    let s = w.cross(dir) / denom;
    if t >= 0.0 && (-1e-12..=1.0 + 1e-12).contains(&s) {
        Some(t)
    } else {
        None
    }
}

/// Distance along the ray to a disc of `radius` around `center` (0 from inside).
pub fn ray_circle(origin: Vec2, dir: Vec2, center: Vec2, radius: f64) -> Option<f64> {
    let m = origin - center;
    let c = m.norm_sq() - radius * radius;
    if c <= 0.0 {
        return Some(0.0);
    }
    let b = m.dot(dir);
    if b > 0.0 {
        return None; // outside and pointing away
    }
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    Some(-b - disc.sqrt())
}

/// Distance along the ray to a closed polygon (0 from inside).
pub fn ray_polygon(origin: Vec2, dir: Vec2, vertices: &[Vec2]) -> Option<f64> {
    if point_in_polygon(origin, vertices) {
        return Some(0.0);
    }
    let n = vertices.len();
    (0..n)
        .filter_map(|i| ray_segment(origin, dir, vertices[i], vertices[(i + 1) % n]))
        .min_by(f64::total_cmp)
}

/// Distance along the ray from a point inside the box `[min, max]` to its boundary (0 when
/// the origin is outside).
pub fn ray_box_inside(origin: Vec2, dir: Vec2, min: Vec2, max: Vec2) -> f64 {
    if origin.x < min.x || origin.y < min.y || origin.x > max.x || origin.y > max.y {
        return 0.0;
    }
    let exit = |o: f64, d: f64, lo: f64, hi: f64| {
        if d > 0.0 {
            (hi - o) / d
        } else if d < 0.0 {
            (lo - o) / d
        } else {
            f64::INFINITY
        }
    };
    exit(origin.x, dir.x, min.x, max.x).min(exit(origin.y, dir.y, min.y, max.y))
}

/// Smallest distance from a point to a polygon's outline.
pub fn point_polygon_edge_dist(p: Vec2, vertices: &[Vec2]) -> f64 {
    let n = vertices.len();
    (0..n)
        .map(|i| socnav_sim::point_to_segment_dist(vertices[i], vertices[(i + 1) % n], p))
        .fold(f64::INFINITY, f64::min)
}

/// True when a disc overlaps a polygon (centre inside, or closer than `radius` to an edge).
pub fn disc_overlaps_polygon(center: Vec2, radius: f64, vertices: &[Vec2]) -> bool {
    point_in_polygon(center, vertices) || point_polygon_edge_dist(center, vertices) < radius
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<Vec2> {
        vec![
            Vec2::new(2.0, -1.0),
            Vec2::new(4.0, -1.0),
            Vec2::new(4.0, 1.0),
            Vec2::new(2.0, 1.0),
        ]
    }

    #[test]
    fn ray_along_x_hits_square_front_face_at_known_distance() {
        let t = ray_polygon(Vec2::ZERO, Vec2::new(1.0, 0.0), &square());
        assert!((t.unwrap() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn ray_pointing_away_misses_square() {
        assert!(ray_polygon(Vec2::ZERO, Vec2::new(-1.0, 0.0), &square()).is_none());
    }

    #[test]
    fn ray_hits_unit_circle_at_distance_minus_radius() {
        let t = ray_circle(Vec2::ZERO, Vec2::new(0.0, 1.0), Vec2::new(0.0, 5.0), 1.0);
        assert!((t.unwrap() - 4.0).abs() < 1e-12);
    }

    #[test]
    fn ray_from_inside_circle_reads_zero() {
        let t = ray_circle(Vec2::new(0.1, 0.0), Vec2::new(1.0, 0.0), Vec2::ZERO, 1.0);
        assert_eq!(t, Some(0.0));
    }

    #[test]
    fn diagonal_ray_exits_box_at_corner_distance() {
        let d = Vec2::new(1.0, 1.0) * (0.5f64).sqrt();
        let t = ray_box_inside(Vec2::new(1.0, 1.0), d, Vec2::ZERO, Vec2::new(2.0, 2.0));
        assert!((t - 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn disc_touching_edge_overlaps_and_far_disc_does_not() {
        assert!(disc_overlaps_polygon(Vec2::new(1.9, 0.0), 0.2, &square()));
        assert!(!disc_overlaps_polygon(Vec2::new(1.5, 0.0), 0.2, &square()));
    }
}
