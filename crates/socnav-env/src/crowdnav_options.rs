//! The options of a [`CrowdNavEnv`](crate::CrowdNavEnv) beyond the simulator's
//! [`EnvConfig`]: observation and action kinds, the human padding, and what an unseeded
//! reset draws; and the [`ResetRequest`] of one reset.

use crate::action::ActionKind;
use crate::error::EnvError;
use crate::observation::ObservationKind;
use serde::{Deserialize, Serialize};
use socnav_sim::{EnvConfig, Phase, ScenarioKind};

/// Most humans an observation may be padded to (the simulator's `sim.human_num` limit).
pub const MAX_HUMANS_LIMIT: usize = 1000;

/// How a [`CrowdNavEnv`](crate::CrowdNavEnv) presents the simulator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CrowdNavOptions {
    /// Observation layout. Default [`ObservationKind::Dict`] (CrowdNav's own state).
    pub observation: ObservationKind,
    /// Action space. Default [`ActionKind::Discrete`] (CrowdNav's 81 actions).
    pub action: ActionKind,
    /// Rows of the human part of the observation; `None` (default) is the most humans a
    /// scene of the configuration can hold ([`scene_max_humans`]). Allowed:
    /// `scene_max_humans..=1000`.
    pub max_humans: Option<usize>,
    /// Case set of the resets that name no phase (those of [`Env`](crate::Env), hence of
    /// a [`VecEnv`](crate::VecEnv)). Default [`Phase::Train`], as a trainer wants.
    pub phase: Phase,
    /// Whether the agent is trained against the whole crowd (CrowdNav's `multiagent`
    /// policies). `false` gives train/val episodes one circle-crossing human, as CrowdNav
    /// does for CADRL. Test episodes always have the full crowd. Default `true`.
    pub multiagent: bool,
}

impl Default for CrowdNavOptions {
    fn default() -> Self {
        Self {
            observation: ObservationKind::Dict,
            action: ActionKind::Discrete,
            max_humans: None,
            phase: Phase::Train,
            multiagent: true,
        }
    }
}

/// The most humans a scene of `config` can hold: `sim.human_num` for circle and square
/// crossing, 5 for CrowdNav's mixed scenes, at least 1 for single-agent training
/// episodes.
pub fn scene_max_humans(config: &EnvConfig) -> usize {
    let of = |s: ScenarioKind| match s {
        ScenarioKind::CircleCrossing | ScenarioKind::SquareCrossing => {
            config.sim.human_num as usize
        }
        ScenarioKind::Mixed => 5,
    };
    of(config.sim.test_sim).max(of(config.sim.train_val_sim))
}

impl CrowdNavOptions {
    /// The padding for `config`, checked: at least every scene's humans, at most 1000.
    pub fn resolved_max_humans(&self, config: &EnvConfig) -> Result<usize, EnvError> {
        let need = scene_max_humans(config).max(usize::from(!self.multiagent));
        match self.max_humans {
            None => Ok(need),
            Some(m) if (need..=MAX_HUMANS_LIMIT).contains(&m) => Ok(m),
            Some(m) => Err(EnvError::option(
                "max_humans",
                m,
                format!(
                    "{need}..={MAX_HUMANS_LIMIT} (a scene of this config has up to {need} humans)"
                ),
            )),
        }
    }
}

/// One reset: which scene to draw.
///
/// - `case: Some(k)` draws case `k` of `phase`, exactly the scene `CrowdEnv::reset` (and
///   so `socnav eval`) gives for it; `seed` is then ignored.
/// - `case: None, seed: Some(s)` is Gymnasium's `reset(seed=s)`: it draws case
///   `s mod case_count(phase)` and moves the phase's case counter there, so the following
///   unseeded resets continue with the next cases (`s + 1`, `s + 2`, ...). Equal seeds
///   give equal scenes and equal episode sequences.
/// - both `None` draw the phase's next case (CrowdNav's counter; case 0 after
///   construction).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ResetRequest {
    /// Gymnasium's seed (see above).
    pub seed: Option<u64>,
    /// Case set.
    pub phase: Phase,
    /// A specific case.
    pub case: Option<u64>,
}

impl ResetRequest {
    /// The next case of `phase`.
    pub fn next(phase: Phase) -> Self {
        Self {
            seed: None,
            phase,
            case: None,
        }
    }

    /// Case `case` of `phase`.
    pub fn case(phase: Phase, case: u64) -> Self {
        Self {
            seed: None,
            phase,
            case: Some(case),
        }
    }

    /// Gymnasium's `reset(seed=seed)` in `phase`.
    pub fn seeded(phase: Phase, seed: u64) -> Self {
        Self {
            seed: Some(seed),
            phase,
            case: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mixed_scenes_need_room_for_five_humans_and_padding_below_it_is_refused() {
        let mut c = EnvConfig::default();
        c.sim.human_num = 2;
        let o = CrowdNavOptions::default();
        assert_eq!(o.resolved_max_humans(&c).unwrap(), 2);
        c.sim.test_sim = ScenarioKind::Mixed;
        assert_eq!(o.resolved_max_humans(&c).unwrap(), 5);
        let small = CrowdNavOptions {
            max_humans: Some(4),
            ..o
        };
        let e = small.resolved_max_humans(&c).unwrap_err().to_string();
        assert!(e.contains("max_humans") && e.contains("5..=1000"), "{e}");
    }
}
