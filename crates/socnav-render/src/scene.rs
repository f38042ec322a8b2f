//! One replay frame: the world-to-pixel view and the layers of a frame, drawn in order —
//! grid and obstacles, goals, trails and the robot's path, the discomfort ring, humans
//! (numbered, coloured by attention when the policy reports it), the robot with its
//! heading, then the header (policy, case, time, outcome) and footer (value, step).
//!
//! Later worlds (sensor rays, occupancy maps) plug in through [`Overlay`], drawn between
//! the static layer and the agents, so this file need not change for them.

use crate::canvas::{Canvas, Rgba, theme};
use crate::text::Align;
use crate::view::{View, bounds};
use socnav_sim::{EpisodeLog, Outcome};

/// Height of the header band, pixels.
pub const HEADER: u32 = 34;
/// Height of the footer band, pixels.
pub const FOOTER: u32 = 30;

/// At most this many points of the robot's path are drawn per frame (long paths are
/// thinned evenly), so a frame's cost does not grow with the episode's length.
pub const MAX_PATH_POINTS: usize = 512;

/// At most this many trail segments are drawn per frame, all humans together (at least
/// one per human); longer trails are drawn through every n-th position.
pub const MAX_TRAIL_SEGMENTS: usize = 2048;

/// At most about this many grid lines per direction: the grid is 1 m apart, or the
/// smallest 1, 2 or 5 × 10^k m that keeps to this many (wide views).
pub const MAX_GRID_LINES: f64 = 40.0;

/// The grid spacing for a view `span` metres wide: 1 m, or the smallest 1, 2 or 5 ×
/// 10^k m that keeps the grid to [`MAX_GRID_LINES`] lines.
pub fn grid_step(span: f64) -> f64 {
    if !(span.is_finite() && span > MAX_GRID_LINES) {
        return 1.0;
    }
    let raw = span / MAX_GRID_LINES;
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag)
        .max(1.0)
}

/// `1 m`, `20 m`, `5 km`: the label of a scale bar `metres` long.
fn metres_label(metres: f64) -> String {
    if metres >= 1000.0 {
        format!("{} km", metres / 1000.0)
    } else {
        format!("{metres} m")
    }
}

/// Extra drawing between the static layer and the agents (sensor rays, maps).
pub trait Overlay {
    /// Draws the overlay for frame `k` of `log`.
    fn draw(&self, canvas: &mut Canvas, view: &View, log: &EpisodeLog, k: usize);
}

/// What a replay frame shows. With the `clap` feature, `socnav render`'s `--width`,
/// `--trail` and `--no-attention` (the docs are their help).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct FrameStyle {
    /// Image width in pixels (the arena is square; header and footer add 64 px).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = FrameStyle::default().width))]
    pub width: u32,
    /// Seconds of fading trail behind each human (0: none).
    #[cfg_attr(feature = "clap", arg(long = "trail", id = "trail", value_name = "TRAIL", default_value_t = FrameStyle::default().trail_seconds))]
    pub trail_seconds: f64,
    /// Colour humans by SARL's attention weight and print it, when the log has it.
    #[cfg_attr(feature = "clap", arg(long = "no-attention", id = "no_attention",
        action = clap::ArgAction::SetFalse, help = "Do not colour humans by attention weight"))]
    pub attention: bool,
    /// Number the humans.
    #[cfg_attr(feature = "clap", arg(skip = true))]
    pub numbers: bool,
}

impl Default for FrameStyle {
    fn default() -> Self {
        FrameStyle {
            width: 480,
            trail_seconds: 2.0,
            attention: true,
            numbers: true,
        }
    }
}

/// A frame renderer for one episode: the static layer is drawn once, each frame copies it.
pub struct Scene<'a> {
    log: &'a EpisodeLog,
    style: FrameStyle,
    view: View,
    base: Canvas,
    overlays: Vec<Box<dyn Overlay + 'a>>,
    has_attention: bool,
    /// Frame indices of the robot path's drawn points (sub-pixel moves dropped, long
    /// paths thinned to [`MAX_PATH_POINTS`]).
    path: Vec<usize>,
    /// Grid spacing and scale-bar length, metres.
    grid: f64,
}

/// Colour of a human given its attention weight relative to the frame's largest: the
/// nearest of the theme's flat attention shades (exact in the GIF palette).
pub fn attention_colour(rel: f64) -> Rgba {
    let n = (theme::ATTENTION_LEVELS - 1) as f64;
    theme::attention_level((rel.clamp(0.0, 1.0) * n).round() as usize)
}

fn outcome_text(o: &Outcome) -> (&'static str, Rgba) {
    match o {
        Outcome::ReachGoal => ("reached goal", theme::SUCCESS),
        Outcome::Collision { .. } => ("collision", theme::COLLISION),
        Outcome::Timeout => ("timeout", theme::TIMEOUT),
        Outcome::Danger { .. } => ("too close", theme::RING),
        Outcome::Nothing => ("", theme::INK),
    }
}

impl<'a> Scene<'a> {
    /// Prepares the view and static layer of `log`; an error when the log is inconsistent
    /// (see [`crate::episodes::check`]).
    pub fn new(log: &'a EpisodeLog, style: FrameStyle) -> crate::Result<Self> {
        crate::episodes::check(log)?;
        let w = style.width.max(64);
        let style = FrameStyle { width: w, ..style };
        let view = View::fit(bounds(log), 0.0, HEADER as f64, w as f64);
        let mut base = Canvas::new(w, w + HEADER + FOOTER);
        let grid = grid_step(w as f64 / view.scale);
        draw_static(&mut base, &view, log, grid);
        let path = path_points(&view, log);
        let has_attention = style.attention
            && log.steps.iter().any(|s| {
                s.policy_info
                    .as_ref()
                    .is_some_and(|p| p.attention.is_some())
            });
        Ok(Scene {
            log,
            style,
            view,
            base,
            overlays: Vec::new(),
            has_attention,
            path,
            grid,
        })
    }

    /// Adds a layer drawn under the agents.
    pub fn add_overlay(&mut self, o: Box<dyn Overlay + 'a>) {
        self.overlays.push(o);
    }

    /// The world-to-pixel view.
    pub fn view(&self) -> &View {
        &self.view
    }

    /// Number of frames (steps + 1).
    pub fn frames(&self) -> usize {
        self.log.frames.len()
    }

    /// Draws frame `k` (clamped to the last frame).
    pub fn draw(&self, k: usize) -> Canvas {
        let log = self.log;
        let k = k.min(log.frames.len() - 1);
        let v = &self.view;
        let mut c = Canvas {
            pixmap: self.base.pixmap.clone(),
        };
        for o in &self.overlays {
            o.draw(&mut c, v, log, k);
        }
        let frame = &log.frames[k];
        // Robot path so far.
        let upto = self.path.partition_point(|&j| j <= k);
        let mut path: Vec<(f32, f32)> = self.path[..upto]
            .iter()
            .map(|&j| v.px(log.frames[j].robot[0], log.frames[j].robot[1]))
            .collect();
        if self.path[..upto].last() != Some(&k) {
            path.push(v.px(frame.robot[0], frame.robot[1]));
        }
        c.polyline(&path, 2.0, theme::ROBOT.mix(theme::INK, 0.25));
        // Human trails, fading with age.
        let n = (self.style.trail_seconds / log.time_step.max(1e-9)).round() as usize;
        if n > 0 && k > 0 {
            let from = k.saturating_sub(n);
            let per_human = (MAX_TRAIL_SEGMENTS / log.humans.len().max(1)).max(1);
            let every = (k - from).div_ceil(per_human);
            for h in 0..log.humans.len() {
                for j in (from..k).step_by(every) {
                    let age = (k - j) as f64 / n as f64;
                    let next = (j + every).min(k);
                    let (a, b) = (&log.frames[j].humans[h], &log.frames[next].humans[h]);
                    let col = theme::HUMAN.alpha(0.55 * (1.0 - age) + 0.08);
                    c.polyline(&[v.px(a[0], a[1]), v.px(b[0], b[1])], 2.0, col);
                }
            }
        }
        // Step k's decision was taken at frame k; the last frame shows the last decision.
        let info = log
            .steps
            .get(k)
            .or(log.steps.last())
            .and_then(|s| s.policy_info.as_ref());
        let attention = info
            .and_then(|i| i.attention.as_ref())
            .filter(|a| self.has_attention && a.len() == log.humans.len());
        let max_att = attention.map_or(1.0, |a| a.iter().copied().fold(1e-12, f64::max));
        // Discomfort ring.
        let (rx, ry) = v.px(frame.robot[0], frame.robot[1]);
        let danger = k > 0 && matches!(log.steps[k - 1].outcome, Outcome::Danger { .. });
        let ring_r = v.len(log.robot.radius + log.discomfort_dist);
        if danger {
            c.disc(rx, ry, ring_r, theme::RING.alpha(0.25));
        }
        c.ring(
            rx,
            ry,
            ring_r,
            if danger { 2.0 } else { 1.2 },
            theme::RING,
            Some([4.0, 3.0]),
        );
        // Humans.
        let font = (v.len(0.3) * 0.9).clamp(9.0, 14.0);
        for (i, (h, spec)) in frame.humans.iter().zip(&log.humans).enumerate() {
            let (x, y) = v.px(h[0], h[1]);
            let r = v.len(spec.radius);
            let fill = match attention {
                Some(a) => attention_colour(a[i] / max_att),
                None => theme::HUMAN,
            };
            c.disc(x, y, r, fill);
            c.ring(x, y, r, 1.0, theme::INK, None);
            if self.style.numbers {
                let dark = attention.is_none_or(|a| a[i] / max_att > 0.6);
                let ink = if dark { theme::BACKGROUND } else { theme::INK };
                c.text(&i.to_string(), x, y, font, ink, Align::Center);
            }
            if let Some(a) = attention {
                c.text(
                    &format!("{:.2}", a[i]),
                    x + 0.75 * r + 1.0,
                    y - 0.75 * r - 5.0,
                    font * 0.9,
                    theme::INK,
                    Align::Left,
                );
            }
        }
        // Robot with heading (velocity direction when moving, else its orientation).
        let r = v.len(log.robot.radius);
        let (vx, vy) = (frame.robot[2], frame.robot[3]);
        let heading = if vx.hypot(vy) > 1e-6 {
            vy.atan2(vx)
        } else {
            frame.robot[4]
        };
        c.disc(rx, ry, r, theme::ROBOT);
        c.ring(rx, ry, r, 1.2, theme::INK, None);
        let tip = (rx + r * heading.cos() as f32, ry - r * heading.sin() as f32);
        c.polyline(&[(rx, ry), tip], 2.0, theme::INK);
        self.draw_bands(&mut c, k, info.and_then(|i| i.value));
        c
    }

    fn draw_bands(&self, c: &mut Canvas, k: usize, value: Option<f64>) {
        let log = self.log;
        let w = self.style.width as f32;
        let t = log.frames[k].t;
        let title = format!(
            "{} · {} case {} · t = {:.2} s",
            log.policy,
            log.case.phase.name(),
            log.case.case,
            t
        );
        c.text(
            &title,
            8.0,
            HEADER as f32 / 2.0,
            14.0,
            theme::INK,
            Align::Left,
        );
        let last = k + 1 == log.frames.len();
        let outcome = if k == 0 {
            &Outcome::Nothing
        } else if last {
            &log.outcome
        } else {
            &log.steps[k - 1].outcome
        };
        let (text, col) = outcome_text(outcome);
        c.text(text, w - 8.0, HEADER as f32 / 2.0, 14.0, col, Align::Right);
        let y = (HEADER + self.style.width) as f32 + FOOTER as f32 / 2.0;
        let mut foot = format!("step {}/{}", k, log.steps.len());
        if let Some(v) = value {
            foot.push_str(&format!(" · value {v:.3}"));
        }
        c.text(&foot, 8.0, y, 12.0, theme::GREY, Align::Left);
        if self.has_attention {
            let x = w - 150.0;
            c.text("attention", x - 6.0, y, 12.0, theme::GREY, Align::Right);
            for i in 0..20 {
                c.rect(
                    x + 7.0 * i as f32,
                    y - 6.0,
                    7.0,
                    12.0,
                    attention_colour(i as f64 / 19.0),
                );
            }
        }
        // Scale bar, one grid step long.
        let bar = self.view.len(self.grid);
        let (x0, y0) = (
            w - 12.0 - bar,
            HEADER as f32 + self.style.width as f32 - 10.0,
        );
        c.polyline(&[(x0, y0), (x0 + bar, y0)], 2.0, theme::GREY);
        c.text(
            &metres_label(self.grid),
            x0 + bar / 2.0,
            y0 - 9.0,
            11.0,
            theme::GREY,
            Align::Center,
        );
    }
}

/// Frame indices of the robot path's points worth drawing: a point is kept when it lies
/// at least half a pixel from the last kept one, and a longer list is thinned evenly to
/// [`MAX_PATH_POINTS`] (the first point always kept).
fn path_points(v: &View, log: &EpisodeLog) -> Vec<usize> {
    let mut keep: Vec<usize> = Vec::new();
    let mut last: Option<(f32, f32)> = None;
    for (j, f) in log.frames.iter().enumerate() {
        let p = v.px(f.robot[0], f.robot[1]);
        if last.is_none_or(|q| (p.0 - q.0).hypot(p.1 - q.1) >= 0.5) {
            keep.push(j);
            last = Some(p);
        }
    }
    if keep.len() > MAX_PATH_POINTS {
        let every = keep.len().div_ceil(MAX_PATH_POINTS);
        keep = keep.into_iter().step_by(every).collect();
    }
    keep
}

fn draw_static(c: &mut Canvas, v: &View, log: &EpisodeLog, step: f64) {
    let w = c.width() as f64;
    // Grid, `step` metres apart (at most about MAX_GRID_LINES lines each way).
    let (xa, xb) = (v.x0, v.x0 + w / v.scale);
    let (ya, yb) = (v.y1 - w / v.scale, v.y1);
    let axis = |g: i64| {
        if g == 0 {
            theme::GREY.mix(theme::BACKGROUND, 0.5)
        } else {
            theme::LIGHT
        }
    };
    for gx in ((xa / step).ceil() as i64)..=((xb / step).floor() as i64) {
        let x = gx as f64 * step;
        c.polyline(&[v.px(x, ya), v.px(x, yb)], 1.0, axis(gx));
    }
    for gy in ((ya / step).ceil() as i64)..=((yb / step).floor() as i64) {
        let y = gy as f64 * step;
        c.polyline(&[v.px(xa, y), v.px(xb, y)], 1.0, axis(gy));
    }
    c.rect(0.0, 0.0, w as f32, HEADER as f32, theme::BACKGROUND);
    c.rect(
        0.0,
        (HEADER as f64 + w) as f32,
        w as f32,
        FOOTER as f32,
        theme::BACKGROUND,
    );
    c.polyline(
        &[(0.0, HEADER as f32), (w as f32, HEADER as f32)],
        1.0,
        theme::GREY,
    );
    let yf = (HEADER as f64 + w) as f32;
    c.polyline(&[(0.0, yf), (w as f32, yf)], 1.0, theme::GREY);
    for poly in &log.obstacles {
        let pts: Vec<(f32, f32)> = poly.iter().map(|p| v.px(p[0], p[1])).collect();
        c.polygon(&pts, Some(theme::OBSTACLE), Some((1.0, theme::INK)));
    }
    // Human goals: small crosses with the human's number.
    let s = v.len(0.12);
    for (i, h) in log.humans.iter().enumerate() {
        let (x, y) = v.px(h.goal[0], h.goal[1]);
        let col = theme::HUMAN.alpha(0.6);
        c.polyline(&[(x - s, y - s), (x + s, y + s)], 1.5, col);
        c.polyline(&[(x - s, y + s), (x + s, y - s)], 1.5, col);
        c.text(
            &i.to_string(),
            x + s + 2.0,
            y + s + 2.0,
            10.0,
            theme::HUMAN,
            Align::Left,
        );
    }
    let (gx, gy) = v.px(log.robot.goal[0], log.robot.goal[1]);
    c.star(gx, gy, v.len(0.3).max(6.0), theme::GOAL);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attention_colour_runs_from_low_to_high() {
        assert_eq!(attention_colour(0.0), theme::ATTN_LOW);
        assert_eq!(attention_colour(1.0), theme::ATTN_HIGH);
    }

    #[test]
    fn the_grid_is_one_metre_in_arena_views_and_coarser_in_wide_ones() {
        assert_eq!(grid_step(10.0), 1.0);
        assert_eq!(grid_step(40.0), 1.0);
        assert_eq!(grid_step(41.0), 2.0);
        assert_eq!(grid_step(2e5), 5000.0);
        assert!(2e5 / grid_step(2e5) <= MAX_GRID_LINES);
        assert_eq!(grid_step(f64::NAN), 1.0);
        assert_eq!(metres_label(1.0), "1 m");
        assert_eq!(metres_label(5000.0), "5 km");
    }
}
