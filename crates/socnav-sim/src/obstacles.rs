//! Static polygon obstacles, validated once.
//!
//! [`Obstacles`] can only be built from polygons that every consumer accepts: at least 3
//! finite vertices, counter-clockwise with positive area, no self-intersection, and no edge
//! that collapses to a point in float32 (the ORCA solver's own check is run on the float32
//! vertices, so the solvers built from an `Obstacles` never reject one of its polygons).

use crate::error::ConfigError;
use crate::geometry::{Vec2, polygon_self_intersects, signed_area2};
use socnav_orca::{Simulator, Vector2};

/// A validated set of counter-clockwise polygons.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Obstacles {
    polygons: Vec<Vec<Vec2>>,
}

fn invalid(i: usize, value: impl std::fmt::Display, allowed: &str) -> ConfigError {
    ConfigError::OutOfRange {
        field: format!("obstacles[{i}].vertices"),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

impl Obstacles {
    /// No obstacles (CrowdNav's scenarios).
    pub fn none() -> Self {
        Self::default()
    }

    /// Validates the polygons; the error names `obstacles[i].vertices` and what is allowed.
    pub fn new(polygons: Vec<Vec<Vec2>>) -> Result<Self, ConfigError> {
        let mut probe = Simulator::new(0.25);
        if polygons.len() > 1000 {
            return Err(ConfigError::OutOfRange {
                field: "obstacles".into(),
                value: format!("{} polygons", polygons.len()),
                allowed: "at most 1000 polygons".into(),
            });
        }
        for (i, poly) in polygons.iter().enumerate() {
            if poly.len() > 1000 {
                return Err(invalid(
                    i,
                    format!("{} vertices", poly.len()),
                    "at most 1000 vertices",
                ));
            }
            if poly.len() < 3 {
                return Err(invalid(
                    i,
                    format!("{} vertices", poly.len()),
                    "at least 3 vertices",
                ));
            }
            if !poly.iter().all(|v| v.is_finite()) {
                return Err(invalid(i, "a non-finite coordinate", "finite coordinates"));
            }
            let limit = crate::limits::MAX_LENGTH;
            if let Some(v) = poly.iter().find(|v| v.x.abs() > limit || v.y.abs() > limit) {
                return Err(invalid(
                    i,
                    format!("the vertex [{}, {}]", v.x, v.y),
                    "coordinates in [-1e4, 1e4] m",
                ));
            }
            if signed_area2(poly) <= 0.0 {
                return Err(invalid(
                    i,
                    "clockwise or zero-area outline",
                    "counter-clockwise vertex order with positive area",
                ));
            }
            if polygon_self_intersects(poly) {
                return Err(invalid(i, "self-intersecting outline", "a simple polygon"));
            }
            let verts: Vec<Vector2> = poly.iter().map(|v| v.to_orca()).collect();
            probe.add_obstacle(&verts).map_err(|e| {
                invalid(
                    i,
                    e,
                    "distinct consecutive vertices and a counter-clockwise outline in float32",
                )
            })?;
        }
        Ok(Self { polygons })
    }

    /// The polygons.
    pub fn polygons(&self) -> &[Vec<Vec2>] {
        &self.polygons
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.polygons.is_empty()
    }

    /// Adds every polygon to an ORCA simulator and processes its obstacle tree.
    pub fn add_to(&self, sim: &mut Simulator) {
        for poly in &self.polygons {
            let verts: Vec<Vector2> = poly.iter().map(|v| v.to_orca()).collect();
            // Cannot fail: `new` ran the solver's own check on exactly these vertices.
            let added = sim.add_obstacle(&verts);
            debug_assert!(added.is_ok(), "validated obstacle rejected: {added:?}");
        }
        sim.process_obstacles();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<Vec2> {
        vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ]
    }

    #[test]
    fn accepts_a_ccw_square_and_rejects_bad_outlines_by_index() {
        assert!(Obstacles::new(vec![square()]).is_ok());
        let mut cw = square();
        cw.reverse();
        let err = Obstacles::new(vec![square(), cw]).unwrap_err().to_string();
        assert!(
            err.contains("obstacles[1].vertices") && err.contains("counter-clockwise"),
            "{err}"
        );
        // Two vertices that differ in f64 but round to the same float32 point.
        let mut tiny = square();
        tiny.insert(2, Vec2::new(1.0 + 1e-9, 0.0));
        let err = Obstacles::new(vec![tiny]).unwrap_err().to_string();
        assert!(
            err.contains("obstacles[0].vertices") && err.contains("distinct"),
            "{err}"
        );
    }
}
