//! What every goal-seeking command shares: library errors in the words of the flags, the
//! checked expert settings and map loading. Its own module so that the `socnav goal`
//! dispatch and the subcommands it calls do not import each other.

use socnav_goal::{ExpertParams, GoalMap};
use socnav_goal_learn::{ExpertOverrides, PolicyError};
use std::path::Path;
use std::sync::Arc;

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

/// An expert setting out of range (`ExpertParams` field, value and range) in the words
/// of its flag.
pub(crate) fn expert_error(field: &str, problem: &str) -> anyhow::Error {
    anyhow::anyhow!("{} {problem}", ExpertOverrides::flag_of(field))
}

/// The expert settings of the command line, checked.
pub(crate) fn expert_params(a: &ExpertOverrides) -> anyhow::Result<ExpertParams> {
    let p = a.settings().params();
    p.validate().map_err(|(field, e)| expert_error(field, &e))?;
    Ok(p)
}
