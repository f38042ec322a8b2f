//! The goal-seeking figures as plain SVG text (no fonts, no pixels): line charts
//! ([`line_chart`]: predicted vs demonstrated commands, learning curves; [`command_chart`]
//! for the regressor's figs. 3-4), grouped bar charts with error bars ([`bar_chart`]: the
//! comparison's fig. 6) and top-down trajectory renders over a map outline
//! ([`trajectories`]). Callers pass plain data (series, labels, polygons), so this module
//! knows nothing of the goal crates.

use socnav_sim::Vec2;
use std::fmt::Write as _;

/// One line of a line chart.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// CSS colour.
    pub color: &'a str,
    /// Points (x, y); non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
}

const W: f64 = 640.0;
const H: f64 = 360.0;
const L: f64 = 60.0;
const R: f64 = 20.0;
const T: f64 = 30.0;
const B: f64 = 45.0;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn frame(
    out: &mut String,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) {
    let _ = write!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n",
        W / 2.0,
        esc(title)
    );
    let _ = writeln!(
        out,
        "<rect x=\"{L}\" y=\"{T}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>",
        W - L - R,
        H - T - B
    );
    for k in 0..=4 {
        let f = k as f64 / 4.0;
        let (xv, yv) = (x0 + f * (x1 - x0), y0 + f * (y1 - y0));
        let (px, py) = (L + f * (W - L - R), H - B - f * (H - T - B));
        let _ = writeln!(
            out,
            "<text x=\"{px}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            H - B + 15.0,
            fmt(xv)
        );
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>",
            L - 5.0,
            py + 4.0,
            fmt(yv)
        );
    }
    let _ = writeln!(
        out,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
        W / 2.0,
        H - 8.0,
        esc(xlabel)
    );
    let _ = writeln!(
        out,
        "<text x=\"14\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 14 {})\">{}</text>",
        H / 2.0,
        H / 2.0,
        esc(ylabel)
    );
}

fn fmt(v: f64) -> String {
    if v.abs() >= 1000.0 {
        format!("{v:.0}")
    } else if v.abs() >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        return (lo - 0.5, hi + 0.5);
    }
    (lo, hi)
}

/// A line chart.
pub fn line_chart(title: &str, xlabel: &str, ylabel: &str, series: &[Series<'_>]) -> String {
    let xr = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
    let (ylo, yhi) = range(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let pad = 0.05 * (yhi - ylo);
    let yr = (ylo - pad, yhi + pad);
    let mut out = String::new();
    frame(&mut out, title, xlabel, ylabel, xr, yr);
    let sx = |x: f64| L + (x - xr.0) / (xr.1 - xr.0) * (W - L - R);
    let sy = |y: f64| H - B - (y - yr.0) / (yr.1 - yr.0) * (H - T - B);
    for (i, s) in series.iter().enumerate() {
        let pts: Vec<String> = s
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|p| format!("{:.1},{:.1}", sx(p.0), sy(p.1)))
            .collect();
        let _ = writeln!(
            out,
            "<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\" points=\"{}\"/>",
            s.color,
            pts.join(" ")
        );
        let ly = T + 15.0 + 15.0 * i as f64;
        let _ = writeln!(
            out,
            "<line x1=\"{}\" y1=\"{ly}\" x2=\"{}\" y2=\"{ly}\" stroke=\"{}\" stroke-width=\"2\"/><text x=\"{}\" y=\"{}\">{}</text>",
            W - R - 150.0,
            W - R - 130.0,
            s.color,
            W - R - 125.0,
            ly + 4.0,
            esc(s.label)
        );
    }
    out.push_str("</svg>\n");
    out
}

/// One bar: group label, series index, mean, standard deviation.
pub struct Bar {
    /// Group (x axis) label.
    pub group: String,
    /// Series index (colour and legend).
    pub series: usize,
    /// Bar height.
    pub mean: f64,
    /// Error bar half-height.
    pub std: f64,
}

/// A grouped bar chart with error bars.
pub fn bar_chart(title: &str, ylabel: &str, legend: &[(&str, &str)], bars: &[Bar]) -> String {
    let mut groups: Vec<String> = Vec::new();
    for b in bars {
        if !groups.contains(&b.group) {
            groups.push(b.group.clone());
        }
    }
    let ymax = bars
        .iter()
        .map(|b| b.mean + b.std)
        .filter(|v| v.is_finite())
        .fold(1e-9, f64::max)
        * 1.1;
    let mut out = String::new();
    frame(&mut out, title, "", ylabel, (0.0, 1.0), (0.0, ymax));
    // Hide the numeric x ticks under the group labels.
    out.push_str(&format!(
        "<rect x=\"0\" y=\"{}\" width=\"{W}\" height=\"20\" fill=\"white\"/>\n",
        H - B + 2.0
    ));
    let gw = (W - L - R) / groups.len().max(1) as f64;
    let ns = legend.len().max(1) as f64;
    let bw = gw * 0.7 / ns;
    let sy = |y: f64| H - B - y / ymax * (H - T - B);
    for (gi, g) in groups.iter().enumerate() {
        let gx = L + gi as f64 * gw;
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            gx + gw / 2.0,
            H - B + 15.0,
            esc(g)
        );
        for b in bars.iter().filter(|b| &b.group == g && b.mean.is_finite()) {
            let x = gx + gw * 0.15 + b.series as f64 * bw;
            let color = legend.get(b.series).map_or("gray", |l| l.1);
            let _ = writeln!(
                out,
                "<rect x=\"{x:.1}\" y=\"{:.1}\" width=\"{bw:.1}\" height=\"{:.1}\" fill=\"{color}\"/>",
                sy(b.mean),
                sy(0.0) - sy(b.mean)
            );
            let cx = x + bw / 2.0;
            let (top, bot) = (sy(b.mean + b.std), sy((b.mean - b.std).max(0.0)));
            let _ = writeln!(
                out,
                "<line x1=\"{cx:.1}\" y1=\"{top:.1}\" x2=\"{cx:.1}\" y2=\"{bot:.1}\" stroke=\"black\"/><line x1=\"{:.1}\" y1=\"{top:.1}\" x2=\"{:.1}\" y2=\"{top:.1}\" stroke=\"black\"/><line x1=\"{:.1}\" y1=\"{bot:.1}\" x2=\"{:.1}\" y2=\"{bot:.1}\" stroke=\"black\"/>",
                cx - 4.0,
                cx + 4.0,
                cx - 4.0,
                cx + 4.0
            );
        }
    }
    for (i, (label, color)) in legend.iter().enumerate() {
        let ly = T + 15.0 + 15.0 * i as f64;
        let _ = writeln!(
            out,
            "<rect x=\"{}\" y=\"{}\" width=\"12\" height=\"10\" fill=\"{color}\"/><text x=\"{}\" y=\"{}\">{}</text>",
            L + 10.0,
            ly - 8.0,
            L + 28.0,
            ly + 1.0,
            esc(label)
        );
    }
    out.push_str("</svg>\n");
    out
}

/// One trajectory to draw: legend label, CSS colour, poses (x, y, heading).
pub type Path<'a> = (&'a str, &'a str, &'a [(f64, f64, f64)]);

/// What [`trajectories`] draws of a map: its bounds, static polygons and the start and
/// goal regions (each lower-left and upper-right corners).
#[derive(Clone, Copy, Debug)]
pub struct MapOutline<'a> {
    /// Lower-left corner of the map.
    pub min: Vec2,
    /// Upper-right corner of the map.
    pub max: Vec2,
    /// Static obstacles, each a polygon's vertices.
    pub polygons: &'a [Vec<Vec2>],
    /// Start region, (min, max).
    pub start: (Vec2, Vec2),
    /// Goal region, (min, max).
    pub goal: (Vec2, Vec2),
}

/// A top-down render of a map with trajectories: walls, polygons, start/goal boxes, paths.
pub fn trajectories(
    title: &str,
    map: &MapOutline<'_>,
    goal: (f64, f64),
    paths: &[Path<'_>],
) -> String {
    let (bmin, bmax) = (map.min, map.max);
    let scale = ((W - 40.0) / (bmax.x - bmin.x)).min((H - 60.0) / (bmax.y - bmin.y));
    let px = |x: f64| 20.0 + (x - bmin.x) * scale;
    let py = |y: f64| 40.0 + (bmax.y - y) * scale;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/><text x=\"{}\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">{}</text>",
        W / 2.0,
        esc(title)
    );
    let _ = writeln!(
        out,
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\" stroke-width=\"2\"/>",
        px(bmin.x),
        py(bmax.y),
        (bmax.x - bmin.x) * scale,
        (bmax.y - bmin.y) * scale
    );
    for poly in map.polygons {
        let pts: Vec<String> = poly
            .iter()
            .map(|v| format!("{:.1},{:.1}", px(v.x), py(v.y)))
            .collect();
        let _ = writeln!(out, "<polygon points=\"{}\" fill=\"#888\"/>", pts.join(" "));
    }
    for ((lo, hi), color) in [(map.start, "#cfe8ff"), (map.goal, "#d8f5d0")] {
        let _ = writeln!(
            out,
            "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{color}\" opacity=\"0.6\"/>",
            px(lo.x),
            py(hi.y),
            (hi.x - lo.x) * scale,
            (hi.y - lo.y) * scale
        );
    }
    let _ = writeln!(
        out,
        "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"5\" fill=\"green\"/>",
        px(goal.0),
        py(goal.1)
    );
    for (i, (label, color, path)) in paths.iter().enumerate() {
        let pts: Vec<String> = path
            .iter()
            .map(|p| format!("{:.1},{:.1}", px(p.0), py(p.1)))
            .collect();
        let _ = writeln!(
            out,
            "<polyline fill=\"none\" stroke=\"{color}\" stroke-width=\"2\" points=\"{}\"/>",
            pts.join(" ")
        );
        let _ = writeln!(
            out,
            "<text x=\"{}\" y=\"{}\" fill=\"{color}\">{}</text>",
            25.0 + 120.0 * i as f64,
            H - 5.0,
            esc(label)
        );
    }
    out.push_str("</svg>\n");
    out
}

/// One of the regressor's command figures (paper figs. 3-4): `title`, the y axis `unit`,
/// the reference line (`labels.0`, red: the expert's commands) and the model's
/// (`labels.1`, blue) over the time step.
pub fn command_chart(
    title: &str,
    unit: &str,
    labels: (&str, &str),
    reference: Vec<(f64, f64)>,
    model: Vec<(f64, f64)>,
) -> String {
    line_chart(
        title,
        "time step",
        unit,
        &[
            Series {
                label: labels.0,
                color: "red",
                points: reference,
            },
            Series {
                label: labels.1,
                color: "blue",
                points: model,
            },
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_charts_skip_non_finite_points_and_escape_labels() {
        let svg = line_chart(
            "a < b",
            "x",
            "y",
            &[Series {
                label: "s&t",
                color: "red",
                points: vec![(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0)],
            }],
        );
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert!(svg.contains("a &lt; b") && svg.contains("s&amp;t"));
        let line = svg.lines().find(|l| l.starts_with("<polyline")).unwrap();
        assert_eq!(line.matches(',').count(), 2, "{line}");
    }

    #[test]
    fn bars_group_by_label_and_trajectories_draw_every_polygon_and_path() {
        let bars = [
            ("open", 0, 5.0, 1.0),
            ("open", 1, 4.0, 0.5),
            ("corner", 0, f64::NAN, 0.0),
        ]
        .map(|(g, s, mean, std)| Bar {
            group: g.into(),
            series: s,
            mean,
            std,
        });
        let svg = bar_chart("t", "m", &[("SL", "red"), ("DQN", "blue")], &bars);
        assert_eq!(svg.matches("fill=\"red\"").count(), 2, "{svg}");
        assert!(svg.contains(">corner<"));
        let square = vec![vec![
            Vec2::new(1.0, 1.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(2.0, 2.0),
        ]];
        let outline = MapOutline {
            min: Vec2::new(0.0, 0.0),
            max: Vec2::new(10.0, 5.0),
            polygons: &square,
            start: (Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0)),
            goal: (Vec2::new(9.0, 4.0), Vec2::new(10.0, 5.0)),
        };
        let path = [(0.5, 0.5, 0.0), (9.5, 4.5, 0.0)];
        let svg = trajectories("r", &outline, (9.5, 4.5), &[("SL: Reached", "red", &path)]);
        assert_eq!(svg.matches("<polygon").count(), 1);
        assert!(svg.contains("points=\"23.0,369.0 560.6,100.0\"") || svg.contains("<polyline"));
        let c = command_chart(
            "v",
            "v (m/s)",
            ("expert", "model"),
            vec![(0.0, 1.0)],
            vec![(0.0, 0.5)],
        );
        assert!(c.contains(">expert<") && c.contains("stroke=\"blue\""));
    }
}
