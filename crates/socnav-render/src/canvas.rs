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

    /// Filled disc. Discs far larger than the canvas are filled as the visible part of
    /// their outline only, so the cost stays that of a canvas-sized fill whatever `r` is.
    pub fn disc(&mut self, x: f32, y: f32, r: f32, c: Rgba) {
        let r = r.max(0.1);
        let Some(kind) = self.circle_kind(x, y, r, 0.0) else {
            return;
        };
        match kind {
            CircleKind::Small => {
                if let Some(path) = PathBuilder::from_circle(x, y, r) {
                    self.pixmap.fill_path(
                        &path,
                        &paint(c),
                        FillRule::Winding,
                        Transform::identity(),
                        None,
                    );
                }
            }
            CircleKind::Covers => {
                let (w, h) = (self.width() as f32, self.height() as f32);
                self.rect(0.0, 0.0, w, h, c);
            }
            CircleKind::Large => {
                // A sector through the far-away centre, clipped to the canvas by `path`.
                let mut pts = self.visible_arc(x, y, r);
                pts.push((x, y));
                self.path(&pts, true, None, Some(c));
            }
        }
    }

    /// Circle outline; `dash` gives on/off lengths in pixels. Like [`Canvas::disc`], a
    /// ring far larger than the canvas costs only its visible arc.
    pub fn ring(&mut self, x: f32, y: f32, r: f32, width: f32, c: Rgba, dash: Option<[f32; 2]>) {
        let r = r.max(0.1);
        let width = if width.is_finite() {
            width.clamp(0.0, 1e3)
        } else {
            1.0
        };
        match self.circle_kind(x, y, r, width) {
            None | Some(CircleKind::Covers) => {}
            Some(CircleKind::Small) => {
                if let Some(path) = PathBuilder::from_circle(x, y, r) {
                    let mut stroke = Stroke {
                        width,
                        ..Stroke::default()
                    };
                    stroke.dash = dash.and_then(|[a, b]| StrokeDash::new(vec![a, b], 0.0));
                    self.pixmap
                        .stroke_path(&path, &paint(c), &stroke, Transform::identity(), None);
                }
            }
            Some(CircleKind::Large) => {
                let pts = self.visible_arc(x, y, r);
                let stroke = Stroke {
                    width,
                    ..Stroke::default()
                };
                self.stroke_clipped(&pts, stroke, dash, c);
            }
        }
    }

    /// How a circle of radius `r` (outline `width`) at (`x`, `y`) meets the canvas:
    /// `None` when no pixel of it is visible.
    fn circle_kind(&self, x: f32, y: f32, r: f32, width: f32) -> Option<CircleKind> {
        if !(x.is_finite() && y.is_finite() && r.is_finite()) {
            return None;
        }
        let (w, h) = (self.width() as f64, self.height() as f64);
        let (x, y, r) = (x as f64, y as f64, r as f64);
        let m = width as f64 / 2.0 + 2.0;
        // Nearest and farthest canvas points from the centre.
        let near = (x.clamp(0.0, w) - x).hypot(y.clamp(0.0, h) - y);
        let far = x.abs().max((x - w).abs()).hypot(y.abs().max((y - h).abs()));
        if near > r + m {
            return None;
        }
        if r <= LARGE_CIRCLE * (w + h) {
            return Some(CircleKind::Small);
        }
        if far < r - m {
            // The canvas lies inside the circle: all fill, no outline.
            return Some(CircleKind::Covers);
        }
        Some(CircleKind::Large)
    }

    /// Points of the circle (`x`, `y`, `r`) that lie near the canvas, a polyline with
    /// sub-pixel chord error. Only for circles much larger than the canvas, whose centre is
    /// therefore far outside it.
    fn visible_arc(&self, x: f32, y: f32, r: f32) -> Vec<(f32, f32)> {
        let (w, h) = (self.width() as f64, self.height() as f64);
        let (x, y, r) = (x as f64, y as f64, r as f64);
        let m = 8.0;
        let (dx, dy) = (w / 2.0 - x, h / 2.0 - y);
        let base = dy.atan2(dx);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (qx, qy) in [(-m, -m), (w + m, -m), (-m, h + m), (w + m, h + m)] {
            let (ux, uy) = (qx - x, qy - y);
            let a = (dx * uy - dy * ux).atan2(dx * ux + dy * uy);
            lo = lo.min(a);
            hi = hi.max(a);
        }
        // Chord error 0.05 px: step 2 * sqrt(2 * 0.05 / r).
        let step = 2.0 * (0.1 / r).sqrt();
        let n = (((hi - lo) / step).ceil() as usize).clamp(1, 4096);
        (0..=n)
            .map(|i| {
                let a = base + lo + (hi - lo) * i as f64 / n as f64;
                ((x + r * a.cos()) as f32, (y + r * a.sin()) as f32)
            })
            .collect()
    }

    /// Open polyline through `pts`.
    pub fn polyline(&mut self, pts: &[(f32, f32)], width: f32, c: Rgba) {
        self.path(pts, false, Some((width, c)), None);
    }

    /// Dashed open polyline.
    pub fn dashed(&mut self, pts: &[(f32, f32)], width: f32, c: Rgba, dash: [f32; 2]) {
        let stroke = Stroke {
            width,
            ..Stroke::default()
        };
        self.stroke_clipped(pts, stroke, Some(dash), c);
    }

    /// Strokes the open polyline `pts`, clipped to the canvas (grown by the stroke width)
    /// first, so segments reaching far outside cost only their visible length; a
    /// non-finite point breaks the line. Dash phases continue across the clipped pieces.
    fn stroke_clipped(
        &mut self,
        pts: &[(f32, f32)],
        stroke: Stroke,
        dash: Option<[f32; 2]>,
        c: Rgba,
    ) {
        let m = stroke.width.max(1.0) + 2.0;
        for (run, offset) in self.clip_polyline(pts, m) {
            let Some(path) = build(&run, false) else {
                continue;
            };
            let mut s = stroke.clone();
            s.dash = dash.and_then(|d| StrokeDash::new(d.to_vec(), offset));
            self.pixmap
                .stroke_path(&path, &paint(c), &s, Transform::identity(), None);
        }
    }

    /// The visible pieces of the polyline `pts` inside the canvas grown by `m` pixels,
    /// each with the length of the original polyline before it (for dash phases). A
    /// polyline wholly inside comes back as itself.
    fn clip_polyline(&self, pts: &[(f32, f32)], m: f32) -> Vec<(Vec<(f32, f32)>, f32)> {
        let r = self.grown(m);
        let finite = |p: &(f32, f32)| p.0.is_finite() && p.1.is_finite();
        if pts.iter().all(|p| finite(p) && inside(r, *p)) {
            return vec![(pts.to_vec(), 0.0)];
        }
        let mut out: Vec<(Vec<(f32, f32)>, f32)> = Vec::new();
        let mut run: Vec<(f32, f32)> = Vec::new();
        let mut run_start = 0.0f64;
        let mut travelled = 0.0f64;
        for seg in pts.windows(2) {
            let (a, b) = (seg[0], seg[1]);
            if !(finite(&a) && finite(&b)) {
                if run.len() > 1 {
                    out.push((std::mem::take(&mut run), run_start as f32));
                }
                run.clear();
                continue;
            }
            let len = ((b.0 - a.0) as f64).hypot((b.1 - a.1) as f64);
            match clip_segment(r, a, b) {
                Some((t0, t1)) => {
                    let at = |t: f64| {
                        (
                            (a.0 as f64 + (b.0 - a.0) as f64 * t) as f32,
                            (a.1 as f64 + (b.1 - a.1) as f64 * t) as f32,
                        )
                    };
                    if t0 > 0.0 || run.is_empty() {
                        if run.len() > 1 {
                            out.push((std::mem::take(&mut run), run_start as f32));
                        }
                        run.clear();
                        run.push(at(t0));
                        run_start = travelled + len * t0;
                    }
                    run.push(at(t1));
                    if t1 < 1.0 {
                        if run.len() > 1 {
                            out.push((std::mem::take(&mut run), run_start as f32));
                        }
                        run.clear();
                    }
                }
                None => {
                    if run.len() > 1 {
                        out.push((std::mem::take(&mut run), run_start as f32));
                    }
                    run.clear();
                }
            }
            travelled += len;
        }
        if run.len() > 1 {
            out.push((run, run_start as f32));
        }
        out
    }

    /// The canvas rectangle grown by `m` pixels on every side: `[x0, y0, x1, y1]`.
    fn grown(&self, m: f32) -> [f32; 4] {
        [-m, -m, self.width() as f32 + m, self.height() as f32 + m]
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
        let round = |width: f32| Stroke {
            width,
            line_join: tiny_skia::LineJoin::Round,
            line_cap: tiny_skia::LineCap::Round,
            ..Stroke::default()
        };
        if !close {
            // Open polylines are only ever stroked.
            if let Some((width, c)) = stroke {
                self.stroke_clipped(pts, round(width), None, c);
            }
            return;
        }
        // Closed polygons: clip to the canvas grown past the outline's width, so the
        // edges the clip adds lie outside the visible area.
        let m = stroke.map_or(0.0, |(w, _)| w.max(0.0)) + 2.0;
        let clipped;
        let pts = if pts
            .iter()
            .all(|p| p.0.is_finite() && p.1.is_finite() && inside(self.grown(m), *p))
        {
            pts
        } else {
            clipped = clip_polygon(self.grown(m), pts);
            &clipped[..]
        };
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
            self.pixmap
                .stroke_path(&path, &paint(c), &round(width), Transform::identity(), None);
        }
    }

    /// Axis-aligned filled rectangle (pixel edges).
    pub fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, c: Rgba) {
        // Clamp to the canvas (plus a pixel), so huge rectangles cost a canvas fill.
        let [x0, y0, x1, y1] = self.grown(1.0);
        let (l, t) = (x.max(x0), y.max(y0));
        let (r, b) = ((x + w.max(0.0)).min(x1), (y + h.max(0.0)).min(y1));
        if !(r > l && b > t) {
            return;
        }
        if let Some(r) = Rect::from_ltrb(l, t, r, b) {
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

/// Circles with a radius beyond this many times the canvas's width + height are drawn
/// through their visible arc only.
const LARGE_CIRCLE: f64 = 2.0;

/// How a circle meets the canvas.
enum CircleKind {
    /// Small enough to hand to the rasteriser whole.
    Small,
    /// Much larger than the canvas, which it covers entirely.
    Covers,
    /// Much larger than the canvas, its outline crossing it.
    Large,
}

fn inside(r: [f32; 4], p: (f32, f32)) -> bool {
    p.0 >= r[0] && p.0 <= r[2] && p.1 >= r[1] && p.1 <= r[3]
}

/// Liang–Barsky: the parameter range `[t0, t1]` of segment `a`→`b` inside rectangle `r`.
fn clip_segment(r: [f32; 4], a: (f32, f32), b: (f32, f32)) -> Option<(f64, f64)> {
    let (ax, ay) = (a.0 as f64, a.1 as f64);
    let (dx, dy) = (b.0 as f64 - ax, b.1 as f64 - ay);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, ax - r[0] as f64),
        (dx, r[2] as f64 - ax),
        (-dy, ay - r[1] as f64),
        (dy, r[3] as f64 - ay),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// Sutherland–Hodgman: polygon `pts` clipped to rectangle `r` (non-finite points
/// dropped). The result has at most `pts.len() + 4` vertices, all inside `r`.
fn clip_polygon(r: [f32; 4], pts: &[(f32, f32)]) -> Vec<(f32, f32)> {
    let mut poly: Vec<(f64, f64)> = pts
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .map(|p| (p.0 as f64, p.1 as f64))
        .collect();
    // Each edge: which side is inside, and where a segment crosses the line.
    let edges: [(usize, f64, bool); 4] = [
        (0, r[0] as f64, true),
        (0, r[2] as f64, false),
        (1, r[1] as f64, true),
        (1, r[3] as f64, false),
    ];
    for (axis, v, keep_above) in edges {
        if poly.is_empty() {
            break;
        }
        let coord = |p: (f64, f64)| if axis == 0 { p.0 } else { p.1 };
        let is_in = |p: (f64, f64)| {
            if keep_above {
                coord(p) >= v
            } else {
                coord(p) <= v
            }
        };
        let mut next = Vec::with_capacity(poly.len() + 2);
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let (ia, ib) = (is_in(a), is_in(b));
            if ia {
                next.push(a);
            }
            if ia != ib {
                let t = (v - coord(a)) / (coord(b) - coord(a));
                next.push((a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t));
            }
        }
        poly = next;
    }
    poly.into_iter()
        .map(|(x, y)| (x as f32, y as f32))
        .collect()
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
