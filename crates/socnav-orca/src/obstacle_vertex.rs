//! [`ObstacleVertex`], one vertex of RVO2's obstacle ring (RVO2's `Obstacle`): what the
//! obstacle set stores and the kd-tree and the ORCA lines read. Its own module so that the
//! set (which owns the tree) and the tree (which reads vertices) do not import each other.

use crate::vector::Vector2;

/// One obstacle vertex, standing for the edge from `point` to `vertices[next].point`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ObstacleVertex {
    /// The vertex position.
    pub point: Vector2,
    /// Index of the next vertex of the polygon (counter-clockwise).
    pub next: usize,
    /// Index of the previous vertex of the polygon.
    pub prev: usize,
    /// Unit direction of the original edge leaving this vertex.
    pub unit_dir: Vector2,
    /// Whether the polygon is convex at this vertex.
    pub is_convex: bool,
}
