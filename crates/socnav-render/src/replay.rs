//! Writing a whole episode: animated GIF, MP4 (through `ffmpeg` when it is on PATH), a
//! PNG still of one frame, or the SVG trajectory plot; the format follows the output's
//! extension. Every file is written atomically (temporary file, then rename).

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

/// How a replay is timed and drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayOptions {
    /// Frame appearance.
    pub style: FrameStyle,
    /// Playback speed relative to simulated time (2.0: twice as fast).
    pub speed: f64,
    /// Draw every `stride`-th step (1: all); the last frame is always drawn.
    pub stride: usize,
    /// Seconds the last frame stays before the GIF loops.
    pub hold_seconds: f64,
    /// Frame for PNG output (`None`: the last).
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

impl ReplayOptions {
    fn check(&self) -> Result<()> {
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return Err(RenderError::Invalid(format!(
                "speed must be > 0, got {}",
                self.speed
            )));
        }
        if self.stride == 0 {
            return Err(RenderError::Invalid("stride must be at least 1".into()));
        }
        if !(64..=4096).contains(&self.style.width) {
            return Err(RenderError::Invalid(format!(
                "width must be 64..=4096 pixels, got {}",
                self.style.width
            )));
        }
        Ok(())
    }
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
                    "frame {k} does not exist: the episode has frames 0..={}",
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
    let scene = Scene::new(log, opts.style.clone())?;
    let idx = frame_indices(scene.frames(), opts.stride);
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
    let scene = Scene::new(log, opts.style.clone())?;
    let first = scene.draw(0);
    // yuv420p needs even sizes.
    let (w, h) = (first.width() & !1, first.height() & !1);
    let fps = opts.speed / (log.time_step * opts.stride as f64);
    if let Some(dir) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(RenderError::write(dir))?;
    }
    let tmp = socnav_eval::report::temp_path(out);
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
    socnav_eval::report::write_atomic(path, |w| w.write_all(bytes))
        .map_err(RenderError::write(path))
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
    fn frame_indices_keep_the_last_frame() {
        assert_eq!(frame_indices(5, 1), vec![0, 1, 2, 3, 4]);
        assert_eq!(frame_indices(6, 2), vec![0, 2, 4, 5]);
        assert_eq!(frame_indices(1, 3), vec![0]);
    }
}
