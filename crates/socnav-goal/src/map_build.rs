//! From a parsed map file to a [`GoalMap`]: the `static_map` merged in, every field checked
//! once (`crate::map_check`), polygons normalised to counter-clockwise order, the
//! occupancy grid built, and the proof that the start region has free room and the goal
//! region is reachable from it.

use crate::aabb::{Aabb, GRID_CELL, MAX_COORDINATE};
use crate::error::GoalError;
use crate::grid::OccupancyGrid;
use crate::map::{
    GoalMap, MAX_DYNAMIC_GROUPS, MAX_EPISODE_STEPS, MAX_GRID_CELLS, MAX_POLYGONS, MAX_VERTICES,
};
use crate::map_check::{check_box, check_dynamic, check_range};
use crate::map_file::{DynamicSpec, MapFile};
use crate::ros_map;
use socnav_sim::Vec2;
use socnav_sim::{polygon_self_intersects, segment_polygon_dist, signed_area2};
use std::path::Path;

impl GoalMap {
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
}
