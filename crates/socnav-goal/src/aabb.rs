//! The small shared geometry of maps: the axis-aligned box ([`Aabb`]) of bounds, start and
//! goal regions and dynamic groups, the grid cell size and the coordinate bound. Kept
//! apart from [`crate::map`] so that the modules the map loader uses (grid, ROS import,
//! free-space checks) need not import the loader back.

use serde::{Deserialize, Serialize};
use socnav_sim::Vec2;

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Aabb {
    /// From a `[x, y]` pair of corners.
    pub fn from_spec(min: [f64; 2], max: [f64; 2]) -> Self {
        Self {
            min: Vec2::new(min[0], min[1]),
            max: Vec2::new(max[0], max[1]),
        }
    }

    /// True when `p` is inside (closed).
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.y >= self.min.y && p.x <= self.max.x && p.y <= self.max.y
    }

    /// Centre point.
    pub fn center(&self) -> Vec2 {
        (self.min + self.max) * 0.5
    }
}

/// Grid cell size used to check reachability and plan the expert's paths, metres.
pub const GRID_CELL: f64 = 0.05;

/// Largest `|x|`, `|y|` of any point of a map (bounds, and so everything inside them),
/// metres: far beyond any room, small enough that 0.05 m still counts in an `f64`.
pub const MAX_COORDINATE: f64 = 1e6;
