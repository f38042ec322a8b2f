//! The field checks of the map loader: a box with finite, ordered corners (inside the
//! bounds), a number in its range, a dynamic obstacle group. Each error names the file,
//! the field, the value and what is allowed.

use crate::aabb::Aabb;
use crate::error::GoalError;
use crate::map::MAX_WAYPOINTS;
use crate::map_file::DynamicSpec;
use socnav_sim::Vec2;

pub(crate) fn check_box(
    path: &str,
    field: &str,
    b: Aabb,
    within: Option<Aabb>,
) -> Result<(), GoalError> {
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

pub(crate) fn check_range(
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

pub(crate) fn check_dynamic(
    path: &str,
    i: usize,
    d: &DynamicSpec,
    bounds: Aabb,
) -> Result<(), GoalError> {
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
