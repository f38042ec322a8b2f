//! The goal-seeking map file (TOML) and its validated form, [`GoalMap`].
//!
//! ```toml
//! name = "cluttered"                  # shown in reports
//! description = "..."                 # optional
//! static_map = "room.yaml"            # optional: a ROS map_server map (YAML + PGM), merged in
//! [bounds]                            # the walls; optional when static_map gives the extent
//! min = [0.0, 0.0]
//! max = [10.0, 10.0]
//! [robot]                             # every field optional (defaults shown by `RobotSpec`)
//! radius = 0.2
//! [start]                             # the robot starts uniformly in this box ...
//! min = [1.0, 1.0]
//! max = [2.0, 9.0]
//! heading = [-0.5, 0.5]               # ... with a heading in this range (default: any)
//! [goal]                              # the goal is drawn uniformly in this box
//! min = [8.0, 4.0]
//! max = [9.0, 6.0]
//! tolerance = 0.1                     # metres
//! heading = 0.0                       # optional goal heading, radians
//! heading_tolerance = 0.3             # radians, with `heading`
//! [[obstacles]]                       # static polygons, any vertex order, not self-crossing
//! vertices = [[4.0, 4.0], [5.0, 4.0], [5.0, 5.0]]
//! [[dynamic]]                         # discs bouncing on straight lines
//! motion = "linear"
//! count = 2
//! radius = 0.3
//! speed = [0.3, 0.6]                  # m/s, drawn per obstacle per episode
//! min = [3.0, 0.5]                    # the box they start in
//! max = [7.0, 9.5]
//! [[dynamic]]                         # a disc looping through waypoints
//! motion = "waypoints"
//! radius = 0.3
//! speed = 0.5
//! waypoints = [[3.0, 2.0], [7.0, 2.0], [7.0, 8.0]]
//! [[dynamic]]                         # ORCA agents walking between random points of a box
//! motion = "orca"
//! count = 3
//! radius = 0.3
//! speed = 0.6
//! min = [3.0, 1.0]
//! max = [7.0, 9.0]
//! ```
//!
//! Loading ([`GoalMap::load`]) checks every field once, normalises polygons to
//! counter-clockwise order, and proves on an occupancy grid that the start region has free
//! room and that the goal region is reachable from it.
//!
//! Its parts are files of one concept each: `map_file` (the file's serde types,
//! [`MapFile`] and its sections, re-exported here), `map_check` (the field checks that
//! name the field and the range), `map_build` ([`GoalMap::from_file`]: every check, the
//! polygons, the grid and the reachability proof) and this module (the validated map, its
//! bounds and loading).

pub use crate::aabb::{Aabb, GRID_CELL};
use crate::error::GoalError;
use crate::grid::OccupancyGrid;
pub use crate::map_file::{DynamicSpec, GoalSpec, MapFile, RobotSpec};
use socnav_sim::Vec2;
use std::path::Path;

/// A validated map, ready to sample episodes from.
#[derive(Clone, Debug)]
pub struct GoalMap {
    /// Short name.
    pub name: String,
    /// Description.
    pub description: String,
    /// The walls.
    pub bounds: Aabb,
    /// The robot.
    pub robot: RobotSpec,
    /// Start box.
    pub start: Aabb,
    /// Start heading range.
    pub start_heading: [f64; 2],
    /// Goal box.
    pub goal: Aabb,
    /// Goal tolerances and optional heading.
    pub goal_spec: GoalSpec,
    /// Static polygons, counter-clockwise.
    pub polygons: Vec<Vec<Vec2>>,
    /// Dynamic obstacle groups.
    pub dynamic: Vec<DynamicSpec>,
    /// Free space for the robot's centre around the static obstacles.
    pub grid: OccupancyGrid,
    /// Grid cells reachable from the start region (starts and goals are drawn from these).
    pub reachable: Vec<bool>,
}

/// Most cells the occupancy grid of a map may have (50 MB of flags; 125,000 m², e.g. a
/// 350 m square, at [`GRID_CELL`]): a larger map is refused at load instead of
/// exhausting memory or overflowing the cell count.
pub const MAX_GRID_CELLS: f64 = 5e7;

/// Most steps of an episode (`robot.time_limit / robot.time_step`).
pub const MAX_EPISODE_STEPS: f64 = 1e6;

/// Most static polygons of a map (`obstacles` plus the rectangles of a `static_map`).
pub const MAX_POLYGONS: usize = 20_000;

/// Most vertices of one polygon.
pub const MAX_VERTICES: usize = 1000;

/// Most `[[dynamic]]` groups of a map.
pub const MAX_DYNAMIC_GROUPS: usize = 50;

/// Most points of a `waypoints` loop.
pub const MAX_WAYPOINTS: usize = 1000;

impl GoalMap {
    /// Reads and validates a map file.
    pub fn load(path: &Path) -> Result<Self, GoalError> {
        // Maps are a few KiB; 16 MiB bounds a wrong path (a device, a huge file).
        let text =
            socnav_sim::read_regular_text(path, 16 << 20).map_err(|e| GoalError::io(path, e))?;
        let p = path.display().to_string();
        let file: MapFile = toml::from_str(&text).map_err(|e| GoalError::Parse {
            path: p.clone(),
            message: e.to_string(),
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::from_file(file, &p, base)
    }

    /// Number of dynamic obstacles of all groups.
    pub fn dynamic_count(&self) -> usize {
        self.dynamic
            .iter()
            .map(|d| match d {
                DynamicSpec::Linear { count, .. } | DynamicSpec::Orca { count, .. } => *count,
                DynamicSpec::Waypoints { .. } => 1,
            })
            .sum()
    }
}
