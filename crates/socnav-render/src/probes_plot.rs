//! The reward-predictor monitor (`socnav plot probes DIR`): from `predictor.csv` (written by
//! a `--reward predictor` training run), the normalised predicted reward of the four probe
//! states (Success, Other, Discomfort, Collision) and the held-out ranking accuracy at
//! every fit, against RL episode (the warm-up fit is episode 0). Expected shape (slides):
//! Success highest, Collision lowest, clearly separated.

use crate::canvas::{Canvas, Rgba, theme};
use crate::chart::{legend, panel, range_of};
use crate::error::{RenderError, Result};
use std::path::Path;

pub use socnav_records::predictor_csv::{Fit, PROBES};

/// Reads `predictor.csv` (the records' one reader, [`socnav_records::predictor_csv`]).
pub fn read(path: &Path) -> Result<Vec<Fit>> {
    Ok(socnav_records::predictor_csv::read(path)?)
}

/// Parses the text of `predictor.csv` (`name` is used in errors).
pub fn parse(text: &str, name: &str) -> Result<Vec<Fit>> {
    Ok(socnav_records::predictor_csv::parse(text, name)?)
}

/// Probe colours: success green, other grey, discomfort orange, collision red.
pub const PROBE_COLOURS: [Rgba; 4] = [
    Rgba::rgb(44, 160, 44),
    Rgba::rgb(120, 120, 120),
    Rgba::rgb(255, 127, 14),
    Rgba::rgb(214, 39, 40),
];

/// Figure size, pixels.
pub const SIZE: (u32, u32) = (960, 380);

/// Draws the two panels: probe rewards, held-out accuracy.
pub fn probes_figure(fits: &[Fit]) -> Result<Canvas> {
    if fits.is_empty() {
        return Err(RenderError::Invalid("no predictor fits to plot".into()));
    }
    let (w, h) = SIZE;
    let mut c = Canvas::new(w, h);
    let entries: Vec<(String, Rgba)> = PROBES
        .iter()
        .zip(PROBE_COLOURS)
        .map(|(p, col)| (format!("probe {p}"), col))
        .collect();
    let x_end = legend(&mut c, 16.0, 18.0, &entries);
    let acc_names = ["state pairs", "state pairs (balanced)", "segment pairs"];
    let acc_entries: Vec<(String, Rgba)> = acc_names
        .iter()
        .enumerate()
        .map(|(i, n)| (n.to_string(), theme::SERIES[i % theme::SERIES.len()]))
        .collect();
    legend(&mut c, x_end + 24.0, 18.0, &acc_entries);
    let x_max = fits.iter().map(|f| f.episode).fold(1.0, f64::max);
    let pw = (w as f32 - 16.0) / 2.0;
    let ph = h as f32 - 40.0;
    let ys = fits.iter().flat_map(|f| f.probes).filter(|v| v.is_finite());
    let ax = panel(
        &mut c,
        (8.0, 36.0, pw, ph),
        (0.0, x_max),
        range_of(ys, (-1.0, 1.0)),
        "predicted reward of the probe states (normalised)",
        "RL episode (0: warm-up fit)",
        true,
    );
    for (k, col) in PROBE_COLOURS.iter().enumerate() {
        let pts: Vec<(f64, f64)> = fits
            .iter()
            .filter(|f| f.probes[k].is_finite())
            .map(|f| (f.episode, f.probes[k]))
            .collect();
        ax.line(&mut c, &pts, *col, 1.8);
        ax.markers(&mut c, &pts, *col, 2.5);
    }
    let lo = fits
        .iter()
        .flat_map(|f| f.accuracy)
        .filter(|v| v.is_finite())
        .fold(1.0, f64::min)
        .min(0.9);
    let ax = panel(
        &mut c,
        (8.0 + pw, 36.0, pw, ph),
        (0.0, x_max),
        ((lo - 0.02).max(0.0), 1.0),
        "held-out ranking accuracy",
        "RL episode (0: warm-up fit)",
        true,
    );
    for k in 0..3 {
        let pts: Vec<(f64, f64)> = fits
            .iter()
            .filter(|f| f.accuracy[k].is_finite())
            .map(|f| (f.episode, f.accuracy[k]))
            .collect();
        let col = theme::SERIES[k % theme::SERIES.len()];
        ax.line(&mut c, &pts, col, 1.8);
        ax.markers(&mut c, &pts, col, 2.5);
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str = "stage,episode,fit_steps,stored_steps,loss,state_accuracy,state_accuracy_balanced,segment_accuracy,probe_success,probe_other,probe_discomfort,probe_collision,shift,scale
warmup,0,300,4659,0.47,0.99,0.92,0.98,0.68,-0.39,-0.05,-0.58,-3.3,5.9
refit,20,350,6141,0.53,0.97,0.90,0.98,0.83,,-0.26,-0.36,-0.6,2.6
";

    #[test]
    fn predictor_csv_parses_by_header_with_missing_probes_as_nan() {
        let fits = parse(CSV, "p.csv").unwrap();
        assert_eq!(fits.len(), 2);
        assert_eq!(fits[1].episode, 20.0);
        assert!(fits[1].probes[1].is_nan());
        assert_eq!(fits[0].accuracy, [0.99, 0.92, 0.98]);
    }

    #[test]
    fn bad_predictor_csv_names_line_and_column() {
        let e = parse("stage,episode\nwarmup,0\n", "p.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("p.csv:1") && e.contains("probe_success"), "{e}");
        let bad = CSV.replace("0.83", "x");
        let e = parse(&bad, "p.csv").unwrap_err().to_string();
        assert!(e.contains("p.csv:3") && e.contains("probe_success"), "{e}");
        let e = parse(CSV.lines().next().unwrap(), "p.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no fits"), "{e}");
    }

    #[test]
    fn probe_figure_draws_the_success_probe_above_the_collision_probe() {
        let fits = parse(CSV, "p.csv").unwrap();
        let c = probes_figure(&fits).unwrap();
        assert_eq!((c.width(), c.height()), SIZE);
        // Somewhere in the left panel there are green and red pixels, green higher up.
        let png = c.png();
        assert!(png.len() > 1000);
        let (green, red) = (PROBE_COLOURS[0], PROBE_COLOURS[3]);
        let near = |x: u32, y: u32, col: Rgba| {
            let p = c.pixmap.pixel(x, y).expect("inside");
            let d = |a: u8, b: u8| (a as i32 - b as i32).abs();
            d(p.red(), col.0) + d(p.green(), col.1) + d(p.blue(), col.2) < 40
        };
        // Below the legend row (y > 40).
        let rows_of = |col: Rgba| -> Vec<u32> {
            (40..SIZE.1)
                .filter(|&y| (60..SIZE.0 / 2).any(|x| near(x, y, col)))
                .collect()
        };
        let (g, r) = (rows_of(green), rows_of(red));
        assert!(!g.is_empty() && !r.is_empty());
        assert!(g.iter().min() < r.iter().min());
    }
}
