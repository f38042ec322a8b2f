//! A small chart kit on [`Canvas`]: panels with a frame, light grid, "nice" tick labels
//! and a title; lines, markers, bars with error bars, and legends. Enough for learning
//! curves and evaluation bar charts, without a plotting dependency or system fonts.

use crate::canvas::{Canvas, Rgba, theme};
use crate::text::{Align, text_width};

/// A panel's plot area and data ranges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axes {
    /// Data x range.
    pub x: (f64, f64),
    /// Data y range.
    pub y: (f64, f64),
    /// Plot area in pixels: left, top, width, height.
    pub area: (f32, f32, f32, f32),
}

impl Axes {
    /// Pixel position of data point (`x`, `y`), clamped to the plot area.
    pub fn px(&self, x: f64, y: f64) -> (f32, f32) {
        let (l, t, w, h) = self.area;
        let fx = ((x - self.x.0) / (self.x.1 - self.x.0)).clamp(0.0, 1.0);
        let fy = ((y - self.y.0) / (self.y.1 - self.y.0)).clamp(0.0, 1.0);
        (l + fx as f32 * w, t + h - fy as f32 * h)
    }

    /// A line through `pts` (non-finite points split the line).
    pub fn line(&self, c: &mut Canvas, pts: &[(f64, f64)], col: Rgba, width: f32) {
        for run in pts.split(|p| !(p.0.is_finite() && p.1.is_finite())) {
            let px: Vec<(f32, f32)> = run.iter().map(|&(x, y)| self.px(x, y)).collect();
            c.polyline(&px, width, col);
        }
    }

    /// Open-circle markers at `pts`.
    pub fn markers(&self, c: &mut Canvas, pts: &[(f64, f64)], col: Rgba, r: f32) {
        for &(x, y) in pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
            let (px, py) = self.px(x, y);
            c.disc(px, py, r, theme::BACKGROUND);
            c.ring(px, py, r, 1.5, col, None);
        }
    }
}

/// Ticks at 1, 2 or 5 × 10^k covering `[lo, hi]`, about `target` of them.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// Tick label with as many decimals as the spacing needs (`1.5k` style for thousands).
pub fn tick_label(v: f64, step: f64) -> String {
    if v.abs() >= 1000.0 && step >= 100.0 {
        let k = v / 1000.0;
        return if (k - k.round()).abs() < 1e-9 {
            format!("{}k", k.round())
        } else {
            format!("{k:.1}k")
        };
    }
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let s = format!("{v:.decimals$}");
    if s == "-0" { "0".into() } else { s }
}

/// `[min, max]` of finite values with 5 % padding; `fallback` when there are none, and a
/// unit-wide range around a constant.
pub fn range_of(values: impl IntoIterator<Item = f64>, fallback: (f64, f64)) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return fallback;
    }
    if hi - lo < 1e-12 {
        let d = if lo.abs() > 1e-9 { lo.abs() * 0.1 } else { 0.5 };
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Draws a panel in the pixel box (`left`, `top`, `w`, `h`): title, frame, grid and tick
/// labels; returns the axes for drawing data.
pub fn panel(
    c: &mut Canvas,
    (left, top, w, h): (f32, f32, f32, f32),
    x: (f64, f64),
    y: (f64, f64),
    title: &str,
    xlabel: &str,
    xticks: bool,
) -> Axes {
    let area = (
        left + 52.0,
        top + 24.0,
        w - 64.0,
        h - if xticks { 62.0 } else { 38.0 },
    );
    let ax = Axes { x, y, area };
    let (l, t, aw, ah) = area;
    c.text(
        title,
        l + aw / 2.0,
        top + 11.0,
        13.0,
        theme::INK,
        Align::Center,
    );
    let yt = nice_ticks(y.0, y.1, 5);
    let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
    for v in &yt {
        let (_, py) = ax.px(x.0, *v);
        c.polyline(&[(l, py), (l + aw, py)], 1.0, theme::LIGHT);
        c.text(
            &tick_label(*v, ystep),
            l - 5.0,
            py,
            10.5,
            theme::GREY,
            Align::Right,
        );
    }
    if xticks {
        let xt = nice_ticks(x.0, x.1, (aw / 55.0).max(2.0) as usize);
        let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { 1.0 };
        for v in &xt {
            let (px, _) = ax.px(*v, y.0);
            c.polyline(&[(px, t), (px, t + ah)], 1.0, theme::LIGHT);
            c.text(
                &tick_label(*v, xstep),
                px,
                t + ah + 10.0,
                10.5,
                theme::GREY,
                Align::Center,
            );
        }
        c.text(
            xlabel,
            l + aw / 2.0,
            t + ah + 27.0,
            11.0,
            theme::GREY,
            Align::Center,
        );
    }
    c.polygon(
        &[(l, t), (l + aw, t), (l + aw, t + ah), (l, t + ah)],
        None,
        Some((1.0, theme::GREY)),
    );
    ax
}

/// A horizontal legend starting at (`x`, `y`): a swatch and label per entry; returns the
/// x after the last entry.
pub fn legend(c: &mut Canvas, x: f32, y: f32, entries: &[(String, Rgba)]) -> f32 {
    let mut x = x;
    for (label, col) in entries {
        c.polyline(&[(x, y), (x + 18.0, y)], 3.0, *col);
        c.text(label, x + 23.0, y, 12.0, theme::INK, Align::Left);
        x += 23.0 + text_width(label, 12.0) + 18.0;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ticks_use_round_steps_inside_the_range() {
        let t = nice_ticks(0.0, 1.0, 5);
        let want = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];
        assert_eq!(t.len(), want.len());
        assert!(
            t.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
            "{t:?}"
        );
        let t = nice_ticks(0.0, 10000.0, 5);
        assert_eq!(t, vec![0.0, 2000.0, 4000.0, 6000.0, 8000.0, 10000.0]);
        assert_eq!(nice_ticks(3.0, 3.0, 5), vec![3.0]);
    }

    #[test]
    fn tick_labels_have_the_decimals_the_step_needs() {
        assert_eq!(tick_label(0.2, 0.2), "0.2");
        assert_eq!(tick_label(0.05, 0.05), "0.05");
        assert_eq!(tick_label(4000.0, 2000.0), "4k");
        assert_eq!(tick_label(12.0, 2.0), "12");
        assert_eq!(tick_label(-0.0, 1.0), "0");
    }

    #[test]
    fn ranges_pad_data_and_survive_empty_or_constant_input() {
        assert_eq!(range_of([], (0.0, 1.0)), (0.0, 1.0));
        assert_eq!(range_of([f64::NAN], (0.0, 1.0)), (0.0, 1.0));
        assert_eq!(range_of([0.0, 0.0], (0.0, 1.0)), (-0.5, 0.5));
        let (lo, hi) = range_of([0.0, 10.0], (0.0, 1.0));
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
    }

    #[test]
    fn axes_map_corners_and_clamp_outside_points() {
        let ax = Axes {
            x: (0.0, 10.0),
            y: (0.0, 1.0),
            area: (10.0, 20.0, 100.0, 50.0),
        };
        assert_eq!(ax.px(0.0, 0.0), (10.0, 70.0));
        assert_eq!(ax.px(10.0, 1.0), (110.0, 20.0));
        assert_eq!(ax.px(20.0, -1.0), (110.0, 70.0));
    }
}
