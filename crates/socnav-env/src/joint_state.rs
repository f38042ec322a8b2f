//! CrowdNav's state transform, pure geometry shared by the environments and the learned
//! policies: the robot-centred 13-vector per human ([`rotate`]), the LM-SARL local maps
//! ([`local_maps`]) and the per-network row encoding ([`StateEncoding`]).
//!
//! Moved here from `socnav-learn/src/state.rs` (which re-exports it unchanged) so that an
//! environment can emit exactly the rows CADRL / LSTM-RL / SARL consume without depending
//! on learning code; the arithmetic is untouched, so the numbers are bit-identical.
//!
//! Per human, with `rot = atan2(gy - py, gx - px)`:
//! `[dg, v_pref, theta', r, vx', vy', px1', py1', vx1', vy1', r1, da, r + r1]`, velocities
//! rotated by `-rot`, the human's position relative to the robot rotated by `-rot`,
//! `theta' = theta - rot` for a unicycle robot and 0 for a holonomic one,
//! `da = |p - p1|`. The first 6 entries are the robot's own state.

use socnav_sim::{FullState, Kinematics, ObservableState};

/// Width of the robot-centred joint state per human.
pub const JOINT_DIM: usize = 13;
/// Width of the robot's own part (the first entries of every row).
pub const SELF_DIM: usize = 6;

/// LM-SARL local-map geometry (CrowdNav: 4 x 4 cells of 1 m, 3 channels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalMap {
    /// Cells per side.
    pub cell_num: usize,
    /// Cell side, metres.
    pub cell_size: f64,
    /// Channels: 1 (occupancy), 2 (mean vx, vy) or 3 (occupancy, mean vx, vy).
    pub channels: usize,
}

impl LocalMap {
    /// CrowdNav's LM-SARL map.
    pub const CROWDNAV: LocalMap = LocalMap {
        cell_num: 4,
        cell_size: 1.0,
        channels: 3,
    };

    /// Values per human.
    pub fn width(&self) -> usize {
        self.cell_num * self.cell_num * self.channels
    }
}

/// How states are encoded for one network.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateEncoding {
    /// Robot kinematics (decides theta').
    pub kinematics: Kinematics,
    /// Order humans by decreasing distance to the robot (LSTM-RL).
    pub sort_by_distance: bool,
    /// Append a local map per human (LM-SARL).
    pub local_map: Option<LocalMap>,
}

impl StateEncoding {
    /// Values per row.
    pub fn row_width(&self) -> usize {
        JOINT_DIM + self.local_map.map_or(0, |m| m.width())
    }

    /// Appends the rows of one joint state (one row per human, at least one human) to `out`.
    /// `maps` are the local maps of `humans` (from [`local_maps`]) when the encoding has them.
    pub fn push_rows(
        &self,
        robot: &FullState,
        humans: &[ObservableState],
        maps: Option<&[f32]>,
        out: &mut Vec<f32>,
    ) {
        let width = self.local_map.map_or(0, |m| m.width());
        let mut order: Vec<usize> = (0..humans.len()).collect();
        if self.sort_by_distance {
            let d = |i: usize| {
                let h = &humans[i];
                ((h.px - robot.px).powi(2) + (h.py - robot.py).powi(2)).sqrt()
            };
            // Stable sort, decreasing distance (the closest human is fed last).
            order.sort_by(|&a, &b| d(b).total_cmp(&d(a)));
        }
        for i in order {
            out.extend_from_slice(&rotate(robot, &humans[i], self.kinematics));
            if let Some(m) = maps {
                out.extend_from_slice(&m[i * width..(i + 1) * width]);
            }
        }
    }
}

/// The 13-d robot-centred joint state of the robot and one human.
pub fn rotate(r: &FullState, h: &ObservableState, kinematics: Kinematics) -> [f32; JOINT_DIM] {
    let (dx, dy) = (r.gx - r.px, r.gy - r.py);
    let rot = dy.atan2(dx);
    let (s, c) = rot.sin_cos();
    let dg = (dx * dx + dy * dy).sqrt();
    let vx = r.vx * c + r.vy * s;
    let vy = r.vy * c - r.vx * s;
    let theta = match kinematics {
        Kinematics::Unicycle => r.theta - rot,
        Kinematics::Holonomic => 0.0,
    };
    let vx1 = h.vx * c + h.vy * s;
    let vy1 = h.vy * c - h.vx * s;
    let px1 = (h.px - r.px) * c + (h.py - r.py) * s;
    let py1 = (h.py - r.py) * c - (h.px - r.px) * s;
    let da = ((r.px - h.px).powi(2) + (r.py - h.py).powi(2)).sqrt();
    [
        dg as f32,
        r.v_pref as f32,
        theta as f32,
        r.radius as f32,
        vx as f32,
        vy as f32,
        px1 as f32,
        py1 as f32,
        vx1 as f32,
        vy1 as f32,
        h.radius as f32,
        da as f32,
        (r.radius + h.radius) as f32,
    ]
}

/// The robot's own part of [`rotate`] (its first [`SELF_DIM`] entries), which does not
/// depend on the human: what an environment reports when there is no human to pair with.
pub fn rotate_self(r: &FullState, kinematics: Kinematics) -> [f32; SELF_DIM] {
    let phantom = ObservableState {
        px: r.px,
        py: r.py,
        vx: 0.0,
        vy: 0.0,
        radius: 0.0,
    };
    let row = rotate(r, &phantom, kinematics);
    std::array::from_fn(|i| row[i])
}

/// CrowdNav's local maps: for each human, the other humans in a grid centred on it and
/// aligned with its velocity; per cell (cell-major, channel-minor) occupancy and the mean
/// velocity of the occupants in the human's frame.
pub fn local_maps(humans: &[ObservableState], map: &LocalMap, out: &mut Vec<f32>) {
    let n = map.cell_num as f64;
    let cells = map.cell_num * map.cell_num;
    for (i, h) in humans.iter().enumerate() {
        let heading = h.vy.atan2(h.vx);
        let mut sums = vec![(0usize, 0.0f64, 0.0f64); cells];
        for (j, o) in humans.iter().enumerate() {
            if i == j {
                continue;
            }
            let (rx, ry) = (o.px - h.px, o.py - h.py);
            let rotation = ry.atan2(rx) - heading;
            let dist = (rx * rx + ry * ry).sqrt();
            let (x, y) = (rotation.cos() * dist, rotation.sin() * dist);
            let xi = (x / map.cell_size + n / 2.0).floor();
            let yi = (y / map.cell_size + n / 2.0).floor();
            if xi < 0.0 || xi >= n || yi < 0.0 || yi >= n {
                continue;
            }
            let cell = (n * yi + xi) as usize;
            let vrot = o.vy.atan2(o.vx) - heading;
            let speed = (o.vx * o.vx + o.vy * o.vy).sqrt();
            let e = &mut sums[cell];
            e.0 += 1;
            e.1 += vrot.cos() * speed;
            e.2 += vrot.sin() * speed;
        }
        for (count, sx, sy) in sums {
            let mean = |s: f64| {
                if count > 0 {
                    (s / count as f64) as f32
                } else {
                    0.0
                }
            };
            match map.channels {
                1 => out.push(if count > 0 { 1.0 } else { 0.0 }),
                2 => out.extend_from_slice(&[mean(sx), mean(sy)]),
                _ => {
                    out.extend_from_slice(&[if count > 0 { 1.0 } else { 0.0 }, mean(sx), mean(sy)])
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot() -> FullState {
        FullState {
            px: 0.0,
            py: -4.0,
            vx: 0.0,
            vy: 0.5,
            radius: 0.3,
            gx: 0.0,
            gy: 4.0,
            v_pref: 1.0,
            theta: 1.0,
        }
    }

    #[test]
    fn rotate_puts_the_goal_on_the_x_axis() {
        // Goal straight up: rot = pi/2, so "forward" (+y) becomes +x.
        let h = ObservableState {
            px: 1.0,
            py: -4.0,
            vx: 0.0,
            vy: -1.0,
            radius: 0.3,
        };
        let s = rotate(&robot(), &h, Kinematics::Holonomic);
        let expect = [
            8.0, 1.0, 0.0, 0.3, 0.5, 0.0, 0.0, -1.0, -1.0, 0.0, 0.3, 1.0, 0.6,
        ];
        for (a, b) in s.iter().zip(expect) {
            assert!((a - b).abs() < 1e-6, "{s:?}");
        }
        let u = rotate(&robot(), &h, Kinematics::Unicycle);
        assert!((u[2] - (1.0 - std::f32::consts::FRAC_PI_2)).abs() < 1e-6);
    }

    #[test]
    fn rotate_self_is_the_robot_part_of_every_row() {
        let h = ObservableState {
            px: 2.0,
            py: 1.0,
            vx: 0.3,
            vy: -1.0,
            radius: 0.4,
        };
        for k in [Kinematics::Holonomic, Kinematics::Unicycle] {
            assert_eq!(
                rotate_self(&robot(), k),
                rotate(&robot(), &h, k)[..SELF_DIM]
            );
        }
    }

    #[test]
    fn sorting_feeds_the_closest_human_last() {
        let enc = StateEncoding {
            kinematics: Kinematics::Holonomic,
            sort_by_distance: true,
            local_map: None,
        };
        let near = ObservableState {
            px: 0.5,
            py: -4.0,
            vx: 0.0,
            vy: 0.0,
            radius: 0.3,
        };
        let far = ObservableState {
            px: 3.0,
            py: -4.0,
            vx: 0.0,
            vy: 0.0,
            radius: 0.3,
        };
        let mut rows = Vec::new();
        enc.push_rows(&robot(), &[near, far], None, &mut rows);
        assert!((rows[11] - 3.0).abs() < 1e-6 && (rows[JOINT_DIM + 11] - 0.5).abs() < 1e-6);
    }

    #[test]
    fn local_map_marks_a_neighbour_ahead_in_the_right_cell() {
        // Human 0 walks +x; human 1 is 0.5 m ahead and 0.5 m to the left, walking +y.
        let a = ObservableState {
            px: 0.0,
            py: 0.0,
            vx: 1.0,
            vy: 0.0,
            radius: 0.3,
        };
        let b = ObservableState {
            px: 0.5,
            py: 0.5,
            vx: 0.0,
            vy: 1.0,
            radius: 0.3,
        };
        let mut out = Vec::new();
        local_maps(&[a, b], &LocalMap::CROWDNAV, &mut out);
        assert_eq!(out.len(), 2 * 48);
        // x index floor(0.5 + 2) = 2, y index 2 -> cell 4 * 2 + 2 = 10.
        let cell = &out[3 * 10..3 * 10 + 3];
        assert_eq!(cell[0], 1.0);
        assert!(cell[1].abs() < 1e-6 && (cell[2] - 1.0).abs() < 1e-6);
        assert_eq!(out[..48].iter().filter(|v| v.abs() > 1e-6).count(), 2);
    }
}
