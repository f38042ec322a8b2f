//! CrowdNav observations in three layouts ([`ObservationKind`]) and the writer that puts
//! one into a caller's `f32` buffer ([`ObservationLayout`]), for the current world and for
//! every look-ahead candidate alike.
//!
//! Humans come in the simulator's order, padded with zero rows to `max_humans`; the
//! `humans_mask` field is 1 for a real human and 0 for padding.

use crate::joint_state::{JOINT_DIM, SELF_DIM, rotate, rotate_self};
use crate::space::{BoxSpace, Space};
use serde::{Deserialize, Serialize};
use socnav_sim::{FullState, Kinematics, ObservableState};

/// Which observation a [`CrowdNavEnv`](crate::CrowdNavEnv) emits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObservationKind {
    /// CrowdNav's raw joint state, `Dict`: `robot` (9: FullState px, py, vx, vy, radius,
    /// gx, gy, v_pref, theta), `humans` (`max_humans` x 5: ObservableState px, py, vx, vy,
    /// radius) and `humans_mask` (`max_humans`).
    #[default]
    Dict,
    /// The robot-centred state CADRL / LSTM-RL / SARL consume, `Dict`: `robot` (the 6
    /// entries of the robot's own part, present even without humans), `joint_state`
    /// (`max_humans` x 13, [`rotate`] per human) and `humans_mask`.
    Rotated,
    /// [`ObservationKind::Rotated`] flattened into one `Box` of `6 + 14 * max_humans`
    /// (robot, joint states row-major, mask): what MLP-based trainers (morl-baselines,
    /// PGMORL) need. Robot-centred features are chosen over world coordinates because
    /// they do not depend on where the scene sits in the plane.
    Flat,
}

socnav_sim::impl_from_name!(ObservationKind, "observation");

impl ObservationKind {
    /// Every layout.
    pub const ALL: [ObservationKind; 3] = [
        ObservationKind::Dict,
        ObservationKind::Rotated,
        ObservationKind::Flat,
    ];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            ObservationKind::Dict => "dict",
            ObservationKind::Rotated => "rotated",
            ObservationKind::Flat => "flat",
        }
    }
}

/// Width of the raw robot field (CrowdNav's FullState).
pub const ROBOT_DIM: usize = 9;
/// Width of one raw human row (CrowdNav's ObservableState).
pub const HUMAN_DIM: usize = 5;

const FREE: (f32, f32) = (f32::NEG_INFINITY, f32::INFINITY);
const NON_NEG: (f32, f32) = (0.0, f32::INFINITY);
const MASK: (f32, f32) = (0.0, 1.0);

/// An observation layout: its space and the writer of its flat values.
#[derive(Clone, Debug)]
pub struct ObservationLayout {
    kind: ObservationKind,
    kinematics: Kinematics,
    max_humans: usize,
    space: Space,
}

impl ObservationLayout {
    /// The layout of `kind` for a robot of `kinematics` and up to `max_humans` humans.
    pub fn new(kind: ObservationKind, kinematics: Kinematics, max_humans: usize) -> Self {
        let m = max_humans;
        let robot_raw = [FREE, FREE, FREE, FREE, NON_NEG, FREE, FREE, NON_NEG, FREE];
        let human_raw = [FREE, FREE, FREE, FREE, NON_NEG];
        let robot_rot = [NON_NEG, NON_NEG, FREE, NON_NEG, FREE, FREE];
        let mut joint = [FREE; JOINT_DIM];
        for i in [0, 1, 3, 10, 11, 12] {
            joint[i] = NON_NEG;
        }
        let mask = BoxSpace::uniform(MASK.0, MASK.1, &[m]);
        let space = match kind {
            ObservationKind::Dict => Space::Dict(vec![
                ("robot".into(), BoxSpace::rows(&robot_raw, None)),
                ("humans".into(), BoxSpace::rows(&human_raw, Some(m))),
                ("humans_mask".into(), mask),
            ]),
            ObservationKind::Rotated => Space::Dict(vec![
                ("robot".into(), BoxSpace::rows(&robot_rot, None)),
                ("joint_state".into(), BoxSpace::rows(&joint, Some(m))),
                ("humans_mask".into(), mask),
            ]),
            ObservationKind::Flat => {
                let mut low: Vec<f32> = robot_rot.iter().map(|c| c.0).collect();
                let mut high: Vec<f32> = robot_rot.iter().map(|c| c.1).collect();
                let rows = BoxSpace::rows(&joint, Some(m));
                low.extend(&rows.low);
                high.extend(&rows.high);
                low.extend(&mask.low);
                high.extend(&mask.high);
                let n = low.len();
                Space::Box(BoxSpace {
                    low,
                    high,
                    shape: vec![n],
                })
            }
        };
        Self {
            kind,
            kinematics,
            max_humans,
            space,
        }
    }

    /// The observation space.
    pub fn space(&self) -> &Space {
        &self.space
    }

    /// The layout's kind.
    pub fn kind(&self) -> ObservationKind {
        self.kind
    }

    /// Humans the layout has room for.
    pub fn max_humans(&self) -> usize {
        self.max_humans
    }

    /// Values per observation.
    pub fn len(&self) -> usize {
        self.space.flat_len()
    }

    /// True for an observation without values (never: the robot field is always there).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Writes the observation of `robot` and `humans` (at most `max_humans`; more are
    /// cut) into `out`, which has [`ObservationLayout::len`] values.
    pub fn write(
        &self,
        robot: &FullState,
        humans: impl IntoIterator<Item = ObservableState>,
        out: &mut [f32],
    ) {
        debug_assert_eq!(out.len(), self.len());
        out.fill(0.0);
        let m = self.max_humans;
        match self.kind {
            ObservationKind::Dict => {
                let r = robot;
                let head = [
                    r.px, r.py, r.vx, r.vy, r.radius, r.gx, r.gy, r.v_pref, r.theta,
                ];
                for (o, v) in out[..ROBOT_DIM].iter_mut().zip(head) {
                    *o = v as f32;
                }
                let (rows, mask) = out[ROBOT_DIM..].split_at_mut(m * HUMAN_DIM);
                for ((h, row), flag) in humans
                    .into_iter()
                    .zip(rows.chunks_exact_mut(HUMAN_DIM))
                    .zip(mask.iter_mut())
                {
                    for (o, v) in row.iter_mut().zip([h.px, h.py, h.vx, h.vy, h.radius]) {
                        *o = v as f32;
                    }
                    *flag = 1.0;
                }
            }
            ObservationKind::Rotated | ObservationKind::Flat => {
                out[..SELF_DIM].copy_from_slice(&rotate_self(robot, self.kinematics));
                let (rows, mask) = out[SELF_DIM..].split_at_mut(m * JOINT_DIM);
                for ((h, row), flag) in humans
                    .into_iter()
                    .zip(rows.chunks_exact_mut(JOINT_DIM))
                    .zip(mask.iter_mut())
                {
                    row.copy_from_slice(&rotate(robot, &h, self.kinematics));
                    *flag = 1.0;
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
            vy: 0.0,
            radius: 0.3,
            gx: 0.0,
            gy: 4.0,
            v_pref: 1.0,
            theta: 1.5,
        }
    }

    fn human(px: f64) -> ObservableState {
        ObservableState {
            px,
            py: 0.0,
            vx: 0.5,
            vy: 0.0,
            radius: 0.3,
        }
    }

    #[test]
    fn dict_pads_humans_with_zero_rows_and_masks_them() {
        let l = ObservationLayout::new(ObservationKind::Dict, Kinematics::Holonomic, 3);
        let mut out = vec![f32::NAN; l.len()];
        l.write(&robot(), [human(1.0), human(2.0)], &mut out);
        assert_eq!(l.len(), 9 + 15 + 3);
        let s = l.space();
        assert_eq!(s.slice("humans_mask", &out).unwrap(), &[1.0, 1.0, 0.0]);
        assert_eq!(
            &s.slice("humans", &out).unwrap()[5..10],
            &[2.0, 0.0, 0.5, 0.0, 0.3]
        );
        assert!(
            s.slice("humans", &out).unwrap()[10..]
                .iter()
                .all(|v| *v == 0.0)
        );
        assert!(s.contains(&out));
    }

    #[test]
    fn flat_is_rotated_flattened() {
        let rot = ObservationLayout::new(ObservationKind::Rotated, Kinematics::Unicycle, 2);
        let flat = ObservationLayout::new(ObservationKind::Flat, Kinematics::Unicycle, 2);
        let (mut a, mut b) = (vec![0.0; rot.len()], vec![0.0; flat.len()]);
        rot.write(&robot(), [human(1.0)], &mut a);
        flat.write(&robot(), [human(1.0)], &mut b);
        assert_eq!(a, b);
        assert_eq!(flat.space().shape(), Some(&[6 + 14 * 2][..]));
        assert!(flat.space().contains(&b) && rot.space().contains(&a));
        assert_eq!(
            rot.space().keys(),
            vec!["robot", "joint_state", "humans_mask"]
        );
    }
}
