//! What the page receives for one episode ([`ViewerEpisode`]): a crowd episode
//! ([`CrowdEpisode`]: the log as `socnav eval` wrote it, a label, and the geometry of the
//! robot's action set, [`action_cells`], so the page can draw the 81 action values as a
//! polar heat map in the robot's frame: holonomic actions at their heading, unicycle ones
//! at their rotation) or a goal-seeking one ([`GoalEpisode`]: the log of `socnav goal
//! eval --log-episodes` and a label). The page tells them apart by `kind`.

use serde::Serialize;
use socnav_goal::GoalEpisodeLog;
use socnav_policy::{ROTATION_SAMPLES, SPEED_SAMPLES};
use socnav_sim::{Action, EpisodeLog};
use std::f64::consts::PI;

/// One action's cell in the heat map: its speed ring (0 = slowest; `None` for stop) and
/// its angular span, radians (holonomic: the heading in the world frame; unicycle: the
/// rotation from the current heading).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ActionCell {
    /// Speed ring, `None` for the stop action.
    pub ring: Option<usize>,
    /// Centre angle, radians.
    pub angle: f64,
    /// Angular width, radians.
    pub width: f64,
}

/// The cells of CrowdNav's 81 actions in action-space order (stop first, then rotations
/// major and speeds minor, as `socnav_policy::action_space` builds them).
pub fn action_cells(unicycle: bool, max_rotation: f64) -> Vec<ActionCell> {
    let mut cells = vec![ActionCell {
        ring: None,
        angle: 0.0,
        width: 2.0 * PI,
    }];
    let n = ROTATION_SAMPLES;
    for k in 0..n {
        let (angle, width) = if unicycle {
            let step = 2.0 * max_rotation / (n - 1) as f64;
            (-max_rotation + step * k as f64, step)
        } else {
            (k as f64 * 2.0 * PI / n as f64, 2.0 * PI / n as f64)
        };
        for s in 0..SPEED_SAMPLES {
            cells.push(ActionCell {
                ring: Some(s),
                angle,
                width,
            });
        }
    }
    cells
}

/// One episode as the page receives it: `{"kind": "crowd", ...}` or `{"kind": "goal", ...}`.
#[derive(Clone, Debug, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ViewerEpisode {
    /// A crowd-navigation episode (`socnav eval`'s `episodes.jsonl`).
    Crowd(CrowdEpisode),
    /// A goal-seeking episode (`socnav goal eval --log-episodes`).
    Goal(GoalEpisode),
}

/// A goal-seeking episode as the page receives it.
#[derive(Clone, Debug, Serialize)]
pub struct GoalEpisode {
    /// The panel's title (`expert on cluttered, episode 3 (seed 1000003)`).
    pub label: String,
    /// The log.
    pub log: GoalEpisodeLog,
}

impl ViewerEpisode {
    /// A crowd `log` labelled with its policy and case (see [`CrowdEpisode::labelled`]).
    pub fn labelled(log: EpisodeLog, name: Option<&str>) -> Self {
        Self::Crowd(CrowdEpisode::labelled(log, name))
    }

    /// A crowd `log` labelled `label` (see [`CrowdEpisode::new`]).
    pub fn new(log: EpisodeLog, label: String) -> Self {
        Self::Crowd(CrowdEpisode::new(log, label))
    }

    /// A goal-seeking `log` labelled with its policy, map, episode and seed, prefixed by
    /// `name` when given.
    pub fn goal(log: GoalEpisodeLog, name: Option<&str>) -> Self {
        let base = format!(
            "{} on {}, episode {} (seed {})",
            log.policy, log.map.name, log.episode, log.seed
        );
        let label = match name {
            Some(n) => format!("{n}: {base}"),
            None => base,
        };
        Self::Goal(GoalEpisode { label, log })
    }

    /// The panel's title.
    pub fn label(&self) -> &str {
        match self {
            Self::Crowd(c) => &c.label,
            Self::Goal(g) => &g.label,
        }
    }

    /// The crowd episode, if it is one.
    pub fn crowd(&self) -> Option<&CrowdEpisode> {
        match self {
            Self::Crowd(c) => Some(c),
            Self::Goal(_) => None,
        }
    }

    /// The goal-seeking episode, if it is one.
    pub fn as_goal(&self) -> Option<&GoalEpisode> {
        match self {
            Self::Goal(g) => Some(g),
            Self::Crowd(_) => None,
        }
    }
}

/// A crowd episode as the page receives it.
#[derive(Clone, Debug, Serialize)]
pub struct CrowdEpisode {
    /// The panel's title (`sarl, test case 3`).
    pub label: String,
    /// `holonomic` or `unicycle` (from the commands).
    pub kinematics: &'static str,
    /// The heat map's cells, present when the log carries action values.
    pub cells: Option<Vec<ActionCell>>,
    /// The log.
    pub log: EpisodeLog,
}

impl CrowdEpisode {
    /// `log` labelled with its policy and case (`sarl, test case 3`), prefixed by `name`
    /// when given (`runs/sarl_f: ...`, to tell logs apart).
    pub fn labelled(log: EpisodeLog, name: Option<&str>) -> Self {
        let base = format!(
            "{}, {} case {}",
            log.policy,
            log.case.phase.name(),
            log.case.case
        );
        let label = match name {
            Some(n) => format!("{n}: {base}"),
            None => base,
        };
        Self::new(log, label)
    }

    /// `log` labelled `label`; the cells come with it when its steps carry 81 action values.
    pub fn new(log: EpisodeLog, label: String) -> Self {
        let unicycle = log
            .steps
            .iter()
            .any(|s| matches!(s.action, Action::Unicycle { .. }));
        let has_values = log.steps.iter().any(|s| {
            s.policy_info
                .as_ref()
                .and_then(|i| i.action_values.as_ref())
                .is_some_and(|q| q.len() == 1 + SPEED_SAMPLES * ROTATION_SAMPLES)
        });
        // CrowdNav's unicycle rotations span [-pi/4, pi/4] (the logged commands give no
        // other bound).
        let cells = has_values.then(|| action_cells(unicycle, PI / 4.0));
        Self {
            label,
            kinematics: if unicycle { "unicycle" } else { "holonomic" },
            cells,
            log,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_policy::action_space;

    #[test]
    fn cells_follow_the_action_space_order() {
        let cells = action_cells(false, PI / 4.0);
        let actions = action_space::holonomic(1.0);
        assert_eq!(cells.len(), actions.len());
        for (c, a) in cells.iter().zip(&actions).skip(1) {
            let Action::Holonomic { vx, vy } = *a else {
                panic!()
            };
            let heading = vy.atan2(vx).rem_euclid(2.0 * PI);
            assert!((heading - c.angle).abs() < 1e-9, "{c:?} {a:?}");
        }
        let uni = action_cells(true, PI / 4.0);
        for (c, a) in uni
            .iter()
            .zip(&action_space::unicycle(1.0, PI / 4.0))
            .skip(1)
        {
            let Action::Unicycle { r, .. } = *a else {
                panic!()
            };
            assert!((r - c.angle).abs() < 1e-9);
        }
        assert_eq!(cells[0].ring, None);
        assert_eq!(cells[80].ring, Some(4));
    }
}
