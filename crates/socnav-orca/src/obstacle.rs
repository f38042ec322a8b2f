//! Static polygon obstacles: the vertex arena RVO2 calls `Obstacle`, and the set of them.
//!
//! RVO2 stores each polygon as a ring of `Obstacle` vertices linked by `next`/`prev`
//! pointers; vertex `v` stands for the edge `v -> v.next`. Here the ring lives in one
//! `Vec<ObstacleVertex>` with indices instead of pointers. Two facts are fixed when a
//! polygon is added and never recomputed (as in RVO2):
//!
//! - `unit_dir` is the normalised direction of the *original* edge (`normalize(next - v)`,
//!   reciprocal division); vertices inserted later by edge splitting copy it;
//! - `is_convex` is `left_of(prev, v, next) >= 0` (always `true` for a 2-vertex segment
//!   obstacle, and for split vertices).
//!
//! `process` hands the arena to the obstacle kd-tree builder, which may append split
//! vertices; afterwards no more polygons may be added.

use crate::error::OrcaError;
use crate::neighbors::NeighborList;
use crate::obstacle_tree::ObstacleTree;
pub(crate) use crate::obstacle_vertex::ObstacleVertex;
use crate::vector::{Vector2, left_of};

/// All obstacle vertices of a simulator and, once processed, their kd-tree.
#[derive(Clone, Debug, Default)]
pub(crate) struct ObstacleSet {
    /// The vertex arena (input vertices in insertion order, then split vertices).
    pub vertices: Vec<ObstacleVertex>,
    tree: ObstacleTree,
    processed: bool,
}

impl ObstacleSet {
    /// Adds one polygon (counter-clockwise, at least 2 vertices) and returns the arena
    /// index of its first vertex, as RVO2's `addObstacle` does.
    pub fn add_polygon(&mut self, polygon: &[Vector2]) -> Result<usize, OrcaError> {
        if self.processed {
            return Err(OrcaError::ObstaclesAlreadyProcessed);
        }
        validate_polygon(polygon)?;
        let n = polygon.len();
        let first = self.vertices.len();
        for i in 0..n {
            let next_i = if i == n - 1 { 0 } else { i + 1 };
            let prev_i = if i == 0 { n - 1 } else { i - 1 };
            let is_convex = if n == 2 {
                true
            } else {
                left_of(polygon[prev_i], polygon[i], polygon[next_i]) >= 0.0
            };
            self.vertices.push(ObstacleVertex {
                point: polygon[i],
                next: first + next_i,
                prev: first + prev_i,
                unit_dir: (polygon[next_i] - polygon[i]).normalize(),
                is_convex,
            });
        }
        Ok(first)
    }

    /// Builds the obstacle kd-tree (may split edges). A second call does nothing.
    pub fn process(&mut self) {
        if self.processed {
            return;
        }
        self.tree = ObstacleTree::build(&mut self.vertices);
        self.processed = true;
    }

    /// Whether `process` has run.
    pub fn is_processed(&self) -> bool {
        self.processed
    }

    /// Number of obstacle kd-tree nodes.
    #[cfg(test)]
    pub fn tree_len(&self) -> usize {
        self.tree.len()
    }

    /// Collects into `out` the edges within `range_sq` (squared point-to-segment distance)
    /// that `position` sees from their outer side, sorted by distance (ties in tree order).
    /// Finds nothing before `process` has run, like RVO2 without `processObstacles`.
    #[inline]
    pub fn query(&self, position: Vector2, range_sq: f32, out: &mut NeighborList) {
        self.tree.query(&self.vertices, position, range_sq, out);
    }
}

/// Rejects polygons RVO2 cannot handle meaningfully: fewer than 2 vertices, non-finite
/// coordinates, repeated consecutive vertices, clockwise (or zero-area) winding.
fn validate_polygon(polygon: &[Vector2]) -> Result<(), OrcaError> {
    let n = polygon.len();
    if n < 2 {
        return Err(OrcaError::TooFewVertices { count: n });
    }
    for (index, v) in polygon.iter().enumerate() {
        if !v.is_finite() {
            return Err(OrcaError::NonFiniteVertex {
                index,
                x: v.x,
                y: v.y,
            });
        }
    }
    for index in 0..n {
        let next = (index + 1) % n;
        if polygon[index] == polygon[next] {
            return Err(OrcaError::DegenerateEdge { index, next });
        }
        if n == 2 {
            break;
        }
    }
    if n >= 3 {
        let mut twice_area = 0.0f64;
        for i in 0..n {
            let a = polygon[i];
            let b = polygon[(i + 1) % n];
            twice_area += f64::from(a.x) * f64::from(b.y) - f64::from(a.y) * f64::from(b.x);
        }
        if twice_area.is_nan() || twice_area <= 0.0 {
            return Err(OrcaError::NotCounterClockwise {
                signed_area: twice_area * 0.5,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32, y: f32) -> Vector2 {
        Vector2::new(x, y)
    }

    #[test]
    fn convexity_is_decided_per_vertex_when_added() {
        // An L-shaped (non-convex) CCW polygon: the reflex vertex is (1, 1).
        let l = [
            v(0.0, 0.0),
            v(2.0, 0.0),
            v(2.0, 1.0),
            v(1.0, 1.0),
            v(1.0, 2.0),
            v(0.0, 2.0),
        ];
        let mut set = ObstacleSet::default();
        assert_eq!(set.add_polygon(&l), Ok(0));
        let convex: Vec<bool> = set.vertices.iter().map(|o| o.is_convex).collect();
        assert_eq!(convex, [true, true, true, false, true, true]);
        // Links form a ring.
        assert_eq!(set.vertices[5].next, 0);
        assert_eq!(set.vertices[0].prev, 5);
        assert_eq!(set.vertices[0].unit_dir, v(1.0, 0.0));
        // A second polygon's first vertex index is returned.
        assert_eq!(
            set.add_polygon(&[v(5.0, 5.0), v(6.0, 5.0), v(5.0, 6.0)]),
            Ok(6)
        );
    }

    #[test]
    fn collinear_vertex_counts_as_convex() {
        let sq = [
            v(0.0, 0.0),
            v(1.0, 0.0),
            v(2.0, 0.0),
            v(2.0, 2.0),
            v(0.0, 2.0),
        ];
        let mut set = ObstacleSet::default();
        set.add_polygon(&sq).unwrap();
        assert!(set.vertices[1].is_convex);
    }

    #[test]
    fn two_vertex_segment_is_convex_both_ends() {
        let mut set = ObstacleSet::default();
        set.add_polygon(&[v(0.0, 0.0), v(3.0, 0.0)]).unwrap();
        assert!(set.vertices.iter().all(|o| o.is_convex));
        assert_eq!(set.vertices[0].next, 1);
        assert_eq!(set.vertices[1].next, 0);
        assert_eq!(set.vertices[1].unit_dir, v(-1.0, 0.0));
    }

    #[test]
    fn invalid_polygons_are_rejected() {
        let mut set = ObstacleSet::default();
        assert_eq!(
            set.add_polygon(&[v(0.0, 0.0)]),
            Err(OrcaError::TooFewVertices { count: 1 })
        );
        assert!(matches!(
            set.add_polygon(&[v(0.0, 0.0), v(f32::NAN, 0.0)]),
            Err(OrcaError::NonFiniteVertex { index: 1, .. })
        ));
        assert_eq!(
            set.add_polygon(&[v(0.0, 0.0), v(1.0, 0.0), v(1.0, 0.0)]),
            Err(OrcaError::DegenerateEdge { index: 1, next: 2 })
        );
        // Clockwise square.
        assert!(matches!(
            set.add_polygon(&[v(0.0, 0.0), v(0.0, 1.0), v(1.0, 1.0), v(1.0, 0.0)]),
            Err(OrcaError::NotCounterClockwise { .. })
        ));
        set.process();
        assert_eq!(
            set.add_polygon(&[v(0.0, 0.0), v(1.0, 0.0), v(0.0, 1.0)]),
            Err(OrcaError::ObstaclesAlreadyProcessed)
        );
    }
}
