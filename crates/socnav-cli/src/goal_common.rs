//! What every goal-seeking command shares: command-line names into the libraries' types
//! (sensor layouts, policy kinds, expert settings), library errors back into the words of
//! the flags, and map loading. Its own module so that the `socnav goal`
//! dispatch and the subcommands it calls do not import each other.

use crate::cmd_goal_args::{ExpertArgs, GoalPolicy, LayoutName};
use socnav_goal::{ExpertParams, GoalMap, SensorLayout};
use socnav_goal_learn::{ExpertSettings, PolicyError, PolicyKind};
use std::path::Path;
use std::sync::Arc;

/// The layout of a name.
pub fn layout(name: LayoutName) -> SensorLayout {
    match name {
        LayoutName::Front3 => SensorLayout::front3(),
        LayoutName::Around6 => SensorLayout::around6(),
        LayoutName::Fan6 => SensorLayout::fan6(),
        LayoutName::Fan12 => SensorLayout::fan12(),
        LayoutName::Ring12 => SensorLayout::ring12(),
    }
}

impl From<GoalPolicy> for PolicyKind {
    fn from(p: GoalPolicy) -> Self {
        match p {
            GoalPolicy::Sl => PolicyKind::Sl,
            GoalPolicy::Dqn => PolicyKind::Dqn,
            GoalPolicy::Expert => PolicyKind::Expert,
        }
    }
}

/// A controller error in the words of the command line (naming the flags).
pub(crate) fn policy_error(e: PolicyError) -> anyhow::Error {
    match e {
        PolicyError::MissingModel { policy } => {
            anyhow::anyhow!("--policy {policy} needs --model FILE")
        }
        PolicyError::EnsembleOfSlOnly => {
            anyhow::anyhow!("several --model files make an ensemble of sl models only")
        }
        PolicyError::ExpertCannotSense => anyhow::anyhow!(
            "--policy expert plans on the map and cannot drive from sensors; use sl or dqn"
        ),
        PolicyError::Model(e) => e.into(),
        PolicyError::Member { path, source } => {
            anyhow::Error::new(source).context(format!("--model {}", path.display()))
        }
        PolicyError::Ensemble(e) => anyhow::Error::new(e).context("--model (ensemble)"),
    }
}

/// Loads and validates a map.
pub fn load_map(path: &Path) -> anyhow::Result<Arc<GoalMap>> {
    Ok(Arc::new(GoalMap::load(path)?))
}

/// The expert flags given, as settings over a recipe's or the defaults.
pub(crate) fn expert_settings(a: &ExpertArgs) -> ExpertSettings {
    ExpertSettings {
        local: a.local_expert.then_some(true),
        sensed: a.sensed_expert.then_some(true),
        prediction: a.expert_prediction,
        margin: a.expert_margin,
        static_gap: a.expert_static_gap,
        dynamic_gap: a.expert_dynamic_gap,
        min_speed: a.expert_min_speed,
        horizon: a.expert_horizon,
        dynamic_horizon: a.expert_dynamic_horizon,
        v_samples: a.expert_samples.map(|s| s.0),
        omega_samples: a.expert_samples.map(|s| s.1),
    }
}

/// An expert setting out of range (`ExpertParams` field, value and range) in the words
/// of its flag.
pub(crate) fn expert_error(field: &str, problem: &str) -> anyhow::Error {
    match field {
        "v_samples" => anyhow::anyhow!("--expert-samples: v samples {problem}"),
        "omega_samples" => anyhow::anyhow!("--expert-samples: omega samples {problem}"),
        _ => anyhow::anyhow!("--expert-{} {problem}", field.replace('_', "-")),
    }
}

/// The expert settings of the command line, checked.
pub(crate) fn expert_params(a: &ExpertArgs) -> anyhow::Result<ExpertParams> {
    let p = expert_settings(a).params();
    p.validate().map_err(|(field, e)| expert_error(field, &e))?;
    Ok(p)
}
