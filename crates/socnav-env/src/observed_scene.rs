//! The scene of a `Dict` observation ([`ObservationKind::Dict`](crate::ObservationKind)):
//! its three fields read back into the robot's FullState and the real humans'
//! ObservableStates, for a policy that acts on observations alone
//! ([`socnav_policy::ObservedActor`]: a Python caller with an observation in hand, a
//! robot's tracked people).

use crate::error::EnvError;
use crate::observation::{HUMAN_DIM, ROBOT_DIM};
use socnav_policy::ObservedScene;
use socnav_sim::{FullState, ObservableState};

/// The scene of one `Dict` observation: `robot` (9 values: px, py, vx, vy, radius, gx,
/// gy, v_pref, theta), `humans` (rows of 5: px, py, vx, vy, radius) and `humans_mask`
/// (one value per row, 1 for a human and 0 for padding; `None`: every row is a human).
/// Padding rows are dropped; a mask value other than 0 or 1, a wrong length or a value
/// out of range is an error naming the field.
pub fn scene_of_dict(
    robot: &[f64],
    humans: &[f64],
    humans_mask: Option<&[f64]>,
) -> Result<ObservedScene, EnvError> {
    if robot.len() != ROBOT_DIM {
        return Err(EnvError::BufferSize {
            what: "robot",
            expected: ROBOT_DIM,
            got: robot.len(),
        });
    }
    if !humans.len().is_multiple_of(HUMAN_DIM) {
        return Err(EnvError::option(
            "humans",
            format!("{} values", humans.len()),
            format!("rows of {HUMAN_DIM} (px, py, vx, vy, radius)"),
        ));
    }
    let rows = humans.len() / HUMAN_DIM;
    if let Some(mask) = humans_mask {
        if mask.len() != rows {
            return Err(EnvError::BufferSize {
                what: "humans_mask",
                expected: rows,
                got: mask.len(),
            });
        }
        if let Some((i, v)) = mask
            .iter()
            .enumerate()
            .find(|(_, v)| **v != 0.0 && **v != 1.0)
        {
            return Err(EnvError::option(
                "humans_mask",
                format!("{v} at row {i}"),
                "0 (padding) or 1 (a human)",
            ));
        }
    }
    let r = robot;
    let robot = FullState {
        px: r[0],
        py: r[1],
        vx: r[2],
        vy: r[3],
        radius: r[4],
        gx: r[5],
        gy: r[6],
        v_pref: r[7],
        theta: r[8],
    };
    let humans = humans
        .chunks_exact(HUMAN_DIM)
        .enumerate()
        .filter(|(i, _)| humans_mask.is_none_or(|m| m[*i] == 1.0))
        .map(|(_, h)| ObservableState {
            px: h[0],
            py: h[1],
            vx: h[2],
            vy: h[3],
            radius: h[4],
        })
        .collect();
    Ok(ObservedScene::new(robot, humans)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CrowdNavEnv, CrowdNavOptions, ResetRequest};
    use socnav_sim::{EnvConfig, Phase};

    #[test]
    fn a_dict_observation_reads_back_into_the_world_it_shows() {
        let options = CrowdNavOptions {
            max_humans: Some(8),
            ..Default::default()
        };
        let mut env = CrowdNavEnv::new(EnvConfig::default(), options).unwrap();
        let (obs, _) = env.reset(ResetRequest::case(Phase::Test, 2)).unwrap();
        let obs: Vec<f64> = obs.iter().map(|&v| v as f64).collect();
        let (robot, rest) = obs.split_at(ROBOT_DIM);
        let (humans, mask) = rest.split_at(8 * HUMAN_DIM);
        let scene = scene_of_dict(robot, humans, Some(mask)).unwrap();
        let world = env.world();
        assert_eq!(scene.humans().len(), world.humans().len());
        let f32_close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1.0);
        for (seen, h) in scene.humans().iter().zip(world.human_observations()) {
            assert!(f32_close(seen.px, h.px) && f32_close(seen.vy, h.vy));
        }
        assert!(f32_close(scene.robot().gy, world.robot().gy));
    }

    #[test]
    fn bad_dict_fields_are_named() {
        let robot = [0.0, 0.0, 0.0, 0.0, 0.3, 0.0, 4.0, 1.0, 0.0];
        let e = scene_of_dict(&robot[..8], &[], None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`robot` has 8 elements, expected 9"), "{e}");
        let e = scene_of_dict(&robot, &[0.0; 7], None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`humans`") && e.contains("rows of 5"), "{e}");
        let e = scene_of_dict(&robot, &[0.0; 5], Some(&[0.5]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("humans_mask") && e.contains("0 (padding) or 1"),
            "{e}"
        );
        let e = scene_of_dict(&robot, &[1.0, 1.0, 0.0, 0.0, -0.3], None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("humans[0].radius: -0.3"), "{e}");
        let padded = scene_of_dict(&robot, &[0.0; 10], Some(&[0.0, 0.0])).unwrap();
        assert!(padded.humans().is_empty());
    }
}
