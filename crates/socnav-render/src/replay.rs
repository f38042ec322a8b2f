//! Writing a whole episode: animated GIF, MP4 (through `ffmpeg` when it is on PATH), a
//! PNG still of one frame, or the SVG trajectory plot; the format follows the output's
//! extension. Every file is written atomically (temporary file, then rename).

use crate::episodes::num;
use crate::error::{RenderError, Result};
use crate::gif_out::GifWriter;
use crate::scene::{FrameStyle, Scene};
use socnav_sim::EpisodeLog;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

/// Output formats of `socnav render`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Animated GIF.
    Gif,
    /// H.264 MP4 via `ffmpeg`.
    Mp4,
    /// One frame as PNG.
    Png,
    /// Still trajectory plot as SVG.
    Svg,
}

impl Format {
    /// The format named by `path`'s extension.
    pub fn of(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("gif") => Ok(Format::Gif),
            Some("mp4") => Ok(Format::Mp4),
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            _ => Err(RenderError::Invalid(format!(
                "{}: unknown output format; use .gif, .mp4, .svg or .png",
                path.display()
            ))),
        }
    }
}

/// How a replay is timed and drawn. With the `clap` feature, `socnav render`'s flags
/// (the docs are their help; the flags of [`FrameStyle`] first).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct ReplayOptions {
    /// Frame appearance.
    #[cfg_attr(feature = "clap", command(flatten))]
    pub style: FrameStyle,
    /// Playback speed relative to simulated time (2.0: twice as fast).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 1.0))]
    pub speed: f64,
    /// Draw every N-th step (the last frame is always drawn).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 1))]
    pub stride: usize,
    /// Seconds the last frame stays before the GIF loops.
    #[cfg_attr(feature = "clap", arg(skip = 1.5))]
    pub hold_seconds: f64,
    /// Frame to draw for PNG output (default: the last).
    #[cfg_attr(feature = "clap", arg(long))]
    pub frame: Option<usize>,
}

impl Default for ReplayOptions {
    fn default() -> Self {
        ReplayOptions {
            style: FrameStyle::default(),
            speed: 1.0,
            stride: 1,
            hold_seconds: 1.5,
            frame: None,
        }
    }
}

/// Accepted `--speed` range (playback speed relative to simulated time).
pub const SPEED_RANGE: (f64, f64) = (0.01, 100.0);
/// Accepted `--width` range, pixels.
pub const WIDTH_RANGE: (u32, u32) = (64, 4096);
/// Longest accepted `--trail`, seconds.
pub const MAX_TRAIL_SECONDS: f64 = 1e4;
/// Longest accepted hold of the last frame, seconds.
pub const MAX_HOLD_SECONDS: f64 = 600.0;
/// Most pixels an animation (GIF, MP4) may draw in all, frames × width × height: about
/// 3,800 frames at the default 480 px width (ten times a 100-step episode at 4096 px):
/// 15-20 s at the benchmarked 4-5 ms a frame, about 70 s on a loaded 2-core machine.
/// Longer replays are refused with the `--stride` that fits.
pub const MAX_ANIMATION_PIXELS: u64 = 1_000_000_000;
/// Most agents an animation may draw in all, frames × (humans + 1): each may cost up to
/// a canvas-sized fill (a huge disc), so this bounds the drawing in the worst case.
pub const MAX_ANIMATION_AGENTS: u64 = 1_000_000;
/// Accepted MP4 frame rates (`speed / (time_step × stride)`), frames per second.
pub const MP4_FPS_RANGE: (f64, f64) = (0.01, 1000.0);

impl ReplayOptions {
    /// Checks every option against its accepted range; the error names the flag.
    pub fn check(&self) -> Result<()> {
        let (slo, shi) = SPEED_RANGE;
        if !(self.speed.is_finite() && self.speed >= slo && self.speed <= shi) {
            return Err(RenderError::Invalid(format!(
                "--speed must be in [{slo}, {shi}] (times simulated time), got {}",
                num(self.speed)
            )));
        }
        if self.stride == 0 {
            return Err(RenderError::Invalid("--stride must be at least 1".into()));
        }
        let (wlo, whi) = WIDTH_RANGE;
        if !(wlo..=whi).contains(&self.style.width) {
            return Err(RenderError::Invalid(format!(
                "--width must be {wlo}..={whi} pixels, got {}",
                self.style.width
            )));
        }
        let t = self.style.trail_seconds;
        if !(t.is_finite() && (0.0..=MAX_TRAIL_SECONDS).contains(&t)) {
            return Err(RenderError::Invalid(format!(
                "--trail must be in [0, {MAX_TRAIL_SECONDS}] seconds, got {}",
                num(t)
            )));
        }
        let h = self.hold_seconds;
        if !(h.is_finite() && (0.0..=MAX_HOLD_SECONDS).contains(&h)) {
            return Err(RenderError::Invalid(format!(
                "the last frame's hold must be in [0, {MAX_HOLD_SECONDS}] seconds, got {}",
                num(h)
            )));
        }
        Ok(())
    }
}

/// Refuses an animation of `frames` frames of `width` × `height` pixels beyond
/// [`MAX_ANIMATION_PIXELS`], naming the `--stride` (of `total` frames at `stride`) that
/// would fit.
fn check_animation(
    frames: usize,
    total: usize,
    stride: usize,
    (width, height): (u32, u32),
    humans: usize,
) -> Result<()> {
    let per = width as u64 * height as u64;
    let pixels = frames as u64 * per;
    let agents = frames as u64 * (humans as u64 + 1);
    if pixels <= MAX_ANIMATION_PIXELS && agents <= MAX_ANIMATION_AGENTS {
        return Ok(());
    }
    if pixels <= MAX_ANIMATION_PIXELS {
        let fit = (MAX_ANIMATION_AGENTS / (humans as u64 + 1)).max(2);
        let need = (total as u64).div_ceil(fit - 1).max(stride as u64 + 1);
        return Err(RenderError::Invalid(format!(
            "the replay would draw {frames} frames of {humans} humans, more than the \
             {MAX_ANIMATION_AGENTS} agent drawings an animation may have (about {fit} frames): \
             draw every N-th step with --stride {need} or more \
             (a .png of one --frame or the .svg has no such limit)"
        )));
    }
    let fit = (MAX_ANIMATION_PIXELS / per.max(1)).max(2);
    let need = (total as u64).div_ceil(fit - 1).max(stride as u64 + 1);
    Err(RenderError::Invalid(format!(
        "the replay would draw {frames} frames of {width}x{height} pixels, more than the \
         {} pixels an animation may have (about {fit} frames at this size): \
         draw every N-th step with --stride {need} or more, or use a smaller --width \
         (a .png of one --frame or the .svg has no such limit)",
        num(MAX_ANIMATION_PIXELS as f64)
    )))
}

/// The smallest stride, at least `opts.stride`, at which `log`'s animation fits the
/// limits ([`MAX_ANIMATION_PIXELS`], [`MAX_ANIMATION_AGENTS`]): for callers that render
/// episodes of any length without asking (`socnav eval --render`).
pub fn stride_that_fits(log: &EpisodeLog, opts: &ReplayOptions) -> usize {
    let width = opts.style.width.clamp(WIDTH_RANGE.0, WIDTH_RANGE.1);
    let size = (width, width + crate::scene::HEADER + crate::scene::FOOTER);
    let fits = |s: usize| {
        check_animation(
            frame_indices(log.frames.len(), s).len(),
            log.frames.len(),
            s,
            size,
            log.humans.len(),
        )
        .is_ok()
    };
    let mut s = opts.stride.max(1);
    while !fits(s) {
        s = (s * 2).min(log.frames.len().max(1));
        if s >= log.frames.len() {
            break;
        }
    }
    s
}

/// The frame indices a replay shows: every `stride`-th, always ending on the last.
pub fn frame_indices(frames: usize, stride: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..frames).step_by(stride.max(1)).collect();
    if frames > 0 && v.last() != Some(&(frames - 1)) {
        v.push(frames - 1);
    }
    v
}

/// Writes `log` to `out` in the format its extension names.
pub fn render_episode(log: &EpisodeLog, out: &Path, opts: &ReplayOptions) -> Result<()> {
    crate::episodes::check(log)?;
    opts.check()?;
    match Format::of(out)? {
        Format::Gif => {
            let bytes = gif_bytes(log, opts)?;
            write_atomic(out, &bytes)
        }
        Format::Png => {
            let scene = Scene::new(log, opts.style.clone())?;
            let k = opts.frame.unwrap_or(scene.frames() - 1);
            if k >= scene.frames() {
                return Err(RenderError::Invalid(format!(
                    "--frame {k} does not exist: the episode has frames 0..={}",
                    scene.frames() - 1
                )));
            }
            write_atomic(out, &scene.draw(k).png())
        }
        Format::Svg => write_atomic(
            out,
            crate::svg::trajectory_svg(log, opts.style.width)?.as_bytes(),
        ),
        Format::Mp4 => mp4(log, out, opts),
    }
}

/// The GIF of `log`, in memory.
pub fn gif_bytes(log: &EpisodeLog, opts: &ReplayOptions) -> Result<Vec<u8>> {
    crate::episodes::check(log)?;
    opts.check()?;
    let idx = frame_indices(log.frames.len(), opts.stride);
    let height = opts.style.width + crate::scene::HEADER + crate::scene::FOOTER;
    check_animation(
        idx.len(),
        log.frames.len(),
        opts.stride,
        (opts.style.width, height),
        log.humans.len(),
    )?;
    let scene = Scene::new(log, opts.style.clone())?;
    let first = scene.draw(0);
    let mut gif = GifWriter::new(Vec::new(), first.width(), first.height(), "GIF")?;
    let delay = (100.0 * log.time_step * opts.stride as f64 / opts.speed)
        .round()
        .clamp(2.0, 65535.0) as u16;
    for (n, &k) in idx.iter().enumerate() {
        let canvas = if k == 0 { first.clone() } else { scene.draw(k) };
        let hold = if n + 1 == idx.len() {
            (opts.hold_seconds.max(0.0) * 100.0) as u16
        } else {
            0
        };
        gif.frame(&canvas.pixmap, delay.saturating_add(hold))?;
    }
    gif.finish()
}

fn mp4(log: &EpisodeLog, out: &Path, opts: &ReplayOptions) -> Result<()> {
    let label = out.display().to_string();
    let frames = frame_indices(log.frames.len(), opts.stride).len();
    let height = opts.style.width + crate::scene::HEADER + crate::scene::FOOTER;
    check_animation(
        frames,
        log.frames.len(),
        opts.stride,
        (opts.style.width, height),
        log.humans.len(),
    )?;
    let fps = opts.speed / (log.time_step * opts.stride as f64);
    let (flo, fhi) = MP4_FPS_RANGE;
    if !(fps.is_finite() && fps >= flo && fps <= fhi) {
        return Err(RenderError::Invalid(format!(
            "the MP4 would play at {} frames per second (--speed / (time_step {} s × --stride {})), \
             outside [{flo}, {fhi}]: change --stride or --speed",
            num(fps),
            log.time_step,
            opts.stride
        )));
    }
    let scene = Scene::new(log, opts.style.clone())?;
    let first = scene.draw(0);
    // yuv420p needs even sizes.
    let (w, h) = (first.width() & !1, first.height() & !1);
    if let Some(dir) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(RenderError::write(dir))?;
    }
    let tmp = socnav_records::temp_path(out);
    let spawned = Command::new("ffmpeg")
        .args([
            "-hide_banner",
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgba",
        ])
        .args([
            "-s",
            &format!("{w}x{h}"),
            "-r",
            &format!("{fps:.6}"),
            "-i",
            "-",
        ])
        .args(["-pix_fmt", "yuv420p", "-c:v", "libx264", "-f", "mp4"])
        .arg(&tmp)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn();
    let mut child = match spawned {
        Ok(c) => c,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(RenderError::NoFfmpeg),
        Err(e) => {
            return Err(RenderError::Ffmpeg {
                path: label,
                message: e.to_string(),
            });
        }
    };
    let mut stdin = child.stdin.take().expect("piped stdin");
    let mut feed = || -> std::io::Result<()> {
        for k in frame_indices(scene.frames(), opts.stride) {
            let c = scene.draw(k);
            let data = c.pixmap.data();
            let stride = 4 * c.width() as usize;
            for row in 0..h as usize {
                stdin.write_all(&data[row * stride..row * stride + 4 * w as usize])?;
            }
        }
        Ok(())
    };
    let fed = feed();
    drop(stdin);
    let output = child.wait_with_output().map_err(RenderError::write(out))?;
    if !output.status.success() || fed.is_err() {
        let _ = std::fs::remove_file(&tmp);
        let err = String::from_utf8_lossy(&output.stderr);
        let tail: Vec<&str> = err.lines().rev().take(5).collect();
        return Err(RenderError::Ffmpeg {
            path: label,
            message: format!(
                "{} {}",
                output.status,
                tail.into_iter().rev().collect::<Vec<_>>().join(" | ")
            ),
        });
    }
    std::fs::rename(&tmp, out).map_err(RenderError::write(out))
}

/// Writes `bytes` to `path` atomically (temporary file in the same folder, then rename),
/// creating missing parent folders.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(RenderError::write(dir))?;
    }
    socnav_records::write_atomic(path, |w| w.write_all(bytes)).map_err(RenderError::write(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_follows_the_extension_case_insensitively() {
        assert_eq!(Format::of(Path::new("a/b.GIF")).unwrap(), Format::Gif);
        assert_eq!(Format::of(Path::new("x.mp4")).unwrap(), Format::Mp4);
        assert_eq!(Format::of(Path::new("x.svg")).unwrap(), Format::Svg);
        let e = Format::of(Path::new("x.avi")).unwrap_err().to_string();
        assert!(e.contains("x.avi") && e.contains(".gif"), "{e}");
    }

    #[test]
    fn long_animations_are_refused_with_the_stride_that_fits() {
        assert!(check_animation(101, 101, 1, (480, 544), 5).is_ok());
        let e = check_animation(1_000_001, 1_000_001, 1, (480, 544), 0)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--stride") && e.contains("1000001 frames"),
            "{e}"
        );
        let need: usize = e
            .split("--stride ")
            .nth(1)
            .and_then(|s| s.split(' ').next())
            .and_then(|s| s.parse().ok())
            .unwrap();
        let n = frame_indices(1_000_001, need).len();
        assert!(
            check_animation(n, 1_000_001, need, (480, 544), 0).is_ok(),
            "{need}"
        );
        let e = check_animation(2000, 2000, 1, (480, 544), 1000)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("1000 humans") && e.contains("--stride 3 or more"),
            "{e}"
        );
    }

    #[test]
    fn the_stride_that_fits_is_the_given_one_for_short_episodes() {
        let mut log = socnav_sim::EpisodeLog {
            case: socnav_sim::CaseId {
                phase: socnav_sim::Phase::Test,
                case: 0,
                seed: 0,
                scenario: socnav_sim::ScenarioKind::CircleCrossing,
            },
            policy: "p".into(),
            time_step: 0.25,
            discomfort_dist: 0.2,
            robot: socnav_sim::AgentSpec {
                radius: 0.3,
                v_pref: 1.0,
                start: [0.0, 0.0],
                goal: [0.0, 1.0],
            },
            humans: Vec::new(),
            obstacles: Vec::new(),
            frames: vec![
                socnav_sim::Frame {
                    t: 0.0,
                    robot: [0.0; 5],
                    humans: Vec::new(),
                };
                101
            ],
            steps: Vec::new(),
            outcome: socnav_sim::Outcome::Timeout,
            time: 25.0,
            human_goal_times: Vec::new(),
        };
        let opts = ReplayOptions::default();
        assert_eq!(stride_that_fits(&log, &opts), 1);
        log.frames.resize(100_001, log.frames[0].clone());
        let s = stride_that_fits(&log, &opts);
        assert!(s > 1 && s < 100_000, "{s}");
        let n = frame_indices(log.frames.len(), s).len();
        assert!(check_animation(n, log.frames.len(), s, (480, 544), 0).is_ok());
    }

    #[test]
    fn options_outside_their_ranges_name_the_flag() {
        let bad = |f: &dyn Fn(&mut ReplayOptions)| {
            let mut o = ReplayOptions::default();
            f(&mut o);
            o.check().unwrap_err().to_string()
        };
        assert!(bad(&|o| o.speed = 0.0).contains("--speed"));
        assert!(bad(&|o| o.speed = f64::NAN).contains("--speed"));
        assert!(bad(&|o| o.stride = 0).contains("--stride"));
        assert!(bad(&|o| o.style.width = 100_000).contains("--width must be 64..=4096"));
        assert!(bad(&|o| o.style.trail_seconds = -1.0).contains("--trail"));
        assert!(bad(&|o| o.style.trail_seconds = f64::INFINITY).contains("--trail"));
        assert!(ReplayOptions::default().check().is_ok());
    }

    #[test]
    fn frame_indices_keep_the_last_frame() {
        assert_eq!(frame_indices(5, 1), vec![0, 1, 2, 3, 4]);
        assert_eq!(frame_indices(6, 2), vec![0, 2, 4, 5]);
        assert_eq!(frame_indices(1, 3), vec![0]);
    }
}
