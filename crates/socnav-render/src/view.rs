//! The world-to-pixel mapping of replays and trajectory plots, and the world bounds an
//! episode needs (every agent's path, goals and obstacles, with a margin).

use socnav_sim::EpisodeLog;

/// Maps world metres to pixels (y up in the world, down on screen).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// World x at the left edge of the arena area.
    pub x0: f64,
    /// World y at the top edge of the arena area.
    pub y1: f64,
    /// Pixels per metre.
    pub scale: f64,
    /// Pixel x of the arena area's left edge.
    pub left: f64,
    /// Pixel y of the arena area's top edge.
    pub top: f64,
}

impl View {
    /// The view that fits world `bounds` `[xmin, ymin, xmax, ymax]` centred in the pixel
    /// square `size` × `size` whose top-left corner is (`left`, `top`).
    pub fn fit(bounds: [f64; 4], left: f64, top: f64, size: f64) -> Self {
        let [xa, ya, xb, yb] = bounds;
        let span = (xb - xa).max(yb - ya).max(1e-6);
        let (cx, cy) = ((xa + xb) / 2.0, (ya + yb) / 2.0);
        View {
            x0: cx - span / 2.0,
            y1: cy + span / 2.0,
            scale: size / span,
            left,
            top,
        }
    }

    /// Pixel position of world point (`x`, `y`).
    pub fn px(&self, x: f64, y: f64) -> (f32, f32) {
        (
            (self.left + (x - self.x0) * self.scale) as f32,
            (self.top + (self.y1 - y) * self.scale) as f32,
        )
    }

    /// A world length in pixels.
    pub fn len(&self, metres: f64) -> f32 {
        (metres * self.scale) as f32
    }
}

/// World bounds of everything the episode shows, with a margin.
pub fn bounds(log: &EpisodeLog) -> [f64; 4] {
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut add = |x: f64, y: f64| {
        b[0] = b[0].min(x);
        b[1] = b[1].min(y);
        b[2] = b[2].max(x);
        b[3] = b[3].max(y);
    };
    for a in std::iter::once(&log.robot).chain(&log.humans) {
        add(a.start[0], a.start[1]);
        add(a.goal[0], a.goal[1]);
    }
    for f in &log.frames {
        add(f.robot[0], f.robot[1]);
        for h in &f.humans {
            add(h[0], h[1]);
        }
    }
    for p in log.obstacles.iter().flatten() {
        add(p[0], p[1]);
    }
    let r = log
        .humans
        .iter()
        .map(|h| h.radius)
        .fold(log.robot.radius, f64::max);
    let m = r + 0.4;
    [b[0] - m, b[1] - m, b[2] + m, b[3] + m]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_maps_bounds_corners_to_the_square_and_flips_y() {
        let v = View::fit([-5.0, -5.0, 5.0, 5.0], 0.0, 10.0, 100.0);
        assert_eq!(v.px(-5.0, 5.0), (0.0, 10.0));
        assert_eq!(v.px(5.0, -5.0), (100.0, 110.0));
        assert_eq!(v.len(1.0), 10.0);
    }

    #[test]
    fn non_square_bounds_are_centred() {
        let v = View::fit([0.0, 0.0, 10.0, 2.0], 0.0, 0.0, 100.0);
        let (_, y) = v.px(0.0, 1.0);
        assert!((y - 50.0).abs() < 1e-4);
    }
}
