//! Evaluation results across runs: reading `metrics.json` (as `socnav eval` writes it) and
//! the bar-chart figure of success rate, collision rate, navigation time and discomfort
//! frequency with their 95 % intervals as error bars.

use crate::canvas::{Canvas, theme};
use crate::chart::{nice_ticks, panel};
use crate::error::{RenderError, Result};
use crate::text::{Align, text_width};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The fields of `metrics.json` the plots and reports use (others are ignored).
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct EvalMetrics {
    /// Episodes evaluated.
    pub episodes: usize,
    /// Success rate and Wilson interval.
    pub success_rate: f64,
    /// 95 % interval.
    pub success_rate_ci: [f64; 2],
    /// Collision rate.
    pub collision_rate: f64,
    /// 95 % interval.
    pub collision_rate_ci: [f64; 2],
    /// Timeout rate.
    pub timeout_rate: f64,
    /// 95 % interval.
    pub timeout_rate_ci: [f64; 2],
    /// Mean navigation time of successes, seconds.
    pub nav_time: f64,
    /// 95 % interval.
    #[serde(default)]
    pub nav_time_ci: Option<[f64; 2]>,
    /// Mean discounted return.
    pub discounted_reward: f64,
    /// 95 % interval.
    #[serde(default)]
    pub discounted_reward_ci: Option<[f64; 2]>,
    /// Danger steps / all steps.
    pub discomfort_frequency: f64,
    /// 95 % interval.
    #[serde(default)]
    pub discomfort_frequency_ci: Option<[f64; 2]>,
    /// Mean closest gap in danger, metres.
    #[serde(default)]
    pub min_separation_in_danger: Option<f64>,
    /// Mean path length of successes, metres.
    #[serde(default)]
    pub path_length: Option<f64>,
    /// Success weighted by path length.
    #[serde(default)]
    pub spl: Option<f64>,
    /// Mean absolute jerk.
    #[serde(default)]
    pub jerk: Option<f64>,
}

/// `DIR/metrics.json`, else `DIR/test/metrics.json` (training runs), else `DIR` itself
/// when it is a file.
pub fn metrics_path(dir: &Path) -> Option<PathBuf> {
    if dir.is_file() {
        return Some(dir.to_path_buf());
    }
    [
        dir.join(socnav_records::names::eval::METRICS_JSON),
        dir.join("test")
            .join(socnav_records::names::eval::METRICS_JSON),
    ]
    .into_iter()
    .find(|p| p.is_file())
}

/// Largest accepted `metrics.json`, bytes (the file `socnav eval` writes is about 2 KB).
pub const MAX_METRICS_BYTES: u64 = 16 << 20;

/// Reads a `metrics.json` and checks every value the plots and reports use (see
/// [`check_metrics`]).
pub fn read_metrics(path: &Path) -> Result<EvalMetrics> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(RenderError::read(path))?;
    let mut bytes = Vec::new();
    file.take(MAX_METRICS_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(RenderError::read(path))?;
    if bytes.len() as u64 > MAX_METRICS_BYTES {
        return Err(RenderError::Json {
            path: path.display().to_string(),
            message: format!(
                "larger than {} MiB, the most accepted for a metrics file (not a file `socnav eval` wrote?)",
                MAX_METRICS_BYTES >> 20
            ),
        });
    }
    parse_metrics(&bytes, &path.display().to_string())
}

/// Parses and checks the bytes of a `metrics.json`; `name` labels errors. For tests and
/// fuzzing.
pub fn parse_metrics(bytes: &[u8], name: &str) -> Result<EvalMetrics> {
    let json = |message: String| RenderError::Json {
        path: name.to_string(),
        message,
    };
    if let Some(i) = bytes.iter().position(|&b| b == 0) {
        return Err(json(format!(
            "NUL byte at byte {} (a file cut short while being written, or not a text file)",
            i + 1
        )));
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        json(format!(
            "not UTF-8 text (invalid byte at byte {})",
            e.valid_up_to() + 1
        ))
    })?;
    let m: EvalMetrics = serde_json::from_str(text)
        .map_err(|e| json(crate::episodes::json_error(text, &e, "metrics file")))?;
    check_metrics(&m).map_err(|(field, message)| RenderError::JsonField {
        path: name.to_string(),
        field,
        message,
    })?;
    Ok(m)
}

/// Checks the values of `m`: at least one episode; rates, their intervals and SPL in
/// [0, 1]; times, lengths and jerk finite and >= 0; the return finite; every interval
/// `[lo, hi]` with `lo <= hi`. The error is `(field, message)`.
pub fn check_metrics(m: &EvalMetrics) -> std::result::Result<(), (String, String)> {
    let bad = |field: &str, v: f64, range: &str| {
        Err((
            field.to_string(),
            format!("`{field}` = {v} is outside its range (must be {range})"),
        ))
    };
    if m.episodes == 0 {
        return Err((
            "episodes".into(),
            "`episodes` = 0: no episodes were evaluated".into(),
        ));
    }
    let unit = |field: &str, v: f64| {
        if v.is_finite() && (0.0..=1.0).contains(&v) {
            Ok(())
        } else {
            bad(field, v, "in [0, 1]")
        }
    };
    let non_neg = |field: &str, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            bad(field, v, "a finite number >= 0")
        }
    };
    let finite = |field: &str, v: f64| {
        if v.is_finite() {
            Ok(())
        } else {
            bad(field, v, "a finite number")
        }
    };
    type Check<'a> = &'a dyn Fn(&str, f64) -> std::result::Result<(), (String, String)>;
    let interval = |field: &str, ci: Option<[f64; 2]>, each: Check| {
        let Some([lo, hi]) = ci else {
            return Ok(());
        };
        each(&format!("{field}[0]"), lo)?;
        each(&format!("{field}[1]"), hi)?;
        if lo > hi {
            return Err((
                field.to_string(),
                format!("`{field}` = [{lo}, {hi}] has its lower end above its upper end"),
            ));
        }
        Ok(())
    };
    for (f, v, ci) in [
        ("success_rate", m.success_rate, m.success_rate_ci),
        ("collision_rate", m.collision_rate, m.collision_rate_ci),
        ("timeout_rate", m.timeout_rate, m.timeout_rate_ci),
    ] {
        unit(f, v)?;
        interval(&format!("{f}_ci"), Some(ci), &unit)?;
    }
    unit("discomfort_frequency", m.discomfort_frequency)?;
    interval("discomfort_frequency_ci", m.discomfort_frequency_ci, &unit)?;
    non_neg("nav_time", m.nav_time)?;
    interval("nav_time_ci", m.nav_time_ci, &non_neg)?;
    finite("discounted_reward", m.discounted_reward)?;
    interval("discounted_reward_ci", m.discounted_reward_ci, &finite)?;
    for (f, v) in [
        ("min_separation_in_danger", m.min_separation_in_danger),
        ("path_length", m.path_length),
        ("jerk", m.jerk),
    ] {
        if let Some(v) = v {
            non_neg(f, v)?;
        }
    }
    if let Some(v) = m.spl {
        unit("spl", v)?;
    }
    Ok(())
}

/// Reads the metrics of an evaluation (or training) directory.
pub fn read_dir_metrics(dir: &Path) -> Result<EvalMetrics> {
    let Some(p) = metrics_path(dir) else {
        return Err(RenderError::Io {
            what: "reading",
            path: dir
                .join(socnav_records::names::eval::METRICS_JSON)
                .display()
                .to_string(),
            cause: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "no metrics.json (nor test/metrics.json) in this directory",
            ),
        });
    };
    read_metrics(&p)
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
