//! The workspace's files the fuzzer reads by path (its root, the ROS example map), shared by
//! the seed corpus and the targets without either importing the other.

use std::path::{Path, PathBuf};

/// `maps/ros/lab.yaml`, also written beside fuzzed maps so `static_map` can name it.
pub const LAB_YAML: &str = "image: lab.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

/// The workspace root: `SOCNAV_FUZZ_ROOT` if set, else the folder two levels above this
/// crate's manifest (where it was built).
pub fn workspace_root() -> PathBuf {
    std::env::var_os("SOCNAV_FUZZ_ROOT")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
}

/// `maps/ros/lab.pgm`, or a small hand-made P5 map (a walled 8 x 6 room) without it.
pub fn lab_pgm() -> Vec<u8> {
    std::fs::read(workspace_root().join("maps/ros/lab.pgm")).unwrap_or_else(|_| {
        let (w, h) = (8usize, 6usize);
        let mut out = format!("P5\n{w} {h}\n255\n").into_bytes();
        for y in 0..h {
            for x in 0..w {
                let wall = x == 0 || y == 0 || x == w - 1 || y == h - 1;
                out.push(if wall { 0 } else { 254 });
            }
        }
        out
    })
}
