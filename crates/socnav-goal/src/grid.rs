//! An occupancy grid of the robot centre's free space around static obstacles (the
//! polygons and walls inflated by the robot radius): reachability checks for map
//! validation and shortest paths (8-connected Dijkstra) for the scripted expert.

use crate::aabb::Aabb;
use crate::raycast::disc_overlaps_polygon;
use socnav_sim::Vec2;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

/// Free / blocked cells over the map's bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct OccupancyGrid {
    origin: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    blocked: Vec<bool>,
}

const NEIGHBOURS: [(i64, i64, f64); 8] = [
    (1, 0, 1.0),
    (-1, 0, 1.0),
    (0, 1, 1.0),
    (0, -1, 1.0),
    (1, 1, std::f64::consts::SQRT_2),
    (1, -1, std::f64::consts::SQRT_2),
    (-1, 1, std::f64::consts::SQRT_2),
    (-1, -1, std::f64::consts::SQRT_2),
];

impl OccupancyGrid {
    /// Marks a cell blocked when a disc of `radius` at its centre leaves the bounds or
    /// overlaps a polygon.
    pub fn build(bounds: Aabb, polygons: &[Vec<Vec2>], radius: f64, cell: f64) -> Self {
        let nx = (((bounds.max.x - bounds.min.x) / cell).ceil() as usize).max(1);
        let ny = (((bounds.max.y - bounds.min.y) / cell).ceil() as usize).max(1);
        let boxes: Vec<Aabb> = polygons
            .iter()
            .map(|p| {
                let lo = p.iter().fold(Vec2::new(f64::MAX, f64::MAX), |a, v| {
                    Vec2::new(a.x.min(v.x), a.y.min(v.y))
                });
                let hi = p.iter().fold(Vec2::new(f64::MIN, f64::MIN), |a, v| {
                    Vec2::new(a.x.max(v.x), a.y.max(v.y))
                });
                Aabb {
                    min: lo - Vec2::new(radius, radius),
                    max: hi + Vec2::new(radius, radius),
                }
            })
            .collect();
        let centre = |i: usize, j: usize| {
            Vec2::new(
                bounds.min.x + (i as f64 + 0.5) * cell,
                bounds.min.y + (j as f64 + 0.5) * cell,
            )
        };
        let mut blocked = vec![false; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let c = centre(i, j);
                blocked[j * nx + i] = c.x - radius < bounds.min.x
                    || c.y - radius < bounds.min.y
                    || c.x + radius > bounds.max.x
                    || c.y + radius > bounds.max.y;
            }
        }
        // Each polygon marks only the cells of its inflated box (the same cells as testing
        // every polygon at every cell, in time proportional to the boxes' area).
        let index = |v: f64, lo: f64, n: usize| {
            (((v - lo) / cell - 0.5).max(0.0) as usize).min(n.saturating_sub(1))
        };
        for (p, b) in polygons.iter().zip(&boxes) {
            let (i0, i1) = (
                index(b.min.x, bounds.min.x, nx),
                index(b.max.x, bounds.min.x, nx) + 1,
            );
            let (j0, j1) = (
                index(b.min.y, bounds.min.y, ny),
                index(b.max.y, bounds.min.y, ny) + 1,
            );
            for j in j0..=j1.min(ny - 1) {
                for i in i0..=i1.min(nx - 1) {
                    let k = j * nx + i;
                    if !blocked[k] {
                        let c = centre(i, j);
                        blocked[k] = b.contains(c) && disc_overlaps_polygon(c, radius, p);
                    }
                }
            }
        }
        Self {
            origin: bounds.min,
            cell,
            nx,
            ny,
            blocked,
        }
    }

    /// Cell size, metres.
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.blocked.len()
    }

    /// True when the grid has no cells (never for a built grid).
    pub fn is_empty(&self) -> bool {
        self.blocked.is_empty()
    }

    /// The cell containing `p` (clamped to the grid).
    pub fn cell_of(&self, p: Vec2) -> usize {
        let i = (((p.x - self.origin.x) / self.cell).floor().max(0.0) as usize).min(self.nx - 1);
        let j = (((p.y - self.origin.y) / self.cell).floor().max(0.0) as usize).min(self.ny - 1);
        j * self.nx + i
    }

    /// Centre of a cell.
    pub fn center(&self, idx: usize) -> Vec2 {
        let (i, j) = (idx % self.nx, idx / self.nx);
        Vec2::new(
            self.origin.x + (i as f64 + 0.5) * self.cell,
            self.origin.y + (j as f64 + 0.5) * self.cell,
        )
    }

    /// True when a cell is blocked.
    pub fn is_blocked(&self, idx: usize) -> bool {
        self.blocked[idx]
    }

    /// Free cells whose centres lie in the box.
    pub fn free_cells_in(&self, b: Aabb) -> Vec<usize> {
        (0..self.blocked.len())
            .filter(|&c| !self.blocked[c] && b.contains(self.center(c)))
            .collect()
    }

    fn neighbours(&self, idx: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (i, j) = ((idx % self.nx) as i64, (idx / self.nx) as i64);
        NEIGHBOURS.iter().filter_map(move |&(di, dj, w)| {
            let (a, b) = (i + di, j + dj);
            if a < 0 || b < 0 || a >= self.nx as i64 || b >= self.ny as i64 {
                return None;
            }
            let n = b as usize * self.nx + a as usize;
            // Diagonal moves may not cut a blocked corner.
            let corner_a = j as usize * self.nx + a as usize;
            let corner_b = b as usize * self.nx + i as usize;
            if self.blocked[n]
                || (di != 0 && dj != 0 && (self.blocked[corner_a] || self.blocked[corner_b]))
            {
                None
            } else {
                Some((n, w * self.cell))
            }
        })
    }

    /// Free cells connected to any of `seeds` (breadth-first, 8-connected).
    pub fn reachable_from(&self, seeds: &[usize]) -> Vec<bool> {
        let mut seen = vec![false; self.blocked.len()];
        let mut queue: VecDeque<usize> = VecDeque::new();
        for &s in seeds {
            if !self.blocked[s] && !seen[s] {
                seen[s] = true;
                queue.push_back(s);
            }
        }
        while let Some(c) = queue.pop_front() {
            for (n, _) in self.neighbours(c) {
                if !seen[n] {
                    seen[n] = true;
                    queue.push_back(n);
                }
            }
        }
        seen
    }

    /// Path length from every free cell to `goal` (infinite where unreachable).
    pub fn distance_field(&self, goal: Vec2) -> Vec<f64> {
        let mut dist = vec![f64::INFINITY; self.blocked.len()];
        let g = self.cell_of(goal);
        dist[g] = 0.0;
        // Non-negative f64 order equals the order of their bit patterns.
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((0u64, g)));
        while let Some(Reverse((d_bits, c))) = heap.pop() {
            let d = f64::from_bits(d_bits);
            if d > dist[c] {
                continue;
            }
            for (n, w) in self.neighbours(c) {
                let nd = d + w;
                if nd < dist[n] {
                    dist[n] = nd;
                    heap.push(Reverse((nd.to_bits(), n)));
                }
            }
        }
        dist
    }

    /// The shortest grid path from `from` to the goal of `field` (cell centres, ending at
    /// the goal cell); empty when `from`'s cell cannot reach it.
    pub fn path_from(&self, from: Vec2, field: &[f64]) -> Vec<Vec2> {
        let mut c = self.cell_of(from);
        if !field[c].is_finite() {
            // Start just off the free space (e.g. touching an inflated corner): use the
            // nearest reachable neighbour.
            match self.nearest_reachable(c, field) {
                Some(n) => c = n,
                None => return Vec::new(),
            }
        }
        let mut path = vec![self.center(c)];
        while field[c] > 0.0 {
            let next = self
                .neighbours(c)
                .map(|(n, w)| (n, field[n] + w))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(n, _)| n);
            match next {
                Some(n) if field[n] < field[c] => c = n,
                _ => break,
            }
            path.push(self.center(c));
        }
        path
    }

    fn nearest_reachable(&self, c: usize, field: &[f64]) -> Option<usize> {
        let (ci, cj) = ((c % self.nx) as i64, (c / self.nx) as i64);
        for r in 1..20i64 {
            let mut best: Option<(usize, f64)> = None;
            for dj in -r..=r {
                for di in -r..=r {
                    let (a, b) = (ci + di, cj + dj);
                    if a < 0 || b < 0 || a >= self.nx as i64 || b >= self.ny as i64 {
                        continue;
                    }
                    let n = b as usize * self.nx + a as usize;
                    if field[n].is_finite() && best.is_none_or(|(_, d)| field[n] < d) {
                        best = Some((n, field[n]));
                    }
                }
            }
            if let Some((n, _)) = best {
                return Some(n);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn room() -> Aabb {
        Aabb {
            min: Vec2::ZERO,
            max: Vec2::new(4.0, 2.0),
        }
    }

    #[test]
    fn wall_across_room_makes_right_half_unreachable() {
        let wall = vec![
            Vec2::new(1.9, 0.0),
            Vec2::new(2.1, 0.0),
            Vec2::new(2.1, 2.0),
            Vec2::new(1.9, 2.0),
        ];
        let g = OccupancyGrid::build(room(), &[wall], 0.1, 0.1);
        let left = g.free_cells_in(Aabb {
            min: Vec2::new(0.2, 0.2),
            max: Vec2::new(1.0, 1.8),
        });
        let reach = g.reachable_from(&left);
        assert!(
            g.free_cells_in(Aabb {
                min: Vec2::new(3.0, 0.2),
                max: Vec2::new(3.8, 1.8)
            })
            .iter()
            .all(|&c| !reach[c])
        );
    }

    #[test]
    fn distance_field_in_empty_room_matches_straight_line() {
        let g = OccupancyGrid::build(room(), &[], 0.1, 0.1);
        let f = g.distance_field(Vec2::new(3.55, 1.05));
        let d = f[g.cell_of(Vec2::new(0.55, 1.05))];
        assert!((d - 3.0).abs() < 1e-9, "{d}");
        let path = g.path_from(Vec2::new(0.55, 1.05), &f);
        assert_eq!(path.len(), 31);
    }
}
