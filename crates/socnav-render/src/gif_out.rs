//! Animated GIF output with a fixed 256-colour palette: the theme's flat colours and
//! attention shades exactly, a 6×6×6 colour cube and a grey ramp for anti-aliased edges. A 32 768-entry lookup
//! table (5 bits per channel) maps pixels to palette indices, so quantising a frame is one
//! table read per pixel and the output is deterministic.
//!
//! Frames after the first store only the bounding box of changed pixels, with unchanged
//! pixels inside it set to the transparent index, which shrinks replays several-fold.

use crate::canvas::theme;
use crate::error::{RenderError, Result};
use std::io::Write;
use std::sync::OnceLock;
use tiny_skia::Pixmap;

/// Palette index meaning "unchanged from the previous frame".
const TRANSPARENT: u8 = 0;

/// The fixed palette: `[r, g, b]` for 256 entries (entry 0 is the transparent marker).
pub fn palette() -> &'static [[u8; 3]; 256] {
    static P: OnceLock<[[u8; 3]; 256]> = OnceLock::new();
    P.get_or_init(|| {
        let mut p = [[0u8; 3]; 256];
        let mut n = 1;
        for c in flat_colours() {
            let rgb = [c.0, c.1, c.2];
            if !p[1..n].contains(&rgb) {
                p[n] = rgb;
                n += 1;
            }
        }
        for r in 0..6u8 {
            for g in 0..6u8 {
                for b in 0..6u8 {
                    p[n] = [r * 51, g * 51, b * 51];
                    n += 1;
                }
            }
        }
        let greys = 256 - n;
        for i in 0..greys {
            let v = ((i + 1) * 255 / (greys + 1)) as u8;
            p[n] = [v, v, v];
            n += 1;
        }
        p
    })
}

fn lut() -> &'static [u8] {
    static L: OnceLock<Vec<u8>> = OnceLock::new();
    L.get_or_init(|| {
        let pal = palette();
        let mut lut: Vec<u8> = (0..32768u32)
            .map(|k| {
                let c = [(k >> 10) & 31, (k >> 5) & 31, k & 31].map(|v| (v * 8 + 4) as i32);
                let mut best = (i32::MAX, 1u8);
                for (i, p) in pal.iter().enumerate().skip(1) {
                    let d: i32 = (0..3).map(|j| (c[j] - p[j] as i32).pow(2)).sum();
                    if d < best.0 {
                        best = (d, i as u8);
                    }
                }
                best.1
            })
            .collect();
        // Flat theme colours map to themselves exactly, whatever their bin's centre.
        for c in flat_colours() {
            let i = pal[1..]
                .iter()
                .position(|p| *p == [c.0, c.1, c.2])
                .expect("theme in palette");
            lut[bin(c.0, c.1, c.2)] = (i + 1) as u8;
        }
        lut
    })
}

/// The colours drawn flat (fills, lines), kept exact in the palette.
fn flat_colours() -> Vec<crate::canvas::Rgba> {
    let mut v: Vec<_> = theme::ALL
        .iter()
        .chain(theme::SERIES.iter())
        .copied()
        .collect();
    v.extend((0..theme::ATTENTION_LEVELS).map(theme::attention_level));
    v
}

fn bin(r: u8, g: u8, b: u8) -> usize {
    ((r as usize >> 3) << 10) | ((g as usize >> 3) << 5) | (b as usize >> 3)
}

/// Palette indices of an opaque pixmap (premultiplied equals straight when opaque).
pub fn quantise(pm: &Pixmap) -> Vec<u8> {
    let lut = lut();
    pm.data()
        .chunks_exact(4)
        .map(|p| lut[bin(p[0], p[1], p[2])])
        .collect()
}

/// Streams frames of one size into a looping GIF.
pub struct GifWriter<W: Write> {
    enc: gif::Encoder<W>,
    width: u16,
    height: u16,
    prev: Option<Vec<u8>>,
    label: String,
}

impl<W: Write> GifWriter<W> {
    /// Starts a GIF of `width` × `height` (at most 65 535 each); `label` names the output in
    /// errors.
    pub fn new(out: W, width: u32, height: u32, label: &str) -> Result<Self> {
        let err = |m: String| RenderError::Gif {
            path: label.to_string(),
            message: m,
        };
        let (w, h) = (
            u16::try_from(width).map_err(|_| err(format!("width {width} exceeds 65535")))?,
            u16::try_from(height).map_err(|_| err(format!("height {height} exceeds 65535")))?,
        );
        let flat: Vec<u8> = palette().iter().flatten().copied().collect();
        let mut enc = gif::Encoder::new(out, w, h, &flat).map_err(|e| err(e.to_string()))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| err(e.to_string()))?;
        Ok(GifWriter {
            enc,
            width: w,
            height: h,
            prev: None,
            label: label.to_string(),
        })
    }

    /// Adds a frame shown for `delay_cs` hundredths of a second.
    pub fn frame(&mut self, pm: &Pixmap, delay_cs: u16) -> Result<()> {
        if pm.width() != self.width as u32 || pm.height() != self.height as u32 {
            return Err(RenderError::Invalid(format!(
                "GIF frame is {}x{}, the animation {}x{}",
                pm.width(),
                pm.height(),
                self.width,
                self.height
            )));
        }
        let idx = quantise(pm);
        let w = self.width as usize;
        let frame = match &self.prev {
            None => gif::Frame {
                width: self.width,
                height: self.height,
                buffer: std::borrow::Cow::Borrowed(&idx),
                delay: delay_cs,
                dispose: gif::DisposalMethod::Keep,
                ..gif::Frame::default()
            },
            Some(prev) => {
                let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
                for (i, (a, b)) in idx.iter().zip(prev).enumerate() {
                    if a != b {
                        let (x, y) = (i % w, i / w);
                        x0 = x0.min(x);
                        x1 = x1.max(x);
                        y0 = y0.min(y);
                        y1 = y1.max(y);
                    }
                }
                if x0 == usize::MAX {
                    (x0, y0, x1, y1) = (0, 0, 0, 0);
                }
                let mut buf = Vec::with_capacity((x1 - x0 + 1) * (y1 - y0 + 1));
                for y in y0..=y1 {
                    let row = y * w;
                    for x in x0..=x1 {
                        let (a, b) = (idx[row + x], prev[row + x]);
                        buf.push(if a == b { TRANSPARENT } else { a });
                    }
                }
                gif::Frame {
                    left: x0 as u16,
                    top: y0 as u16,
                    width: (x1 - x0 + 1) as u16,
                    height: (y1 - y0 + 1) as u16,
                    buffer: std::borrow::Cow::Owned(buf),
                    delay: delay_cs,
                    dispose: gif::DisposalMethod::Keep,
                    transparent: Some(TRANSPARENT),
                    ..gif::Frame::default()
                }
            }
        };
        self.enc.write_frame(&frame).map_err(|e| RenderError::Gif {
            path: self.label.clone(),
            message: e.to_string(),
        })?;
        self.prev = Some(idx);
        Ok(())
    }

    /// Finishes the file and returns the writer.
    pub fn finish(self) -> Result<W> {
        let label = self.label;
        self.enc.into_inner().map_err(|e| RenderError::Gif {
            path: label,
            message: e.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn theme_colours_quantise_to_themselves() {
        let pal = palette();
        for c in flat_colours() {
            let mut pm = Pixmap::new(1, 1).unwrap();
            pm.fill(c.color());
            let i = quantise(&pm)[0] as usize;
            assert_eq!(pal[i], [c.0, c.1, c.2], "{c:?}");
        }
    }

    #[test]
    fn distinct_theme_colours_fall_in_distinct_lookup_bins() {
        let all = flat_colours();
        for a in &all {
            for b in &all {
                if a != b {
                    assert_ne!(bin(a.0, a.1, a.2), bin(b.0, b.1, b.2), "{a:?} {b:?}");
                }
            }
        }
    }

    #[test]
    fn transparent_index_is_never_produced_by_quantising() {
        assert!(lut().iter().all(|&i| i != TRANSPARENT));
    }

    #[test]
    fn wrong_frame_size_is_an_error_not_a_panic() {
        let mut g = GifWriter::new(Vec::new(), 4, 4, "t.gif").unwrap();
        let pm = Pixmap::new(5, 4).unwrap();
        assert!(matches!(g.frame(&pm, 10), Err(RenderError::Invalid(_))));
    }
}
