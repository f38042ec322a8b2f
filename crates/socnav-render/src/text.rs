//! Text drawing with the embedded font (a Latin subset of DejaVu Sans, licence in
//! `fonts/LICENSE-DejaVu.txt`), so nothing depends on system fonts or a window system.
//!
//! Glyphs are rasterised by `ab_glyph` and blended straight into the pixmap's
//! premultiplied RGBA bytes.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use std::sync::OnceLock;
use tiny_skia::{Color, Pixmap};

/// The embedded font file (ASCII plus a few symbols: ° ± × · – — − … ε γ →).
pub const FONT_BYTES: &[u8] = include_bytes!("../fonts/DejaVuSans-subset.ttf");

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).expect("embedded font is valid"))
}

/// Horizontal anchor of a text position.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// `x` is the left edge.
    Left,
    /// `x` is the centre.
    Center,
    /// `x` is the right edge.
    Right,
}

/// Width of `text` at `size` pixels, in pixels.
pub fn text_width(text: &str, size: f32) -> f32 {
    let f = font().as_scaled(PxScale::from(size));
    let mut w = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            w += f.kern(p, id);
        }
        w += f.h_advance(id);
        prev = Some(id);
    }
    w
}

/// Draws `text` with its vertical centre at `y` (cap-height centred), anchored at `x`.
pub fn draw_text(
    pm: &mut Pixmap,
    text: &str,
    x: f32,
    y: f32,
    size: f32,
    color: Color,
    align: Align,
) {
    let (w, h) = (pm.width() as i32, pm.height() as i32);
    // Nothing of text placed off the canvas (or at a non-finite spot) is visible.
    if !(x.is_finite() && y.is_finite() && size.is_finite() && size > 0.0)
        || y < -2.0 * size
        || y > h as f32 + 2.0 * size
    {
        return;
    }
    let f = font().as_scaled(PxScale::from(size));
    let width = text_width(text, size);
    let mut pen = match align {
        Align::Left => x,
        Align::Center => x - width / 2.0,
        Align::Right => x - width,
    };
    // Digits and capitals span roughly 0.73 em above the baseline in DejaVu Sans.
    let baseline = y + 0.36 * size;
    let c = color.premultiply().to_color_u8();
    let (cr, cg, cb, ca) = (
        c.red() as f32,
        c.green() as f32,
        c.blue() as f32,
        c.alpha() as f32,
    );
    let data = pm.data_mut();
    let mut prev = None;
    for ch in text.chars() {
        // Glyphs past the right edge are invisible: stop (long labels cost the canvas).
        if pen > w as f32 + size {
            break;
        }
        let id = f.glyph_id(ch);
        if let Some(p) = prev {
            pen += f.kern(p, id);
        }
        prev = Some(id);
        let glyph = id.with_scale_and_position(PxScale::from(size), point(pen, baseline));
        pen += f.h_advance(id);
        let Some(outline) = font().outline_glyph(glyph) else {
            continue;
        };
        let b = outline.px_bounds();
        outline.draw(|gx, gy, cov| {
            let px = b.min.x as i32 + gx as i32;
            let py = b.min.y as i32 + gy as i32;
            if px < 0 || py < 0 || px >= w || py >= h || cov <= 0.0 {
                return;
            }
            let i = 4 * (py as usize * w as usize + px as usize);
            let k = cov.min(1.0);
            let inv = 1.0 - k * ca / 255.0;
            let px = &mut data[i..i + 4];
            px[0] = (cr * k + px[0] as f32 * inv).round().min(255.0) as u8;
            px[1] = (cg * k + px[1] as f32 * inv).round().min(255.0) as u8;
            px[2] = (cb * k + px[2] as f32 * inv).round().min(255.0) as u8;
            px[3] = (ca * k + px[3] as f32 * inv).round().min(255.0) as u8;
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_font_has_digits_letters_and_symbols() {
        for c in "0123456789 azAZ±°→γε".chars().filter(|c| *c != ' ') {
            assert_ne!(font().glyph_id(c).0, 0, "glyph for {c:?} missing");
        }
    }

    #[test]
    fn wider_text_measures_wider_and_scales_with_size() {
        assert!(text_width("success rate", 12.0) > text_width("success", 12.0));
        let (a, b) = (text_width("abc", 10.0), text_width("abc", 20.0));
        assert!((b / a - 2.0).abs() < 0.05);
    }

    #[test]
    fn drawn_text_darkens_pixels_only_near_its_position() {
        let mut pm = Pixmap::new(120, 40).unwrap();
        pm.fill(Color::WHITE);
        draw_text(
            &mut pm,
            "HELLO",
            10.0,
            20.0,
            16.0,
            Color::BLACK,
            Align::Left,
        );
        let dark = |x: u32, y: u32| pm.pixel(x, y).unwrap().red() < 128;
        let inked = (8..60).flat_map(|x| (10..30).map(move |y| (x, y)));
        assert!(inked.filter(|&(x, y)| dark(x, y)).count() > 30);
        assert!((0..120).all(|x| !dark(x, 2) && !dark(x, 38)));
        assert!((70..120).all(|x| (0..40).all(|y| !dark(x, y))));
    }
}
