//! ROS map_server maps: a YAML file (`image`, `resolution`, `origin`, `negate`,
//! `occupied_thresh`, `free_thresh`, optional `mode`) and its PGM occupancy image (binary
//! `P5` or ASCII `P2`, 8-bit). Occupied cells become axis-aligned rectangles (runs of a row
//! merged, equal runs of consecutive rows merged), so a map from `map_saver` turns into a
//! few dozen polygons.
//!
//! Occupancy follows map_server's trinary mode: `p = (255 - value) / 255` (or
//! `value / 255` with `negate: 1`), occupied when `p > occupied_thresh`. Unknown cells are
//! treated as free. Image row 0 is the top of the map (largest y).

use crate::aabb::Aabb;
use crate::error::GoalError;
use socnav_sim::Vec2;
use std::path::Path;

/// An 8-bit grey image.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pgm {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Largest grey value (1..=255).
    pub maxval: u16,
    /// Row-major values, row 0 at the top.
    pub pixels: Vec<u8>,
}

/// Most pixels of a PGM image (50 million: 100 MB with the occupancy flags); a larger
/// image is refused before its pixels are read.
pub const MAX_PGM_PIXELS: usize = 50_000_000;

fn pgm_err(path: &str, problem: impl Into<String>) -> GoalError {
    GoalError::Pgm {
        path: path.to_string(),
        problem: problem.into(),
    }
}

impl Pgm {
    /// Parses a P5 (binary) or P2 (ASCII) PGM; `path` is for errors.
    pub fn parse(bytes: &[u8], path: &str) -> Result<Self, GoalError> {
        let mut pos = 0usize;
        let token = |pos: &mut usize| -> Option<String> {
            loop {
                while *pos < bytes.len() && bytes[*pos].is_ascii_whitespace() {
                    *pos += 1;
                }
                if *pos < bytes.len() && bytes[*pos] == b'#' {
                    while *pos < bytes.len() && bytes[*pos] != b'\n' {
                        *pos += 1;
                    }
                    continue;
                }
                break;
            }
            let start = *pos;
            while *pos < bytes.len() && !bytes[*pos].is_ascii_whitespace() {
                *pos += 1;
            }
            (start < *pos).then(|| String::from_utf8_lossy(&bytes[start..*pos]).into_owned())
        };
        let magic = token(&mut pos).ok_or_else(|| pgm_err(path, "empty file"))?;
        if magic != "P5" && magic != "P2" {
            return Err(pgm_err(
                path,
                format!("magic number `{magic}`: allowed P5 (binary) or P2 (ASCII)"),
            ));
        }
        let number = |name: &str, pos: &mut usize| -> Result<usize, GoalError> {
            let t =
                token(pos).ok_or_else(|| pgm_err(path, format!("header ends before `{name}`")))?;
            t.parse::<usize>().map_err(|_| {
                pgm_err(
                    path,
                    format!("`{name}` = `{t}`: allowed a positive integer"),
                )
            })
        };
        let width = number("width", &mut pos)?;
        let height = number("height", &mut pos)?;
        let maxval = number("maxval", &mut pos)?;
        if width == 0 || height == 0 || width > 20_000 || height > 20_000 {
            return Err(pgm_err(
                path,
                format!("size {width} x {height}: allowed 1..=20000 on each side"),
            ));
        }
        if !(1..=255).contains(&maxval) {
            return Err(pgm_err(
                path,
                format!("maxval {maxval}: allowed 1..=255 (8-bit images)"),
            ));
        }
        let n = width * height;
        if n > MAX_PGM_PIXELS {
            return Err(pgm_err(
                path,
                format!("size {width} x {height} = {n} pixels: allowed at most {MAX_PGM_PIXELS}"),
            ));
        }
        let pixels = if magic == "P5" {
            let data = &bytes[(pos + 1).min(bytes.len())..];
            if data.len() < n {
                return Err(pgm_err(
                    path,
                    format!(
                        "{} pixel bytes, the header promises {width} x {height} = {n}",
                        data.len()
                    ),
                ));
            }
            data[..n].to_vec()
        } else {
            // Each value takes two bytes at least: never reserve more than the file holds.
            let mut px = Vec::with_capacity(n.min(bytes.len() / 2 + 1));
            for k in 0..n {
                let t = token(&mut pos).ok_or_else(|| {
                    pgm_err(path, format!("{k} pixel values, the header promises {n}"))
                })?;
                let v: usize = t.parse().map_err(|_| {
                    pgm_err(path, format!("pixel {k} = `{t}`: allowed 0..={maxval}"))
                })?;
                if v > maxval {
                    return Err(pgm_err(
                        path,
                        format!("pixel {k} = {v}: allowed 0..={maxval}"),
                    ));
                }
                px.push(v as u8);
            }
            px
        };
        if let Some(k) = pixels.iter().position(|&v| v as usize > maxval) {
            return Err(pgm_err(
                path,
                format!("pixel {k} = {}: allowed 0..={maxval}", pixels[k]),
            ));
        }
        Ok(Self {
            width,
            height,
            maxval: maxval as u16,
            pixels,
        })
    }

    /// Binary P5 bytes.
    pub fn to_p5(&self) -> Vec<u8> {
        let mut out = format!(
            "P5\n# socnav\n{} {}\n{}\n",
            self.width, self.height, self.maxval
        )
        .into_bytes();
        out.extend_from_slice(&self.pixels);
        out
    }
}

/// A loaded ROS map.
#[derive(Clone, Debug, PartialEq)]
pub struct RosMap {
    /// Metres per pixel.
    pub resolution: f64,
    /// World position of the lower-left pixel's corner.
    pub origin: Vec2,
    /// Occupied cells, row-major, row 0 at the top.
    pub occupied: Vec<bool>,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

fn yaml_err(path: &str, field: &str, value: &str, allowed: &str) -> GoalError {
    GoalError::field(path, field, format!("`{value}`"), allowed)
}

impl RosMap {
    /// Reads a map_server YAML file and the image it names.
    pub fn load(yaml_path: &Path) -> Result<Self, GoalError> {
        let p = yaml_path.display().to_string();
        let text = socnav_sim::read_regular_text(yaml_path, 1 << 20)
            .map_err(|e| GoalError::io(yaml_path, e))?;
        let mut kv = std::collections::BTreeMap::new();
        for line in text.lines() {
            let line = line.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            if let Some((k, v)) = line.split_once(':') {
                kv.insert(
                    k.trim().to_string(),
                    v.trim().trim_matches('"').trim_matches('\'').to_string(),
                );
            }
        }
        let get = |k: &str| kv.get(k).map(String::as_str);
        let image =
            get("image").ok_or_else(|| yaml_err(&p, "image", "missing", "the PGM file name"))?;
        let num = |k: &str, default: Option<f64>| -> Result<f64, GoalError> {
            match get(k) {
                Some(v) => v.parse::<f64>().map_err(|_| yaml_err(&p, k, v, "a number")),
                None => default.ok_or_else(|| yaml_err(&p, k, "missing", "a number")),
            }
        };
        let resolution = num("resolution", None)?;
        if !(resolution.is_finite() && resolution > 0.0 && resolution <= 10.0) {
            return Err(yaml_err(
                &p,
                "resolution",
                &resolution.to_string(),
                "(0, 10] metres per pixel",
            ));
        }
        let origin_text =
            get("origin").ok_or_else(|| yaml_err(&p, "origin", "missing", "[x, y, yaw]"))?;
        let parts: Vec<f64> = origin_text
            .trim_matches(|c| c == '[' || c == ']')
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| yaml_err(&p, "origin", origin_text, "[x, y, yaw] numbers"))?;
        if parts.len() != 3
            || parts.iter().any(|v| !v.is_finite())
            || parts[..2]
                .iter()
                .any(|v| v.abs() > crate::aabb::MAX_COORDINATE)
        {
            return Err(yaml_err(
                &p,
                "origin",
                origin_text,
                "[x, y, yaw] finite numbers, x and y within +-1e6 m",
            ));
        }
        if parts[2].abs() > 1e-9 {
            return Err(yaml_err(
                &p,
                "origin",
                origin_text,
                "yaw 0 (rotated maps are not supported)",
            ));
        }
        let negate = num("negate", Some(0.0))?;
        if negate != 0.0 && negate != 1.0 {
            return Err(yaml_err(&p, "negate", &negate.to_string(), "0 or 1"));
        }
        let occupied_thresh = num("occupied_thresh", Some(0.65))?;
        if !(0.0..=1.0).contains(&occupied_thresh) {
            return Err(yaml_err(
                &p,
                "occupied_thresh",
                &occupied_thresh.to_string(),
                "[0, 1]",
            ));
        }
        if get("free_thresh").is_some() {
            let free_thresh = num("free_thresh", None)?;
            if !(0.0..=1.0).contains(&free_thresh) {
                return Err(yaml_err(
                    &p,
                    "free_thresh",
                    &free_thresh.to_string(),
                    "[0, 1]",
                ));
            }
        }
        if let Some(mode) = get("mode")
            && mode != "trinary"
            && mode != "scale"
        {
            return Err(yaml_err(
                &p,
                "mode",
                mode,
                "trinary or scale (raw is not supported)",
            ));
        }
        let image_path = yaml_path.parent().unwrap_or(Path::new(".")).join(image);
        // MAX_PGM_PIXELS binary pixels, or up to four bytes each as ASCII, plus a header.
        let bytes = socnav_sim::read_regular(&image_path, 4 * MAX_PGM_PIXELS as u64 + 4096)
            .map_err(|e| GoalError::io(&image_path, e))?;
        let pgm = Pgm::parse(&bytes, &image_path.display().to_string())?;
        Ok(Self::from_pgm(
            &pgm,
            resolution,
            Vec2::new(parts[0], parts[1]),
            negate == 1.0,
            occupied_thresh,
        ))
    }

    /// Occupancy from an image with map_server's rule.
    pub fn from_pgm(
        pgm: &Pgm,
        resolution: f64,
        origin: Vec2,
        negate: bool,
        occupied_thresh: f64,
    ) -> Self {
        let max = pgm.maxval as f64;
        let occupied = pgm
            .pixels
            .iter()
            .map(|&v| {
                let v = v as f64;
                let p = if negate { v / max } else { (max - v) / max };
                p > occupied_thresh
            })
            .collect();
        Self {
            resolution,
            origin,
            occupied,
            width: pgm.width,
            height: pgm.height,
        }
    }

    /// The image as map_saver writes it: 0 occupied, 254 free.
    pub fn to_pgm(&self) -> Pgm {
        Pgm {
            width: self.width,
            height: self.height,
            maxval: 255,
            pixels: self
                .occupied
                .iter()
                .map(|&o| if o { 0 } else { 254 })
                .collect(),
        }
    }

    /// The YAML text map_saver would write for `image`.
    pub fn to_yaml(&self, image: &str) -> String {
        format!(
            "image: {image}\nresolution: {}\norigin: [{}, {}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
            self.resolution, self.origin.x, self.origin.y
        )
    }

    /// The world box the image covers.
    pub fn extent(&self) -> Aabb {
        Aabb {
            min: self.origin,
            max: self.origin + Vec2::new(self.width as f64, self.height as f64) * self.resolution,
        }
    }

    /// Occupied cells as counter-clockwise rectangles.
    pub fn obstacle_polygons(&self) -> Vec<Vec<Vec2>> {
        self.obstacle_polygons_at_most(usize::MAX)
            .unwrap_or_default()
    }

    /// [`RosMap::obstacle_polygons`], or `None` (before building them) when there would be
    /// more than `max` (a speckled image that would make millions of polygons).
    pub fn obstacle_polygons_at_most(&self, max: usize) -> Option<Vec<Vec<Vec2>>> {
        let rects = self.rectangles(max)?;
        let res = self.resolution;
        Some(
            rects
                .into_iter()
                .map(|(c0, c1, r0, r1)| {
                    let lo = self.origin + Vec2::new(c0 as f64, r0 as f64) * res;
                    let hi = self.origin + Vec2::new(c1 as f64, (r1 + 1) as f64) * res;
                    vec![lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y)]
                })
                .collect(),
        )
    }

    /// Merged rectangles `(first col, end col, first row, last row)` (rows from the
    /// bottom), or `None` past `max` of them. Runs of a row are matched against the runs
    /// of the row below in one ordered pass.
    fn rectangles(&self, max: usize) -> Option<Vec<(usize, usize, usize, usize)>> {
        // Open rectangles, ordered by first column: (c0, c1, first row, last row).
        let mut open: Vec<(usize, usize, usize, usize)> = Vec::new();
        let mut done = Vec::new();
        for row_from_bottom in 0..self.height {
            let r = self.height - 1 - row_from_bottom;
            let row = &self.occupied[r * self.width..(r + 1) * self.width];
            let mut next_open = Vec::new();
            let mut j = 0;
            let mut c = 0;
            while c < self.width {
                if !row[c] {
                    c += 1;
                    continue;
                }
                let s = c;
                while c < self.width && row[c] {
                    c += 1;
                }
                while j < open.len() && open[j].0 < s {
                    done.push(open[j]);
                    j += 1;
                }
                if j < open.len() && open[j].0 == s && open[j].1 == c {
                    let mut o = open[j];
                    o.3 = row_from_bottom;
                    next_open.push(o);
                    j += 1;
                } else {
                    next_open.push((s, c, row_from_bottom, row_from_bottom));
                }
                if done.len() + next_open.len() > max {
                    return None;
                }
            }
            done.extend_from_slice(&open[j..]);
            open = next_open;
            if done.len() + open.len() > max {
                return None;
            }
        }
        done.append(&mut open);
        done.sort_by_key(|o| (o.2, o.0));
        Some(done)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_pgm_parses_with_comments() {
        let pgm = Pgm::parse(
            b"P2\n# a comment\n3 2\n255\n0 254 254\n254 254 0\n",
            "t.pgm",
        )
        .unwrap();
        assert_eq!((pgm.width, pgm.height), (3, 2));
        assert_eq!(pgm.pixels, vec![0, 254, 254, 254, 254, 0]);
    }

    #[test]
    fn truncated_binary_pgm_is_rejected_with_pixel_count() {
        let err = Pgm::parse(b"P5\n4 4\n255\n\x00\x00", "t.pgm")
            .unwrap_err()
            .to_string();
        assert!(err.contains("2 pixel bytes") && err.contains("16"), "{err}");
    }

    #[test]
    fn wrong_magic_is_rejected() {
        let err = Pgm::parse(b"P6\n1 1\n255\n\x00", "t.pgm")
            .unwrap_err()
            .to_string();
        assert!(err.contains("magic number `P6`"), "{err}");
    }

    #[test]
    fn block_of_occupied_cells_becomes_one_rectangle() {
        // 4x3 image, a 2x2 block at the top-left.
        let pgm = Pgm {
            width: 4,
            height: 3,
            maxval: 255,
            pixels: vec![0, 0, 254, 254, 0, 0, 254, 254, 254, 254, 254, 254],
        };
        let m = RosMap::from_pgm(&pgm, 0.5, Vec2::new(-1.0, 0.0), false, 0.65);
        let polys = m.obstacle_polygons();
        assert_eq!(polys.len(), 1);
        assert_eq!(polys[0][0], Vec2::new(-1.0, 0.5));
        assert_eq!(polys[0][2], Vec2::new(0.0, 1.5));
    }
}
