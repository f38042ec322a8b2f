//! The learning-curve figure: six panels against RL episode — success, collision and
//! timeout rate (moving window), discounted return (moving window), epsilon and loss —
//! one colour per run, validation results as open circles.

use crate::canvas::{Canvas, theme};
use crate::chart::{legend, panel, range_of};
use crate::error::{RenderError, Result};
use crate::text::Align;
use crate::train_csv::{TrainLog, Validation};

/// A per-run curve of a panel.
type SeriesFn<'a> = dyn Fn(&TrainLog) -> Vec<(f64, f64)> + 'a;

/// One panel: its title, the per-run series, the validation figure marked on it and a
/// fixed y range.
struct Spec<'a> {
    title: &'static str,
    series: Box<SeriesFn<'a>>,
    val: Option<fn(&Validation) -> Option<f64>>,
    fixed: Option<(f64, f64)>,
}

/// Figure size, pixels.
pub const SIZE: (u32, u32) = (1080, 620);

/// Points beyond this are thinned (every k-th kept) before drawing.
const MAX_POINTS: usize = 1500;

fn thin(v: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    if v.len() <= MAX_POINTS {
        return v;
    }
    let k = v.len().div_ceil(MAX_POINTS);
    let last = *v.last().expect("non-empty");
    let mut out: Vec<(f64, f64)> = v.into_iter().step_by(k).collect();
    if out.last() != Some(&last) {
        out.push(last);
    }
    out
}

/// Draws the learning curves of `runs` (label, log) with a `window`-episode moving window.
pub fn learning_curves(runs: &[(String, TrainLog)], window: usize) -> Result<Canvas> {
    if runs.is_empty() {
        return Err(RenderError::Invalid("no training runs to plot".into()));
    }
    if window == 0 {
        return Err(RenderError::Invalid("--window must be at least 1".into()));
    }
    let (w, h) = SIZE;
    let mut c = Canvas::new(w, h);
    let entries: Vec<(String, crate::canvas::Rgba)> = runs
        .iter()
        .enumerate()
        .map(|(i, (l, _))| (l.clone(), theme::SERIES[i % theme::SERIES.len()]))
        .collect();
    let x_end = legend(&mut c, 16.0, 18.0, &entries);
    let note = format!("moving window of {window} episodes · circles: validation");
    c.text(&note, x_end + 10.0, 18.0, 12.0, theme::GREY, Align::Left);
    let max_ep = runs
        .iter()
        .filter_map(|(_, l)| l.rl.last().map(|e| e.episode as f64))
        .fold(0.0, f64::max)
        .max(1.0);
    let validation = |f: fn(&Validation) -> Option<f64>| Some(f);
    let panels = [
        Spec {
            title: "success rate",
            series: Box::new(move |l| l.rate("reach_goal", window)),
            val: validation(|v| v.success_rate),
            fixed: Some((0.0, 1.0)),
        },
        Spec {
            title: "collision rate",
            series: Box::new(move |l| l.rate("collision", window)),
            val: validation(|v| v.collision_rate),
            fixed: None,
        },
        Spec {
            title: "timeout rate",
            series: Box::new(move |l| l.rate("timeout", window)),
            val: validation(|v| v.timeout_rate),
            fixed: None,
        },
        Spec {
            title: "discounted return",
            series: Box::new(move |l| l.smoothed(|e| e.discounted_return, window)),
            val: validation(|v| v.total_reward),
            fixed: None,
        },
        Spec {
            title: "epsilon",
            series: Box::new(|l| l.smoothed(|e| e.epsilon, 1)),
            val: None,
            fixed: None,
        },
        Spec {
            title: "loss (RL batches)",
            series: Box::new(move |l| l.smoothed(|e| e.loss, window)),
            val: None,
            fixed: None,
        },
    ];
    let (pw, ph) = ((w as f32 - 16.0) / 3.0, (h as f32 - 40.0) / 2.0);
    for (i, spec) in panels.iter().enumerate() {
        let (title, fixed) = (spec.title, spec.fixed);
        let data: Vec<Vec<(f64, f64)>> = runs.iter().map(|(_, l)| thin((spec.series)(l))).collect();
        let marks: Vec<Vec<(f64, f64)>> = runs
            .iter()
            .map(|(_, l)| match spec.val {
                Some(f) => l
                    .val
                    .iter()
                    .filter_map(|v| f(v).map(|y| (v.episode as f64, y)))
                    .collect(),
                None => Vec::new(),
            })
            .collect();
        let ys = data.iter().chain(&marks).flatten().map(|p| p.1);
        let mut yr = fixed.unwrap_or_else(|| range_of(ys, (0.0, 1.0)));
        if fixed.is_none() && title.ends_with("rate") {
            yr = (0.0, yr.1.max(0.05));
        }
        let (col, row) = (i % 3, i / 3);
        let bx = (8.0 + col as f32 * pw, 36.0 + row as f32 * ph, pw, ph);
        let ax = panel(&mut c, bx, (0.0, max_ep), yr, title, "RL episode", true);
        for (k, (d, m)) in data.iter().zip(&marks).enumerate() {
            let colr = theme::SERIES[k % theme::SERIES.len()];
            ax.line(&mut c, d, colr, 1.6);
            ax.markers(&mut c, m, colr, 3.5);
        }
        if data.iter().all(Vec::is_empty) {
            let (l, t, aw, ah) = ax.area;
            c.text(
                "no RL episodes",
                l + aw / 2.0,
                t + ah / 2.0,
                12.0,
                theme::GREY,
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
    fn thinning_keeps_the_last_point_and_bounds_the_count() {
        let v: Vec<(f64, f64)> = (0..10_001).map(|i| (i as f64, 0.0)).collect();
        let t = thin(v);
        assert!(t.len() <= MAX_POINTS + 1);
        assert_eq!(t.last().unwrap().0, 10_000.0);
    }

    #[test]
    fn zero_window_and_no_runs_are_errors() {
        assert!(learning_curves(&[], 10).is_err());
        assert!(learning_curves(&[("a".into(), TrainLog::default())], 0).is_err());
    }
}
