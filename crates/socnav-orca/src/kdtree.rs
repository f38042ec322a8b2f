//! The agent kd-tree (RVO2's `buildAgentTree` / `queryAgentTreeRecursive`).
//!
//! The tree owns a permutation `order` of the agent indices and partitions it **in place**
//! on every rebuild; the permutation is kept between rebuilds, exactly like RVO2's
//! `KdTree::agents_` array. Because equal-distance neighbours are kept in visiting order,
//! this carried-over permutation decides which tied neighbours are used.
//!
//! Node layout (as RVO2): `2n - 1` nodes in one array, node 0 is the root, an inner node's
//! left child is `node + 1` and its right child `node + 2 * (left_count)`. A node with at
//! most [`MAX_LEAF_SIZE`] agents is a leaf. An inner node splits at the midpoint of the
//! longer side of its bounding box (ties: split on y); agents strictly below the split value
//! go left, partitioned by swapping from both ends; an empty left part takes one agent.
//!
//! The query visits the child whose bounding box is nearer first (squared distance; on
//! equal distances the right child first), the other only if still within range, and
//! scans a leaf in array order.
//!
//! A copy of each agent's position is kept in tree order (`positions`) so leaf scans read
//! contiguous memory; it holds exactly the values in the agent states, so results are
//! unaffected.

use crate::neighbors::{NeighborList, insert_agent};
use crate::params::AgentState;
use crate::vector::{Vector2, sqr, std_max, std_min};

/// Leaves hold at most this many agents (RVO2's `MAX_LEAF_SIZE`).
pub(crate) const MAX_LEAF_SIZE: usize = 10;

#[derive(Clone, Copy, Debug, Default)]
struct Node {
    begin: usize,
    end: usize,
    left: usize,
    right: usize,
    min_x: f32,
    max_x: f32,
    min_y: f32,
    max_y: f32,
}

impl Node {
    /// Squared distance from `p` to the node's bounding box, in RVO2's summation order.
    #[inline]
    fn dist_sq(&self, p: Vector2) -> f32 {
        sqr(std_max(0.0, self.min_x - p.x))
            + sqr(std_max(0.0, p.x - self.max_x))
            + sqr(std_max(0.0, self.min_y - p.y))
            + sqr(std_max(0.0, p.y - self.max_y))
    }
}

/// The agent kd-tree with its persistent agent permutation.
#[derive(Clone, Debug, Default)]
pub(crate) struct AgentTree {
    /// Agent indices in tree order.
    order: Vec<usize>,
    /// `positions[k]` is the position of agent `order[k]` at the last rebuild.
    positions: Vec<Vector2>,
    nodes: Vec<Node>,
}

impl AgentTree {
    /// Forgets the permutation (the next build starts in agent index order).
    pub fn reset(&mut self) {
        self.order.clear();
        self.positions.clear();
        self.nodes.clear();
    }

    /// Agent indices in the current tree order.
    pub fn order(&self) -> &[usize] {
        &self.order
    }

    /// Rebuilds the tree from the agents' current positions.
    ///
    /// If agents were added since the last build, their indices are appended to the
    /// permutation (as RVO2 appends new agents to `KdTree::agents_`); if the count shrank
    /// (not possible through the public API except by `reset`), the permutation restarts in
    /// index order.
    pub fn build(&mut self, agents: &[AgentState]) {
        let n = agents.len();
        if self.order.len() > n {
            self.reset();
        }
        if self.order.len() < n {
            let old = self.order.len();
            self.order.extend(old..n);
            self.nodes.resize(2 * n - 1, Node::default());
        }
        self.positions.clear();
        self.positions
            .extend(self.order.iter().map(|&i| agents[i].position));
        if n > 0 {
            self.build_recursive(0, n, 0);
        }
    }

    fn build_recursive(&mut self, begin: usize, end: usize, node: usize) {
        let first = self.positions[begin];
        let (mut min_x, mut max_x, mut min_y, mut max_y) = (first.x, first.x, first.y, first.y);
        for p in &self.positions[begin + 1..end] {
            max_x = std_max(max_x, p.x);
            min_x = std_min(min_x, p.x);
            max_y = std_max(max_y, p.y);
            min_y = std_min(min_y, p.y);
        }
        {
            let n = &mut self.nodes[node];
            n.begin = begin;
            n.end = end;
            n.min_x = min_x;
            n.max_x = max_x;
            n.min_y = min_y;
            n.max_y = max_y;
        }
        if end - begin <= MAX_LEAF_SIZE {
            return;
        }
        let is_vertical = max_x - min_x > max_y - min_y;
        let split_value = if is_vertical {
            0.5 * (max_x + min_x)
        } else {
            0.5 * (max_y + min_y)
        };
        let coord = |p: Vector2| if is_vertical { p.x } else { p.y };

        let mut left = begin;
        let mut right = end;
        while left < right {
            while left < right && coord(self.positions[left]) < split_value {
                left += 1;
            }
            while right > left && coord(self.positions[right - 1]) >= split_value {
                right -= 1;
            }
            if left < right {
                self.positions.swap(left, right - 1);
                self.order.swap(left, right - 1);
                left += 1;
                right -= 1;
            }
        }
        if left == begin {
            left += 1;
        }
        let left_child = node + 1;
        let right_child = node + 2 * (left - begin);
        self.nodes[node].left = left_child;
        self.nodes[node].right = right_child;
        self.build_recursive(begin, left, left_child);
        self.build_recursive(left, end, right_child);
    }

    /// Collects the (at most `max_neighbors >= 1`) nearest agents to agent `self_index`
    /// at `position` with squared distance `< *range_sq`; `*range_sq` shrinks as the list
    /// fills, as in RVO2.
    #[inline]
    pub fn query(
        &self,
        self_index: usize,
        position: Vector2,
        max_neighbors: usize,
        range_sq: &mut f32,
        out: &mut NeighborList,
    ) {
        self.query_recursive(self_index, position, max_neighbors, range_sq, 0, out);
    }

    fn query_recursive(
        &self,
        self_index: usize,
        position: Vector2,
        max_neighbors: usize,
        range_sq: &mut f32,
        node: usize,
        out: &mut NeighborList,
    ) {
        let n = &self.nodes[node];
        if n.end - n.begin <= MAX_LEAF_SIZE {
            for k in n.begin..n.end {
                let other = self.order[k];
                if other == self_index {
                    continue;
                }
                let dist_sq = (position - self.positions[k]).abs_sq();
                if dist_sq < *range_sq {
                    insert_agent(out, max_neighbors, dist_sq, other, range_sq);
                }
            }
            return;
        }
        let dist_left = self.nodes[n.left].dist_sq(position);
        let dist_right = self.nodes[n.right].dist_sq(position);
        let (near, dist_near, far, dist_far) = if dist_left < dist_right {
            (n.left, dist_left, n.right, dist_right)
        } else {
            (n.right, dist_right, n.left, dist_left)
        };
        if dist_near < *range_sq {
            self.query_recursive(self_index, position, max_neighbors, range_sq, near, out);
            if dist_far < *range_sq {
                self.query_recursive(self_index, position, max_neighbors, range_sq, far, out);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::AgentParams;

    fn agents(points: &[(f32, f32)]) -> Vec<AgentState> {
        points
            .iter()
            .map(|&(x, y)| AgentState::new(Vector2::new(x, y), AgentParams::CROWDNAV))
            .collect()
    }

    #[test]
    fn small_sets_are_one_leaf_in_index_order() {
        let a = agents(&[(3.0, 0.0), (1.0, 0.0), (2.0, 0.0)]);
        let mut tree = AgentTree::default();
        tree.build(&a);
        assert_eq!(tree.order(), &[0, 1, 2]);
    }

    #[test]
    fn partition_permutes_in_place_and_carries_over() {
        // 12 agents on a line, in descending x: the root splits on x.
        let pts: Vec<(f32, f32)> = (0..12).map(|i| ((11 - i) as f32, 0.0)).collect();
        let a = agents(&pts);
        let mut tree = AgentTree::default();
        tree.build(&a);
        let first = tree.order().to_vec();
        assert_ne!(first, (0..12).collect::<Vec<_>>());
        let mut sorted = first.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..12).collect::<Vec<_>>());
        // Rebuilding from the same positions leaves the permutation as it is.
        tree.build(&a);
        assert_eq!(tree.order(), &first[..]);
        // The lower half (x < 5.5) comes first.
        for &i in &first[..6] {
            assert!(a[i].position.x < 5.5);
        }
    }

    #[test]
    fn query_finds_k_nearest_excluding_self() {
        let pts: Vec<(f32, f32)> = (0..30).map(|i| ((i % 6) as f32, (i / 6) as f32)).collect();
        let a = agents(&pts);
        let mut tree = AgentTree::default();
        tree.build(&a);
        let mut out = Vec::new();
        let mut range = 100.0;
        tree.query(0, a[0].position, 3, &mut range, &mut out);
        let mut idx: Vec<usize> = out.iter().map(|e| e.1).collect();
        idx.sort_unstable();
        // Neighbours of (0,0): (1,0) = 1, (0,1) = 6 at distance 1, then (1,1) = 7.
        assert_eq!(idx, vec![1, 6, 7]);
        assert_eq!(range, 2.0);
    }
}
