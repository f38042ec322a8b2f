//! Drawing primitives on a `tiny_skia::Pixmap` (discs, rings, polylines, polygons,
//! rectangles, text) and the colour theme shared by replays and plots.
//!
//! Everything is in pixel coordinates; `scene::View` maps world metres to pixels.

use crate::text::{Align, draw_text};
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash, Transform};

/// An sRGB colour with alpha, 8 bits per channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rgba(pub u8, pub u8, pub u8, pub u8);

impl Rgba {
    /// Opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Rgba(r, g, b, 255)
    }

    /// The same colour with alpha `a` in [0, 1].
    pub fn alpha(self, a: f64) -> Self {
        Rgba(
            self.0,
            self.1,
            self.2,
            (a.clamp(0.0, 1.0) * 255.0).round() as u8,
        )
    }

    /// Linear blend towards `other` by `t` in [0, 1].
    pub fn mix(self, other: Rgba, t: f64) -> Self {
        let t = t.clamp(0.0, 1.0);
        let m = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
        Rgba(
            m(self.0, other.0),
            m(self.1, other.1),
            m(self.2, other.2),
            m(self.3, other.3),
        )
    }

    /// As a tiny-skia colour.
    pub fn color(self) -> Color {
        Color::from_rgba8(self.0, self.1, self.2, self.3)
    }

    /// `#rrggbb` for SVG.
    pub fn hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0, self.1, self.2)
    }
}

/// The theme. Flat colours are in the GIF palette exactly (see `gif_out`).
pub mod theme {
    use super::Rgba;
    /// Background.
    pub const BACKGROUND: Rgba = Rgba::rgb(255, 255, 255);
    /// Text and axes.
    pub const INK: Rgba = Rgba::rgb(34, 34, 34);
    /// Secondary text, grid lines.
    pub const GREY: Rgba = Rgba::rgb(136, 136, 136);
    /// Light grid.
    pub const LIGHT: Rgba = Rgba::rgb(225, 225, 225);
    /// Static obstacles.
    pub const OBSTACLE: Rgba = Rgba::rgb(90, 90, 90);
    /// The robot (CrowdNav's yellow).
    pub const ROBOT: Rgba = Rgba::rgb(240, 180, 0);
    /// Robot goal (CrowdNav's red star).
    pub const GOAL: Rgba = Rgba::rgb(214, 39, 40);
    /// Humans without attention information.
    pub const HUMAN: Rgba = Rgba::rgb(31, 119, 180);
    /// Humans with zero attention.
    pub const ATTN_LOW: Rgba = Rgba::rgb(198, 219, 239);
    /// Humans with the highest attention.
    pub const ATTN_HIGH: Rgba = Rgba::rgb(214, 39, 40);
    /// Discomfort ring.
    pub const RING: Rgba = Rgba::rgb(255, 127, 14);
    /// Success / collision / timeout.
    pub const SUCCESS: Rgba = Rgba::rgb(44, 160, 44);
    /// Collision.
    pub const COLLISION: Rgba = Rgba::rgb(214, 39, 40);
    /// Timeout.
    pub const TIMEOUT: Rgba = Rgba::rgb(148, 103, 189);
    /// Series colours for several runs (matplotlib's tab10 start).
    pub const SERIES: [Rgba; 8] = [
        Rgba::rgb(31, 119, 180),
        Rgba::rgb(255, 127, 14),
        Rgba::rgb(44, 160, 44),
        Rgba::rgb(214, 39, 40),
        Rgba::rgb(148, 103, 189),
        Rgba::rgb(140, 86, 75),
        Rgba::rgb(227, 119, 194),
        Rgba::rgb(23, 190, 207),
    ];
    /// Number of attention shades (flat colours from [`ATTN_LOW`] to [`ATTN_HIGH`]).
    pub const ATTENTION_LEVELS: usize = 10;

    /// Attention shade `i` of [`ATTENTION_LEVELS`] (0: lowest).
    pub fn attention_level(i: usize) -> Rgba {
        let t = i.min(ATTENTION_LEVELS - 1) as f64 / (ATTENTION_LEVELS - 1) as f64;
        ATTN_LOW.mix(ATTN_HIGH, t)
    }

    /// Every flat colour above, for the GIF palette.
    pub const ALL: [Rgba; 14] = [
        BACKGROUND, INK, GREY, LIGHT, OBSTACLE, ROBOT, GOAL, HUMAN, ATTN_LOW, RING, SUCCESS,
        TIMEOUT, SERIES[5], SERIES[6],
    ];
}

/// A pixmap with convenience drawing calls.
#[derive(Clone)]
pub struct Canvas {
    /// The pixels (premultiplied RGBA).
    pub pixmap: Pixmap,
}

fn paint(c: Rgba) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(c.0, c.1, c.2, c.3);
    p.anti_alias = true;
    p
}

impl Canvas {
    /// A canvas filled with the background colour. Sizes are clamped to at least 1.
    pub fn new(width: u32, height: u32) -> Self {
        let mut pixmap = Pixmap::new(width.max(1), height.max(1)).expect("non-zero size");
        pixmap.fill(theme::BACKGROUND.color());
        Canvas { pixmap }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    /// Fills the whole canvas.
    pub fn clear(&mut self, c: Rgba) {
        self.pixmap.fill(c.color());
    }

    /// Filled disc.
    pub fn disc(&mut self, x: f32, y: f32, r: f32, c: Rgba) {
        if let Some(path) = PathBuilder::from_circle(x, y, r.max(0.1)) {
            self.pixmap.fill_path(
                &path,
                &paint(c),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }

    /// Circle outline; `dash` gives on/off lengths in pixels.
    pub fn ring(&mut self, x: f32, y: f32, r: f32, width: f32, c: Rgba, dash: Option<[f32; 2]>) {
        if let Some(path) = PathBuilder::from_circle(x, y, r.max(0.1)) {
            let mut stroke = Stroke {
                width,
                ..Stroke::default()
            };
            stroke.dash = dash.and_then(|[a, b]| StrokeDash::new(vec![a, b], 0.0));
            self.pixmap
                .stroke_path(&path, &paint(c), &stroke, Transform::identity(), None);
        }
    }

    /// Open polyline through `pts`.
    pub fn polyline(&mut self, pts: &[(f32, f32)], width: f32, c: Rgba) {
        self.path(pts, false, Some((width, c)), None);
    }

    /// Dashed open polyline.
    pub fn dashed(&mut self, pts: &[(f32, f32)], width: f32, c: Rgba, dash: [f32; 2]) {
        let Some(path) = build(pts, false) else {
            return;
        };
        let mut stroke = Stroke {
            width,
            ..Stroke::default()
        };
        stroke.dash = StrokeDash::new(dash.to_vec(), 0.0);
        self.pixmap
            .stroke_path(&path, &paint(c), &stroke, Transform::identity(), None);
    }

    /// Closed polygon, filled and/or outlined.
    pub fn polygon(
        &mut self,
        pts: &[(f32, f32)],
        fill: Option<Rgba>,
        outline: Option<(f32, Rgba)>,
    ) {
        self.path(pts, true, outline, fill);
    }

    fn path(
        &mut self,
        pts: &[(f32, f32)],
        close: bool,
        stroke: Option<(f32, Rgba)>,
        fill: Option<Rgba>,
    ) {
        let Some(path) = build(pts, close) else {
            return;
        };
        if let Some(c) = fill {
            self.pixmap.fill_path(
                &path,
                &paint(c),
                FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
        if let Some((width, c)) = stroke {
            let stroke = Stroke {
                width,
                line_join: tiny_skia::LineJoin::Round,
                line_cap: tiny_skia::LineCap::Round,
                ..Stroke::default()
            };
            self.pixmap
                .stroke_path(&path, &paint(c), &stroke, Transform::identity(), None);
        }
    }

    /// Axis-aligned filled rectangle (pixel edges).
    pub fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, c: Rgba) {
        if let Some(r) = Rect::from_xywh(x, y, w.max(0.0), h.max(0.0)) {
            self.pixmap
                .fill_rect(r, &paint(c), Transform::identity(), None);
        }
    }

    /// Text, vertically centred on `y`.
    pub fn text(&mut self, s: &str, x: f32, y: f32, size: f32, c: Rgba, align: Align) {
        draw_text(&mut self.pixmap, s, x, y, size, c.color(), align);
    }

    /// A five-pointed star (the robot's goal marker).
    pub fn star(&mut self, x: f32, y: f32, r: f32, c: Rgba) {
        let pts: Vec<(f32, f32)> = (0..10)
            .map(|i| {
                let a = std::f32::consts::PI * (i as f32 / 5.0 - 0.5);
                let rr = if i % 2 == 0 { r } else { r * 0.45 };
                (x + rr * a.cos(), y + rr * a.sin())
            })
            .collect();
        self.polygon(&pts, Some(c), None);
    }

    /// PNG bytes of the canvas.
    pub fn png(&self) -> Vec<u8> {
        self.pixmap
            .encode_png()
            .expect("PNG encoding of an in-memory pixmap")
    }
}

fn build(pts: &[(f32, f32)], close: bool) -> Option<tiny_skia::Path> {
    let (&(x0, y0), rest) = pts.split_first()?;
    if rest.is_empty() {
        return None;
    }
    let mut pb = PathBuilder::new();
    pb.move_to(x0, y0);
    for &(x, y) in rest {
        pb.line_to(x, y);
    }
    if close {
        pb.close();
    }
    pb.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rgb(c: &Canvas, x: u32, y: u32) -> (u8, u8, u8) {
        let p = c.pixmap.pixel(x, y).unwrap();
        (p.red(), p.green(), p.blue())
    }

    #[test]
    fn disc_fills_its_centre_and_leaves_the_outside_background() {
        let mut c = Canvas::new(50, 50);
        c.disc(25.0, 25.0, 10.0, theme::ROBOT);
        assert_eq!(rgb(&c, 25, 25), (240, 180, 0));
        assert_eq!(rgb(&c, 2, 2), (255, 255, 255));
    }

    #[test]
    fn polygon_with_fewer_than_two_points_draws_nothing() {
        let mut c = Canvas::new(10, 10);
        c.polygon(&[(5.0, 5.0)], Some(theme::INK), None);
        c.polyline(&[], 2.0, theme::INK);
        assert!((0..10).all(|x| (0..10).all(|y| rgb(&c, x, y) == (255, 255, 255))));
    }

    #[test]
    fn mix_and_alpha_interpolate() {
        assert_eq!(
            Rgba::rgb(0, 0, 0).mix(Rgba::rgb(200, 100, 50), 0.5),
            Rgba(100, 50, 25, 255)
        );
        assert_eq!(Rgba::rgb(1, 2, 3).alpha(0.0).3, 0);
        assert_eq!(theme::GOAL.hex(), "#d62728");
    }
}
