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

pub use crate::aabb::{Aabb, GRID_CELL, MAX_COORDINATE};
use crate::diff_drive::DriveLimits;
use crate::error::GoalError;
use crate::grid::OccupancyGrid;
use crate::ros_map;
use serde::{Deserialize, Serialize};
use socnav_sim::Vec2;
use socnav_sim::geometry::{polygon_self_intersects, segment_polygon_dist, signed_area2};
use std::path::Path;

/// An axis-aligned box written as `min = [x, y]`, `max = [x, y]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Lower-left corner, metres.
    pub min: [f64; 2],
    /// Upper-right corner, metres.
    pub max: [f64; 2],
}

/// The robot: disc radius, drive limits and the time step of the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSpec {
    /// Disc radius, metres, in (0, 2]. Default 0.2 (a small indoor base).
    pub radius: f64,
    /// Smallest linear velocity, m/s, in [-v_max, v_max]. Default 0 (no reversing).
    pub v_min: f64,
    /// Largest linear velocity, m/s, in (0, 5]. Default 1.
    pub v_max: f64,
    /// Largest |omega|, rad/s, in (0, 10]. Default 2.
    pub omega_max: f64,
    /// Simulation step, seconds, in [0.001, 1]. Default 0.2.
    pub time_step: f64,
    /// Episode time limit, seconds, in (0, 1e5] and at most [`MAX_EPISODE_STEPS`] steps.
    /// Default 60 (a 10 m room is crossed in about 12 s).
    pub time_limit: f64,
}

impl Default for RobotSpec {
    fn default() -> Self {
        let l = DriveLimits::default();
        Self {
            radius: 0.2,
            v_min: l.v_min,
            v_max: l.v_max,
            omega_max: l.omega_max,
            time_step: 0.2,
            time_limit: 60.0,
        }
    }
}

impl RobotSpec {
    /// The drive limits.
    pub fn limits(&self) -> DriveLimits {
        DriveLimits {
            v_min: self.v_min,
            v_max: self.v_max,
            omega_max: self.omega_max,
        }
    }
}

/// Where the robot starts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// Lower-left corner of the start box.
    pub min: [f64; 2],
    /// Upper-right corner of the start box.
    pub max: [f64; 2],
    /// Range of initial headings, radians (default `[-pi, pi]`).
    #[serde(default)]
    pub heading: Option<[f64; 2]>,
}

/// The goal configuration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// Lower-left corner of the goal box.
    pub min: [f64; 2],
    /// Upper-right corner of the goal box.
    pub max: [f64; 2],
    /// Position tolerance, metres, in (0, 5]. Default 0.1.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Required final heading, radians (none: any heading).
    #[serde(default)]
    pub heading: Option<f64>,
    /// Heading tolerance, radians, in (0, pi]; used with `heading`. Default 0.3.
    #[serde(default)]
    pub heading_tolerance: Option<f64>,
}

fn default_tolerance() -> f64 {
    0.1
}

/// One static polygon.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonSpec {
    /// Vertices in order around the outline (either direction), metres.
    pub vertices: Vec<[f64; 2]>,
}

/// A group of dynamic obstacles and how they move.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "motion", rename_all = "snake_case", deny_unknown_fields)]
pub enum DynamicSpec {
    /// Discs on straight lines that bounce off the walls and static obstacles.
    Linear {
        /// How many, 1..=50.
        #[serde(default = "one")]
        count: usize,
        /// Disc radius, metres, in (0, 2].
        radius: f64,
        /// Speed range `[low, high]`, m/s, 0 <= low <= high <= 5.
        speed: [f64; 2],
        /// Lower-left corner of the box they start in.
        min: [f64; 2],
        /// Upper-right corner of the box they start in.
        max: [f64; 2],
    },
    /// One disc looping through waypoints at constant speed (random phase per episode).
    Waypoints {
        /// Disc radius, metres, in (0, 2].
        radius: f64,
        /// Speed, m/s, in (0, 5].
        speed: f64,
        /// At least two points inside the bounds.
        waypoints: Vec<[f64; 2]>,
    },
    /// ORCA agents walking between random points of a box; they see the robot and the
    /// static obstacles.
    Orca {
        /// How many, 1..=50.
        #[serde(default = "one")]
        count: usize,
        /// Disc radius, metres, in (0, 2].
        radius: f64,
        /// Preferred and maximum speed, m/s, in (0, 5].
        speed: f64,
        /// Lower-left corner of their box.
        min: [f64; 2],
        /// Upper-right corner of their box.
        max: [f64; 2],
    },
}

fn one() -> usize {
    1
}

/// The map file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapFile {
    /// Short name.
    pub name: String,
    /// One line of description.
    #[serde(default)]
    pub description: String,
    /// A ROS map_server YAML file (relative to the map file) whose occupied cells become
    /// obstacles.
    #[serde(default)]
    pub static_map: Option<String>,
    /// The walls (optional with `static_map`: then the image's extent).
    #[serde(default)]
    pub bounds: Option<BoxSpec>,
    /// The robot.
    #[serde(default)]
    pub robot: RobotSpec,
    /// Start region.
    pub start: StartSpec,
    /// Goal region.
    pub goal: GoalSpec,
    /// Static polygons.
    #[serde(default)]
    pub obstacles: Vec<PolygonSpec>,
    /// Dynamic obstacles.
    #[serde(default)]
    pub dynamic: Vec<DynamicSpec>,
}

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

fn check_box(path: &str, field: &str, b: Aabb, within: Option<Aabb>) -> Result<(), GoalError> {
    let finite = [b.min.x, b.min.y, b.max.x, b.max.y]
        .iter()
        .all(|v| v.is_finite());
    if !finite || b.min.x > b.max.x || b.min.y > b.max.y {
        return Err(GoalError::field(
            path,
            field,
            format!("min {:?} max {:?}", [b.min.x, b.min.y], [b.max.x, b.max.y]),
            "finite corners with min <= max",
        ));
    }
    if let Some(w) = within
        && !(w.contains(b.min) && w.contains(b.max))
    {
        return Err(GoalError::field(
            path,
            field,
            format!("min {:?} max {:?}", [b.min.x, b.min.y], [b.max.x, b.max.y]),
            format!(
                "inside the bounds [{}, {}] x [{}, {}]",
                w.min.x, w.max.x, w.min.y, w.max.y
            ),
        ));
    }
    Ok(())
}

fn check_range(
    path: &str,
    field: &str,
    v: f64,
    lo: f64,
    hi: f64,
    open_lo: bool,
) -> Result<(), GoalError> {
    let ok = v.is_finite() && v <= hi && if open_lo { v > lo } else { v >= lo };
    if ok {
        Ok(())
    } else {
        let bracket = if open_lo { "(" } else { "[" };
        // Huge and tiny values in exponent form (Display would write 300 digits).
        let shown = if v != 0.0 && !(1e-6..1e16).contains(&v.abs()) {
            format!("{v:e}")
        } else {
            v.to_string()
        };
        Err(GoalError::field(
            path,
            field,
            shown,
            format!("{bracket}{lo}, {hi}]"),
        ))
    }
}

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

    /// Validates a parsed map; `path` names it in errors and `base` resolves `static_map`.
    pub fn from_file(file: MapFile, path: &str, base: &Path) -> Result<Self, GoalError> {
        let mut polygons_raw: Vec<Vec<Vec2>> = Vec::new();
        let mut image_bounds = None;
        if let Some(yaml) = &file.static_map {
            let ros = ros_map::RosMap::load(&base.join(yaml))?;
            image_bounds = Some(ros.extent());
            let rects = ros.obstacle_polygons_at_most(MAX_POLYGONS).ok_or_else(|| {
                GoalError::field(
                    path,
                    "static_map",
                    format!("{yaml}: more than {MAX_POLYGONS} occupied rectangles"),
                    format!(
                        "an image whose occupied cells merge into at most {MAX_POLYGONS} rectangles"
                    ),
                )
            })?;
            polygons_raw.extend(rects);
        }
        let bounds = match (file.bounds, image_bounds) {
            (Some(b), _) => Aabb::from_spec(b.min, b.max),
            (None, Some(b)) => b,
            (None, None) => {
                return Err(GoalError::field(
                    path,
                    "bounds",
                    "missing",
                    "a [bounds] table (min, max) unless static_map gives the extent",
                ));
            }
        };
        check_box(path, "bounds", bounds, None)?;
        if bounds.max.x - bounds.min.x <= 0.0 || bounds.max.y - bounds.min.y <= 0.0 {
            return Err(GoalError::field(
                path,
                "bounds",
                "zero area",
                "max > min on both axes",
            ));
        }
        let cells = ((bounds.max.x - bounds.min.x) / GRID_CELL).ceil()
            * ((bounds.max.y - bounds.min.y) / GRID_CELL).ceil();
        if cells > MAX_GRID_CELLS {
            return Err(GoalError::field(
                path,
                "bounds",
                format!(
                    "{} m x {} m",
                    bounds.max.x - bounds.min.x,
                    bounds.max.y - bounds.min.y
                ),
                format!(
                    "an area of at most {:.0} m² (the {GRID_CELL} m occupancy grid holds at most {MAX_GRID_CELLS:.0} cells)",
                    MAX_GRID_CELLS * GRID_CELL * GRID_CELL
                ),
            ));
        }
        if [bounds.min.x, bounds.min.y, bounds.max.x, bounds.max.y]
            .iter()
            .any(|v| v.abs() > MAX_COORDINATE)
        {
            return Err(GoalError::field(
                path,
                "bounds",
                format!(
                    "min {:?} max {:?}",
                    [bounds.min.x, bounds.min.y],
                    [bounds.max.x, bounds.max.y]
                ),
                format!("corners within +-{MAX_COORDINATE} m"),
            ));
        }
        let r = &file.robot;
        check_range(path, "robot.radius", r.radius, 0.0, 2.0, true)?;
        check_range(path, "robot.v_max", r.v_max, 0.0, 5.0, true)?;
        check_range(path, "robot.v_min", r.v_min, -r.v_max, r.v_max, false)?;
        check_range(path, "robot.omega_max", r.omega_max, 0.0, 10.0, true)?;
        check_range(path, "robot.time_step", r.time_step, 0.001, 1.0, false)?;
        check_range(path, "robot.time_limit", r.time_limit, 0.0, 1e5, true)?;
        if r.time_limit / r.time_step > MAX_EPISODE_STEPS {
            return Err(GoalError::field(
                path,
                "robot.time_limit",
                format!("{} s at {} s steps", r.time_limit, r.time_step),
                format!("at most {MAX_EPISODE_STEPS:.0} steps (time_limit / time_step)"),
            ));
        }
        let start = Aabb::from_spec(file.start.min, file.start.max);
        check_box(path, "start", start, Some(bounds))?;
        let pi = std::f64::consts::PI;
        let start_heading = file.start.heading.unwrap_or([-pi, pi]);
        if !(start_heading
            .iter()
            .all(|h| h.is_finite() && h.abs() <= 4.0 * pi)
            && start_heading[0] <= start_heading[1])
        {
            return Err(GoalError::field(
                path,
                "start.heading",
                format!("{start_heading:?}"),
                "[low, high] radians with low <= high, each within +-4 pi",
            ));
        }
        let goal = Aabb::from_spec(file.goal.min, file.goal.max);
        check_box(path, "goal", goal, Some(bounds))?;
        check_range(path, "goal.tolerance", file.goal.tolerance, 0.0, 5.0, true)?;
        if let Some(h) = file.goal.heading {
            check_range(path, "goal.heading", h, -2.0 * pi, 2.0 * pi, false)?;
        }
        if let Some(t) = file.goal.heading_tolerance {
            check_range(path, "goal.heading_tolerance", t, 0.0, pi, true)?;
        }
        if polygons_raw.len() + file.obstacles.len() > MAX_POLYGONS {
            return Err(GoalError::field(
                path,
                "obstacles",
                format!(
                    "{} polygons ({} from static_map)",
                    polygons_raw.len() + file.obstacles.len(),
                    polygons_raw.len()
                ),
                format!("at most {MAX_POLYGONS} polygons"),
            ));
        }
        if file.dynamic.len() > MAX_DYNAMIC_GROUPS {
            return Err(GoalError::field(
                path,
                "dynamic",
                format!("{} groups", file.dynamic.len()),
                format!("at most {MAX_DYNAMIC_GROUPS} groups"),
            ));
        }
        for (i, poly) in file.obstacles.iter().enumerate() {
            let field = format!("obstacles[{i}].vertices");
            if !(3..=MAX_VERTICES).contains(&poly.vertices.len()) {
                return Err(GoalError::field(
                    path,
                    field,
                    format!("{} vertices", poly.vertices.len()),
                    format!("3..={MAX_VERTICES} vertices"),
                ));
            }
            let verts: Vec<Vec2> = poly
                .vertices
                .iter()
                .map(|v| Vec2::new(v[0], v[1]))
                .collect();
            if let Some(v) = verts
                .iter()
                .find(|v| !v.is_finite() || !bounds.contains(**v))
            {
                return Err(GoalError::field(
                    path,
                    field,
                    format!("[{}, {}]", v.x, v.y),
                    "finite vertices inside the bounds",
                ));
            }
            if polygon_self_intersects(&verts) {
                return Err(GoalError::SelfIntersecting {
                    path: path.to_string(),
                    index: i,
                });
            }
            if signed_area2(&verts).abs() < 1e-9 {
                return Err(GoalError::field(
                    path,
                    field,
                    "zero area",
                    "a polygon with area > 0",
                ));
            }
            polygons_raw.push(verts);
        }
        let polygons: Vec<Vec<Vec2>> = polygons_raw
            .into_iter()
            .map(|mut v| {
                if signed_area2(&v) < 0.0 {
                    v.reverse();
                }
                v
            })
            .collect();
        for (i, d) in file.dynamic.iter().enumerate() {
            check_dynamic(path, i, d, bounds)?;
            if let DynamicSpec::Linear {
                radius, min, max, ..
            }
            | DynamicSpec::Orca {
                radius, min, max, ..
            } = d
                && !crate::free_space::region_has_room(
                    Aabb::from_spec(*min, *max),
                    *radius,
                    bounds,
                    &polygons,
                )
            {
                return Err(GoalError::field(
                    path,
                    format!("dynamic[{i}] box"),
                    format!("min {min:?} max {max:?}"),
                    format!(
                        "a box with room for a disc of radius {radius} m clear of the walls and static obstacles"
                    ),
                ));
            }
            if let DynamicSpec::Linear {
                count,
                radius,
                min,
                max,
                ..
            }
            | DynamicSpec::Orca {
                count,
                radius,
                min,
                max,
                ..
            } = d
            {
                // The discs start in their box, so they cover the box widened by their
                // radius at most, less the walls and obstacles: more disc area than that
                // cannot be placed without overlaps.
                let region = Aabb::from_spec(*min, *max);
                let free = crate::free_space::free_area_around(region, *radius, bounds, &polygons);
                let need = *count as f64 * std::f64::consts::PI * radius * radius;
                if need > free {
                    return Err(GoalError::field(
                        path,
                        format!("dynamic[{i}].count"),
                        count,
                        format!(
                            "at most as many discs as fit: {count} discs of radius {radius} m cover {need:.2} m², more than the {free:.2} m² free around their box (the box widened by the radius, less walls and obstacles)"
                        ),
                    ));
                }
            }
            if let DynamicSpec::Waypoints {
                radius, waypoints, ..
            } = d
            {
                let n = waypoints.len();
                for k in 0..n {
                    let (a, b) = (waypoints[k], waypoints[(k + 1) % n]);
                    let (a, b) = (Vec2::new(a[0], a[1]), Vec2::new(b[0], b[1]));
                    if let Some(j) = polygons
                        .iter()
                        .position(|p| segment_polygon_dist(a, b, p) < *radius)
                    {
                        return Err(GoalError::field(
                            path,
                            format!("dynamic[{i}].waypoints"),
                            format!("leg {k} -> {}", (k + 1) % n),
                            format!(
                                "a loop (last point back to the first) that keeps {radius} m clear of obstacles (it crosses polygon {j})"
                            ),
                        ));
                    }
                }
            }
        }
        let grid = OccupancyGrid::build(bounds, &polygons, r.radius, GRID_CELL);
        let start_cells = grid.free_cells_in(start);
        if start_cells.is_empty() {
            return Err(GoalError::StartBlocked {
                path: path.to_string(),
                radius: r.radius,
            });
        }
        let reach = grid.reachable_from(&start_cells);
        if grid.free_cells_in(goal).iter().all(|&c| !reach[c]) {
            return Err(GoalError::GoalUnreachable {
                path: path.to_string(),
                radius: r.radius,
            });
        }
        Ok(Self {
            name: file.name,
            description: file.description,
            bounds,
            robot: file.robot,
            start,
            start_heading,
            goal,
            goal_spec: file.goal,
            polygons,
            dynamic: file.dynamic,
            grid,
            reachable: reach,
        })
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

fn check_dynamic(path: &str, i: usize, d: &DynamicSpec, bounds: Aabb) -> Result<(), GoalError> {
    let f = |name: &str| format!("dynamic[{i}].{name}");
    let check_count = |count: usize| {
        if (1..=50).contains(&count) {
            Ok(())
        } else {
            Err(GoalError::field(path, f("count"), count, "1..=50"))
        }
    };
    match d {
        DynamicSpec::Linear {
            count,
            radius,
            speed,
            min,
            max,
        } => {
            check_count(*count)?;
            check_range(path, &f("radius"), *radius, 0.0, 2.0, true)?;
            check_range(path, &f("speed[0]"), speed[0], 0.0, 5.0, false)?;
            check_range(path, &f("speed[1]"), speed[1], speed[0], 5.0, false)?;
            check_box(
                path,
                &format!("dynamic[{i}] box"),
                Aabb::from_spec(*min, *max),
                Some(bounds),
            )
        }
        DynamicSpec::Waypoints {
            radius,
            speed,
            waypoints,
        } => {
            check_range(path, &f("radius"), *radius, 0.0, 2.0, true)?;
            check_range(path, &f("speed"), *speed, 0.0, 5.0, true)?;
            if !(2..=MAX_WAYPOINTS).contains(&waypoints.len()) {
                return Err(GoalError::field(
                    path,
                    f("waypoints"),
                    format!("{} points", waypoints.len()),
                    format!("2..={MAX_WAYPOINTS} points"),
                ));
            }
            match waypoints
                .iter()
                .find(|w| !bounds.contains(Vec2::new(w[0], w[1])))
            {
                Some(w) => Err(GoalError::field(
                    path,
                    f("waypoints"),
                    format!("{w:?}"),
                    "points inside the bounds",
                )),
                None => Ok(()),
            }
        }
        DynamicSpec::Orca {
            count,
            radius,
            speed,
            min,
            max,
        } => {
            check_count(*count)?;
            check_range(path, &f("radius"), *radius, 0.0, 2.0, true)?;
            check_range(path, &f("speed"), *speed, 0.0, 5.0, true)?;
            check_box(
                path,
                &format!("dynamic[{i}] box"),
                Aabb::from_spec(*min, *max),
                Some(bounds),
            )
        }
    }
}
