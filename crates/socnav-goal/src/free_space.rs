//! Free space around the static obstacles, on a lattice: whether a disc fits in a region
//! (`region_has_room`, the map loader's check of a dynamic group's box) and how much
//! area a group can cover (`free_area_around`); the dynamic obstacles place their discs
//! with the same lattice (`lattice`, `clear_of_static`).

use crate::aabb::{Aabb, GRID_CELL};
use crate::raycast::disc_overlaps_polygon;
use socnav_sim::Vec2;
use socnav_sim::point_in_polygon;

/// The points of `region` on a lattice of at most about a million points (0.05 m apart
/// where the box allows), row by row.
pub(crate) fn lattice(region: Aabb) -> impl Iterator<Item = Vec2> {
    let (w, h) = (region.max.x - region.min.x, region.max.y - region.min.y);
    let step = GRID_CELL.max((w * h / 1e6).sqrt());
    let (nx, ny) = ((w / step) as usize, (h / step) as usize);
    (0..=ny).flat_map(move |j| {
        (0..=nx).map(move |i| {
            Vec2::new(
                region.min.x + (i as f64 * step).min(w),
                region.min.y + (j as f64 * step).min(h),
            )
        })
    })
}

/// Whether a disc of radius `r` at `p` is inside `bounds` and off every polygon.
pub(crate) fn clear_of_static(bounds: Aabb, polygons: &[Vec<Vec2>], p: Vec2, r: f64) -> bool {
    p.x - r >= bounds.min.x
        && p.y - r >= bounds.min.y
        && p.x + r <= bounds.max.x
        && p.y + r <= bounds.max.y
        && !polygons
            .iter()
            .any(|poly| disc_overlaps_polygon(p, r, poly))
}

/// Whether `region` holds a spot where a disc of radius `r` is clear of the walls and
/// the static obstacles, searched on [`lattice`]: the map loader's check that a dynamic
/// group's box can place its discs at all, so that the dynamic obstacles' fallback placement always finds one.
pub(crate) fn region_has_room(region: Aabb, r: f64, bounds: Aabb, polygons: &[Vec<Vec2>]) -> bool {
    lattice(region).any(|p| clear_of_static(bounds, polygons, p, r))
}

/// The area, m², of `region` widened by `r` (and cut to `bounds`) that lies outside the
/// static polygons: the most a group of discs starting in `region` can cover. Counted
/// on a grid of at most about 1e5 cells.
pub(crate) fn free_area_around(region: Aabb, r: f64, bounds: Aabb, polygons: &[Vec<Vec2>]) -> f64 {
    let grown = Aabb {
        min: Vec2::new(
            (region.min.x - r).max(bounds.min.x),
            (region.min.y - r).max(bounds.min.y),
        ),
        max: Vec2::new(
            (region.max.x + r).min(bounds.max.x),
            (region.max.y + r).min(bounds.max.y),
        ),
    };
    let area = (grown.max.x - grown.min.x) * (grown.max.y - grown.min.y);
    if area.is_nan() || area <= 0.0 {
        return 0.0;
    }
    let near: Vec<&Vec<Vec2>> = polygons
        .iter()
        .filter(|p| {
            p.iter().any(|v| v.x >= grown.min.x)
                && p.iter().any(|v| v.x <= grown.max.x)
                && p.iter().any(|v| v.y >= grown.min.y)
                && p.iter().any(|v| v.y <= grown.max.y)
        })
        .collect();
    // Cell centres of at most about 1e5 cells, 0.05 m where the box allows.
    let (w, h) = (grown.max.x - grown.min.x, grown.max.y - grown.min.y);
    let step = GRID_CELL.max((area / 1e5).sqrt());
    let (nx, ny) = ((w / step).ceil().max(1.0), (h / step).ceil().max(1.0));
    let (sx, sy) = (w / nx, h / ny);
    let mut free = 0usize;
    for j in 0..ny as usize {
        for i in 0..nx as usize {
            let p = Vec2::new(
                grown.min.x + (i as f64 + 0.5) * sx,
                grown.min.y + (j as f64 + 0.5) * sy,
            );
            free += usize::from(!near.iter().any(|poly| point_in_polygon(p, poly)));
        }
    }
    area * free as f64 / (nx * ny)
}
