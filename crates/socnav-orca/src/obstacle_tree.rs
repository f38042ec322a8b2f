//! The obstacle kd-tree (RVO2's `buildObstacleTree` / `queryObstacleTreeRecursive`).
//!
//! Each node holds one edge; its left subtree holds the edges on the left of that edge's
//! line (within `RVO_EPSILON`), its right subtree those on the right. The builder picks, in
//! array order, the edge whose split is most balanced (lexicographic on
//! `(max(left, right), min(left, right))`, the first strictly better one wins; the inner
//! count stops early once it cannot win). An edge straddling the chosen line is **split**:
//! a new vertex is computed in float32 at the crossing, appended to the vertex arena
//! (convex, with the original edge's `unit_dir`), and linked into the ring; one half goes
//! to each side. Subtrees are built left first, so splits happen in RVO2's order.
//!
//! The query descends first to the agent's side of each node's line, offers the node's edge
//! only when the agent is strictly on its right (outer) side, and visits the far side only
//! when the squared distance to the infinite line is below the range.

use crate::neighbors::{NeighborList, insert_obstacle};
use crate::obstacle_vertex::ObstacleVertex;
use crate::vector::{RVO_EPSILON, Vector2, det, dist_sq_point_segment, left_of, sqr};

#[derive(Clone, Copy, Debug)]
struct Node {
    /// The arena index of the edge's first vertex.
    vertex: usize,
    left: Option<usize>,
    right: Option<usize>,
}

/// The obstacle kd-tree: nodes in an arena, children by index.
#[derive(Clone, Debug, Default)]
pub(crate) struct ObstacleTree {
    nodes: Vec<Node>,
    root: Option<usize>,
}

/// RVO2 compares `std::pair(max(l, r), min(l, r))` lexicographically.
#[inline]
fn balance(left: usize, right: usize) -> (usize, usize) {
    (left.max(right), left.min(right))
}

impl ObstacleTree {
    /// Builds the tree over every vertex in `vertices` (in arena order), splitting edges
    /// and appending the new vertices to `vertices`.
    pub fn build(vertices: &mut Vec<ObstacleVertex>) -> Self {
        let mut tree = ObstacleTree::default();
        let all: Vec<usize> = (0..vertices.len()).collect();
        tree.root = tree.build_recursive(vertices, &all);
        tree
    }

    fn build_recursive(
        &mut self,
        vertices: &mut Vec<ObstacleVertex>,
        edges: &[usize],
    ) -> Option<usize> {
        if edges.is_empty() {
            return None;
        }
        let node_index = self.nodes.len();
        self.nodes.push(Node {
            vertex: edges[0],
            left: None,
            right: None,
        });

        let mut optimal_split = 0;
        let mut min_left = edges.len();
        let mut min_right = edges.len();
        for (i, &edge_i) in edges.iter().enumerate() {
            let mut left_size = 0;
            let mut right_size = 0;
            let i1 = vertices[edge_i].point;
            let i2 = vertices[vertices[edge_i].next].point;
            for (j, &edge_j) in edges.iter().enumerate() {
                if i == j {
                    continue;
                }
                let j1 = vertices[edge_j].point;
                let j2 = vertices[vertices[edge_j].next].point;
                let j1_left = left_of(i1, i2, j1);
                let j2_left = left_of(i1, i2, j2);
                if j1_left >= -RVO_EPSILON && j2_left >= -RVO_EPSILON {
                    left_size += 1;
                } else if j1_left <= RVO_EPSILON && j2_left <= RVO_EPSILON {
                    right_size += 1;
                } else {
                    left_size += 1;
                    right_size += 1;
                }
                if balance(left_size, right_size) >= balance(min_left, min_right) {
                    break;
                }
            }
            if balance(left_size, right_size) < balance(min_left, min_right) {
                min_left = left_size;
                min_right = right_size;
                optimal_split = i;
            }
        }

        let mut left_edges = Vec::with_capacity(min_left);
        let mut right_edges = Vec::with_capacity(min_right);
        let edge_i = edges[optimal_split];
        let i1 = vertices[edge_i].point;
        let i2 = vertices[vertices[edge_i].next].point;
        for (j, &edge_j) in edges.iter().enumerate() {
            if j == optimal_split {
                continue;
            }
            let j2_index = vertices[edge_j].next;
            let j1 = vertices[edge_j].point;
            let j2 = vertices[j2_index].point;
            let j1_left = left_of(i1, i2, j1);
            let j2_left = left_of(i1, i2, j2);
            if j1_left >= -RVO_EPSILON && j2_left >= -RVO_EPSILON {
                left_edges.push(edge_j);
            } else if j1_left <= RVO_EPSILON && j2_left <= RVO_EPSILON {
                right_edges.push(edge_j);
            } else {
                // Split edge j at its crossing with the line through edge i.
                let t = det(i2 - i1, j1 - i1) / det(i2 - i1, j1 - j2);
                let split_point = j1 + t * (j2 - j1);
                let new_index = vertices.len();
                vertices.push(ObstacleVertex {
                    point: split_point,
                    next: j2_index,
                    prev: edge_j,
                    unit_dir: vertices[edge_j].unit_dir,
                    is_convex: true,
                });
                vertices[edge_j].next = new_index;
                vertices[j2_index].prev = new_index;
                if j1_left > 0.0 {
                    left_edges.push(edge_j);
                    right_edges.push(new_index);
                } else {
                    right_edges.push(edge_j);
                    left_edges.push(new_index);
                }
            }
        }

        self.nodes[node_index].vertex = edge_i;
        let left = self.build_recursive(vertices, &left_edges);
        let right = self.build_recursive(vertices, &right_edges);
        self.nodes[node_index].left = left;
        self.nodes[node_index].right = right;
        Some(node_index)
    }

    /// Obstacle-neighbour query for an agent at `position` (see the module docs).
    pub fn query(
        &self,
        vertices: &[ObstacleVertex],
        position: Vector2,
        range_sq: f32,
        out: &mut NeighborList,
    ) {
        self.query_recursive(vertices, position, range_sq, self.root, out);
    }

    fn query_recursive(
        &self,
        vertices: &[ObstacleVertex],
        position: Vector2,
        range_sq: f32,
        node: Option<usize>,
        out: &mut NeighborList,
    ) {
        let Some(node) = node else {
            return;
        };
        let node = self.nodes[node];
        let v1 = &vertices[node.vertex];
        let p1 = v1.point;
        let p2 = vertices[v1.next].point;
        let agent_left_of_line = left_of(p1, p2, position);
        let (near, far) = if agent_left_of_line >= 0.0 {
            (node.left, node.right)
        } else {
            (node.right, node.left)
        };
        self.query_recursive(vertices, position, range_sq, near, out);
        let dist_sq_line = sqr(agent_left_of_line) / (p2 - p1).abs_sq();
        if dist_sq_line < range_sq {
            if agent_left_of_line < 0.0 {
                // The agent is on the edge's outer side and can see it.
                let dist_sq = dist_sq_point_segment(p1, p2, position);
                if dist_sq < range_sq {
                    insert_obstacle(out, dist_sq, node.vertex);
                }
            }
            self.query_recursive(vertices, position, range_sq, far, out);
        }
    }

    /// Number of nodes (one per edge after splitting).
    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.nodes.len()
    }
}

#[cfg(test)]
mod tests {
    use crate::obstacle::ObstacleSet;
    use crate::vector::Vector2;

    fn v(x: f32, y: f32) -> Vector2 {
        Vector2::new(x, y)
    }

    #[test]
    fn straddling_edge_is_split_into_two_vertices() {
        // A long thin rectangle below, and a triangle whose edges' lines cut it.
        let mut set = ObstacleSet::default();
        set.add_polygon(&[v(-3.0, -1.0), v(3.0, -1.0), v(3.0, -0.5), v(-3.0, -0.5)])
            .unwrap();
        set.add_polygon(&[v(0.0, 1.0), v(1.0, 2.0), v(-1.0, 2.0)])
            .unwrap();
        set.process();
        // Every edge ends up in exactly one node; splits add vertices (and nodes).
        assert!(set.vertices.len() >= 7);
        assert_eq!(set.tree_len(), set.vertices.len());
        // The ring stays consistent after splitting.
        for (i, o) in set.vertices.iter().enumerate() {
            assert_eq!(set.vertices[o.next].prev, i);
        }
    }

    #[test]
    fn query_sees_only_outer_side_within_range() {
        let mut set = ObstacleSet::default();
        set.add_polygon(&[v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)])
            .unwrap();
        set.process();
        let mut out = Vec::new();
        // Below the bottom edge (vertex 0): sees only it within range 0.25 (0.5 m).
        set.query(v(0.5, -0.2), 0.25, &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].1, 0);
        assert!((out[0].0 - 0.04).abs() < 1e-6);
        // Inside the square: on the inner side of every edge, nothing.
        out.clear();
        set.query(v(0.5, 0.5), 100.0, &mut out);
        assert!(out.is_empty());
    }
}
