//! The still trajectory plot of one episode as SVG (CrowdNav's `--traj` figure): every
//! agent's path with discs at regular times, time labels on the robot's path, goals,
//! obstacles, and a title with the outcome. Plain text output, no dependencies; the
//! viewer's sans-serif font shows the labels.

use crate::canvas::{Rgba, theme};
use crate::view::{View, bounds};
use socnav_sim::EpisodeLog;
use std::fmt::Write as _;

const HEADER: f64 = 46.0;

fn pts(v: &View, it: impl Iterator<Item = (f64, f64)>) -> String {
    let mut s = String::new();
    for (x, y) in it {
        let (px, py) = v.px(x, y);
        let _ = write!(s, "{px:.1},{py:.1} ");
    }
    s.trim_end().to_string()
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The SVG document of `log`'s trajectories, `width` pixels wide; an error when the log
/// is inconsistent (see [`crate::episodes::check`]).
pub fn trajectory_svg(log: &EpisodeLog, width: u32) -> crate::Result<String> {
    crate::episodes::check(log)?;
    let w = width.max(64) as f64;
    let v = View::fit(bounds(log), 0.0, HEADER, w);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="DejaVu Sans, Arial, sans-serif">"#,
        h = w + HEADER
    );
    let _ = writeln!(
        s,
        r#"<rect width="100%" height="100%" fill="{}"/>"#,
        theme::BACKGROUND.hex()
    );
    let title = format!(
        "{} · {} case {} · {} after {:.2} s",
        log.policy,
        log.case.phase.name(),
        log.case.case,
        log.outcome.name(),
        log.time
    );
    let _ = writeln!(
        s,
        r#"<text x="8" y="20" font-size="14" fill="{}">{}</text>"#,
        theme::INK.hex(),
        esc(&title)
    );
    let _ = writeln!(
        s,
        r#"<text x="8" y="{:.0}" font-size="11" fill="{}">discs every 1 s · numbered: final positions · yellow: robot</text>"#,
        38.0,
        theme::GREY.hex()
    );
    for poly in &log.obstacles {
        let p = pts(&v, poly.iter().map(|p| (p[0], p[1])));
        let _ = writeln!(
            s,
            r#"<polygon points="{p}" fill="{}" stroke="{}"/>"#,
            theme::OBSTACLE.hex(),
            theme::INK.hex()
        );
    }
    let every = ((1.0 / log.time_step.max(1e-9)).round() as usize).max(1);
    let disc = |s: &mut String, x: f64, y: f64, r: f64, fill: Rgba, op: f64| {
        let (px, py) = v.px(x, y);
        let _ = writeln!(
            s,
            r#"<circle cx="{px:.1}" cy="{py:.1}" r="{:.1}" fill="{}" fill-opacity="{op:.2}" stroke="{}" stroke-width="0.6"/>"#,
            v.len(r),
            fill.hex(),
            theme::INK.hex()
        );
    };
    for (i, spec) in log.humans.iter().enumerate() {
        let col = theme::SERIES[i % theme::SERIES.len()];
        let p = pts(
            &v,
            log.frames.iter().map(|f| (f.humans[i][0], f.humans[i][1])),
        );
        let _ = writeln!(
            s,
            r#"<polyline points="{p}" fill="none" stroke="{}" stroke-width="1.5"/>"#,
            col.hex()
        );
        for f in log.frames.iter().step_by(every) {
            disc(
                &mut s,
                f.humans[i][0],
                f.humans[i][1],
                spec.radius,
                col,
                0.25,
            );
        }
        let last = &log.frames[log.frames.len() - 1].humans[i];
        disc(&mut s, last[0], last[1], spec.radius, col, 0.8);
        let (px, py) = v.px(last[0], last[1]);
        let _ = writeln!(
            s,
            r#"<text x="{px:.1}" y="{:.1}" font-size="11" text-anchor="middle" fill="{}">{i}</text>"#,
            py + 4.0,
            theme::BACKGROUND.hex()
        );
    }
    let p = pts(&v, log.frames.iter().map(|f| (f.robot[0], f.robot[1])));
    let _ = writeln!(
        s,
        r#"<polyline points="{p}" fill="none" stroke="{}" stroke-width="2"/>"#,
        theme::ROBOT.hex()
    );
    for (k, f) in log.frames.iter().enumerate().step_by(every) {
        disc(
            &mut s,
            f.robot[0],
            f.robot[1],
            log.robot.radius,
            theme::ROBOT,
            0.35,
        );
        if k % (2 * every) == 0 {
            let (px, py) = v.px(f.robot[0], f.robot[1]);
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{py:.1}" font-size="10" fill="{}">{:.0} s</text>"#,
                px + v.len(log.robot.radius) + 2.0,
                theme::INK.hex(),
                f.t
            );
        }
    }
    let (gx, gy) = v.px(log.robot.goal[0], log.robot.goal[1]);
    let r = v.len(0.3).max(6.0) as f64;
    let star: Vec<String> = (0..10)
        .map(|i| {
            let a = std::f64::consts::PI * (i as f64 / 5.0 - 0.5);
            let rr = if i % 2 == 0 { r } else { r * 0.45 };
            format!(
                "{:.1},{:.1}",
                gx as f64 + rr * a.cos(),
                gy as f64 + rr * a.sin()
            )
        })
        .collect();
    let _ = writeln!(
        s,
        r#"<polygon points="{}" fill="{}"/>"#,
        star.join(" "),
        theme::GOAL.hex()
    );
    s.push_str("</svg>\n");
    Ok(s)
}
