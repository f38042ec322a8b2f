//! Evaluation results across runs: reading `metrics.json` (as `socnav eval` writes it) and
//! the bar-chart figure of success rate, collision rate, navigation time and discomfort
//! frequency with their 95 % intervals as error bars.

use crate::canvas::{Canvas, theme};
use crate::chart::{nice_ticks, panel};
use crate::error::{RenderError, Result};
use crate::text::{Align, text_width};
use std::path::Path;

/// The metrics of one evaluation (`metrics.json`'s schema, [`socnav_records::metrics_json`]).
pub use socnav_records::metrics_json::Metrics as EvalMetrics;
pub use socnav_records::metrics_json::find as metrics_path;

/// Reads and checks a `metrics.json` ([`socnav_records::metrics_json::read`]).
pub fn read_metrics(path: &Path) -> Result<EvalMetrics> {
    socnav_records::metrics_json::read(path).map_err(RenderError::from)
}

/// Parses and checks the bytes of a `metrics.json`; `name` labels errors. For tests and
/// fuzzing.
pub fn parse_metrics(bytes: &[u8], name: &str) -> Result<EvalMetrics> {
    socnav_records::metrics_json::parse(bytes, name).map_err(RenderError::from)
}

/// Reads the metrics of an evaluation (or training) directory.
pub fn read_dir_metrics(dir: &Path) -> Result<EvalMetrics> {
    socnav_records::metrics_json::read_dir(dir).map_err(RenderError::from)
}

/// One bar: value and optional interval.
type Bar = (f64, Option<[f64; 2]>);

/// A panel: title, the figure drawn, and whether its axis is fixed to 0..1 (success;
/// the others scale to the data so small rates stay visible).
type BarPanel = (&'static str, fn(&EvalMetrics) -> Bar, bool);

/// Draws the 2 × 2 bar-chart figure for `runs` (label, metrics).
pub fn eval_bars(runs: &[(String, EvalMetrics)]) -> Result<Canvas> {
    if runs.is_empty() {
        return Err(RenderError::Invalid("no evaluation runs to plot".into()));
    }
    let n = runs.len() as f32;
    let w = (720.0f32).max(140.0 + 2.0 * n * 60.0) as u32;
    let h = 580;
    let mut c = Canvas::new(w, h);
    let panels: [BarPanel; 4] = [
        (
            "success rate",
            |m| (m.success_rate, Some(m.success_rate_ci)),
            true,
        ),
        (
            "collision rate",
            |m| (m.collision_rate, Some(m.collision_rate_ci)),
            false,
        ),
        (
            "navigation time (s), successes",
            |m| (m.nav_time, m.nav_time_ci),
            false,
        ),
        (
            "discomfort frequency",
            |m| (m.discomfort_frequency, m.discomfort_frequency_ci),
            false,
        ),
    ];
    let (pw, ph) = ((w as f32 - 16.0) / 2.0, (h as f32 - 24.0) / 2.0);
    let label_size = if n > 4.0 { 10.0 } else { 11.5 };
    for (i, (title, get, unit)) in panels.iter().enumerate() {
        let bars: Vec<Bar> = runs.iter().map(|(_, m)| get(m)).collect();
        let top = bars
            .iter()
            .map(|(v, ci)| ci.map_or(*v, |c| c[1]).max(*v))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let hi = if *unit {
            1.0
        } else {
            // Round the top up to a whole tick so the axis ends on a label.
            let t = nice_ticks(0.0, (top * 1.1).max(0.05), 5);
            let step = if t.len() > 1 { t[1] - t[0] } else { 0.01 };
            (top * 1.05 / step).ceil().max(1.0) * step
        };
        let bx = (
            8.0 + (i % 2) as f32 * pw,
            8.0 + (i / 2) as f32 * (ph + 8.0),
            pw,
            ph,
        );
        let ax = panel(&mut c, bx, (0.0, n as f64), (0.0, hi), title, "", false);
        let (l, t, aw, ah) = ax.area;
        let slot = aw / n;
        for (k, ((label, _), (v, ci))) in runs.iter().zip(&bars).enumerate() {
            let col = theme::SERIES[k % theme::SERIES.len()];
            let x = l + slot * k as f32 + slot * 0.2;
            let (_, y) = ax.px(0.0, *v);
            c.rect(x, y, slot * 0.6, t + ah - y, col);
            if let Some([lo, up]) = ci {
                let (xc, (_, ylo), (_, yup)) = (x + slot * 0.3, ax.px(0.0, *lo), ax.px(0.0, *up));
                c.polyline(&[(xc, ylo), (xc, yup)], 1.5, theme::INK);
                c.polyline(&[(xc - 5.0, ylo), (xc + 5.0, ylo)], 1.5, theme::INK);
                c.polyline(&[(xc - 5.0, yup), (xc + 5.0, yup)], 1.5, theme::INK);
            }
            let value = if *v >= 10.0 {
                format!("{v:.1}")
            } else {
                format!("{v:.3}")
            };
            let ylab = (y - 9.0).max(t + 8.0);
            c.text(
                &value,
                x + slot * 0.3 + 8.0,
                ylab,
                10.0,
                theme::INK,
                Align::Left,
            );
            let mut shown = label.clone();
            while text_width(&shown, label_size) > slot - 4.0 && shown.chars().count() > 3 {
                shown.pop();
            }
            if shown.len() < label.len() {
                shown.push('…');
            }
            c.text(
                &shown,
                x + slot * 0.3,
                t + ah + 11.0,
                label_size,
                theme::INK,
                Align::Center,
            );
        }
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_with_a_missing_field_name_it() {
        let e = serde_json::from_str::<EvalMetrics>(r#"{"episodes": 3}"#).unwrap_err();
        assert!(e.to_string().contains("success_rate"), "{e}");
        let e = parse_metrics(br#"{"episodes": 3, "success_rate": "high"}"#, "m.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("m.json") && e.contains("at `success_rate`"),
            "{e}"
        );
    }
}
