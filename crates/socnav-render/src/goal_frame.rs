//! One frame of a goal-seeking episode (Khare et al. 2018's task: a differential-drive
//! robot with proximity sensors reaching a precise goal), drawn from plain data so this
//! crate stays independent of the goal-seeking simulator: the walls, static polygons,
//! moving discs, the goal with its tolerance, the robot's trail, its body and heading,
//! and each sensor's reading as a ray coloured by proximity.

use crate::canvas::{Canvas, Rgba, theme};
use crate::view::View;

/// Everything one goal-seeking frame shows, in world metres and radians.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GoalFrame {
    /// The walls: `[xmin, ymin, xmax, ymax]`.
    pub bounds: [f64; 4],
    /// Static obstacles, each a closed polygon of `[x, y]` vertices.
    pub polygons: Vec<Vec<[f64; 2]>>,
    /// Moving obstacles: `[x, y, radius]`.
    pub discs: Vec<[f64; 3]>,
    /// The goal position.
    pub goal: [f64; 2],
    /// The goal's position tolerance, metres.
    pub goal_tolerance: f64,
    /// The robot's pose: `[x, y, heading]`.
    pub robot: [f64; 3],
    /// The robot's radius, metres.
    pub robot_radius: f64,
    /// Positions visited so far, oldest first.
    pub trail: Vec<[f64; 2]>,
    /// One entry per sensor: bearing relative to the heading, reading (metres), range.
    pub sensors: Vec<[f64; 3]>,
    /// A caption (time, outcome), drawn at the top left when not empty.
    pub caption: String,
}

/// Sensor rays: free (reading at the range) to close (reading near 0).
const RAY_FAR: Rgba = Rgba::rgb(120, 170, 220);
const RAY_NEAR: Rgba = Rgba::rgb(214, 39, 40);
/// The walls' outline.
const WALL: Rgba = Rgba::rgb(60, 60, 60);
/// The floor inside the walls.
pub const FLOOR: Rgba = Rgba::rgb(250, 250, 250);

/// The view of `frame` on a `width`-pixel square canvas.
pub fn goal_frame_view(frame: &GoalFrame, width: u32) -> View {
    let margin = 0.04 * width as f64;
    let [xa, ya, xb, yb] = frame.bounds;
    let pad = 0.02 * (xb - xa).max(yb - ya).max(1e-6);
    View::fit(
        [xa - pad, ya - pad, xb + pad, yb + pad],
        margin,
        margin,
        width as f64 - 2.0 * margin,
    )
}

/// Draws `frame` on a `width` x `width` canvas (at least 64 pixels).
pub fn draw_goal_frame(frame: &GoalFrame, width: u32) -> Canvas {
    let width = width.max(64);
    let mut c = Canvas::new(width, width);
    let view = goal_frame_view(frame, width);
    let [xa, ya, xb, yb] = frame.bounds;
    let corners = [[xa, ya], [xb, ya], [xb, yb], [xa, yb]].map(|p| view.px(p[0], p[1]));
    c.polygon(&corners, Some(FLOOR), Some((2.0, WALL)));
    for poly in &frame.polygons {
        let pts: Vec<(f32, f32)> = poly.iter().map(|p| view.px(p[0], p[1])).collect();
        c.polygon(&pts, Some(theme::OBSTACLE), None);
    }
    for d in &frame.discs {
        let (x, y) = view.px(d[0], d[1]);
        c.disc(x, y, view.len(d[2]), theme::HUMAN);
    }
    let (gx, gy) = view.px(frame.goal[0], frame.goal[1]);
    c.ring(
        gx,
        gy,
        view.len(frame.goal_tolerance).max(2.0),
        1.5,
        theme::GOAL,
        None,
    );
    c.star(gx, gy, view.len(0.15).max(4.0), theme::GOAL);
    if frame.trail.len() > 1 {
        let pts: Vec<(f32, f32)> = frame.trail.iter().map(|p| view.px(p[0], p[1])).collect();
        c.polyline(&pts, 1.5, theme::ROBOT.alpha(0.7));
    }
    let [rx, ry, heading] = frame.robot;
    let (px, py) = view.px(rx, ry);
    for s in &frame.sensors {
        let [bearing, reading, range] = *s;
        let a = heading + bearing;
        let end = view.px(rx + reading * a.cos(), ry + reading * a.sin());
        let near = if range > 0.0 {
            1.0 - (reading / range).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let colour = RAY_FAR.mix(RAY_NEAR, near);
        c.polyline(&[(px, py), end], 1.5, colour);
        c.disc(end.0, end.1, 2.5, colour);
    }
    c.disc(px, py, view.len(frame.robot_radius).max(3.0), theme::ROBOT);
    let nose = view.px(
        rx + frame.robot_radius * heading.cos(),
        ry + frame.robot_radius * heading.sin(),
    );
    c.polyline(&[(px, py), nose], 2.0, theme::INK);
    if !frame.caption.is_empty() {
        let margin = 0.04 * width as f32;
        c.text(
            &frame.caption,
            margin,
            margin / 2.0,
            (0.03 * width as f32).max(9.0),
            theme::INK,
            crate::text::Align::Left,
        );
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pixel(c: &Canvas, x: f32, y: f32) -> [u8; 3] {
        let p = c.pixmap.pixel(x as u32, y as u32).unwrap().demultiply();
        [p.red(), p.green(), p.blue()]
    }

    fn rgb(c: Rgba) -> [u8; 3] {
        [c.0, c.1, c.2]
    }

    #[test]
    fn robot_obstacles_discs_and_goal_are_drawn_where_the_view_puts_them() {
        let frame = GoalFrame {
            bounds: [0.0, 0.0, 10.0, 10.0],
            polygons: vec![vec![[6.0, 6.0], [8.0, 6.0], [8.0, 8.0], [6.0, 8.0]]],
            discs: vec![[2.0, 8.0, 0.4]],
            goal: [9.0, 1.0],
            goal_tolerance: 0.1,
            robot: [2.0, 2.0, 0.0],
            robot_radius: 0.3,
            trail: vec![[1.0, 1.0], [2.0, 2.0]],
            sensors: vec![[0.0, 3.0, 3.0], [1.0, 0.5, 3.0]],
            caption: "t = 1.0 s".into(),
        };
        let c = draw_goal_frame(&frame, 200);
        let view = goal_frame_view(&frame, 200);
        let at = |x: f64, y: f64| {
            let (px, py) = view.px(x, y);
            pixel(&c, px, py)
        };
        assert_eq!(at(1.9, 1.85), rgb(theme::ROBOT));
        assert_eq!(at(7.0, 7.0), rgb(theme::OBSTACLE));
        assert_eq!(at(2.0, 8.0), rgb(theme::HUMAN));
        assert_eq!(at(9.0, 1.0), rgb(theme::GOAL));
        assert_eq!(at(4.5, 4.5), rgb(FLOOR));
        assert_eq!((c.width(), c.height()), (200, 200));
    }
}
