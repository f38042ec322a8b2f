//! Controllers by kind: the scripted expert, the supervised regressor (one model or an
//! ensemble file) and the DQN, built from a [`PolicyKind`] and model files with their
//! checks, so every front end builds them the same way.

use crate::error::LearnError;
use crate::{DqnController, SlEnsemble};
use socnav_goal::{Expert, ExpertParams, GoalController, GoalMap, SensingController};
use std::path::{Path, PathBuf};

/// The goal-seeking controllers (with the `clap` feature, `--policy`'s values).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum PolicyKind {
    /// Supervised regressor observation -> (v, omega), trained on demonstrations.
    Sl,
    /// DQN over discrete (v, omega), trained on the maps.
    Dqn,
    /// The scripted expert (path planner + dynamic window); nothing to train.
    Expert,
}

impl PolicyKind {
    /// Every kind.
    pub const ALL: [PolicyKind; 3] = [PolicyKind::Sl, PolicyKind::Dqn, PolicyKind::Expert];

    /// The kind's name: `sl`, `dqn`, `expert`.
    pub fn name(self) -> &'static str {
        match self {
            PolicyKind::Sl => "sl",
            PolicyKind::Dqn => "dqn",
            PolicyKind::Expert => "expert",
        }
    }
}

/// Why a controller could not be built.
#[derive(Debug, thiserror::Error)]
pub enum PolicyError {
    /// A learned kind without a model file.
    #[error("policy {policy} needs a model file")]
    MissingModel {
        /// The kind's name.
        policy: &'static str,
    },
    /// Several model files for a kind other than `sl`.
    #[error("several model files make an ensemble of sl models only")]
    EnsembleOfSlOnly,
    /// The expert asked to drive from sensors only.
    #[error("the expert plans on the map and cannot drive from sensors; use sl or dqn")]
    ExpertCannotSense,
    /// The model file cannot be used.
    #[error(transparent)]
    Model(#[from] LearnError),
    /// One member file of an ensemble cannot be used.
    #[error("model {}", path.display())]
    Member {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: LearnError,
    },
    /// The members do not make an ensemble (different heads or scales).
    #[error("model (ensemble)")]
    Ensemble(#[source] LearnError),
}

fn model_of(kind: PolicyKind, model: Option<&Path>) -> Result<&Path, PolicyError> {
    model.ok_or(PolicyError::MissingModel {
        policy: kind.name(),
    })
}

/// A controller of `kind`: `model` is the model file of `sl` (a single model or an
/// ensemble file) and `dqn`; `expert` sets how the expert drives.
pub fn controller(
    kind: PolicyKind,
    model: Option<&Path>,
    map: &GoalMap,
    expert: ExpertParams,
) -> Result<Box<dyn GoalController>, PolicyError> {
    Ok(match kind {
        PolicyKind::Expert => Box::new(Expert::new(map, expert)),
        PolicyKind::Sl => Box::new(SlEnsemble::load(model_of(kind, model)?)?),
        PolicyKind::Dqn => Box::new(DqnController::load(model_of(kind, model)?)?),
    })
}

/// [`controller`] from any number of model files: several `sl` files drive as one
/// ensemble ([`load_ensemble`]); other kinds take at most one.
pub fn controller_of_models(
    kind: PolicyKind,
    models: &[PathBuf],
    map: &GoalMap,
    expert: ExpertParams,
) -> Result<Box<dyn GoalController>, PolicyError> {
    match (kind, models.len()) {
        (PolicyKind::Sl, n) if n > 1 => Ok(Box::new(load_ensemble(models)?)),
        (_, n) if n > 1 => Err(PolicyError::EnsembleOfSlOnly),
        _ => controller(kind, models.first().map(PathBuf::as_path), map, expert),
    }
}

/// A controller that drives from sensors only (the bridge): `sl` or `dqn` with its model.
pub fn sensing_controller(
    kind: PolicyKind,
    model: &Path,
) -> Result<Box<dyn SensingController>, PolicyError> {
    Ok(match kind {
        PolicyKind::Sl => Box::new(SlEnsemble::load(model)?),
        PolicyKind::Dqn => Box::new(DqnController::load(model)?),
        PolicyKind::Expert => return Err(PolicyError::ExpertCannotSense),
    })
}

/// One ensemble of every member of the model files `models` (each a single model or an
/// ensemble file).
pub fn load_ensemble(models: &[PathBuf]) -> Result<SlEnsemble, PolicyError> {
    let mut members = Vec::new();
    for m in models {
        let e = SlEnsemble::load(m).map_err(|source| PolicyError::Member {
            path: m.clone(),
            source,
        })?;
        members.extend(e.into_members());
    }
    SlEnsemble::new(members).map_err(PolicyError::Ensemble)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn root() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    #[test]
    fn kinds_need_their_models_and_the_expert_cannot_sense() {
        let map = GoalMap::load(&root().join("maps/open.toml")).unwrap();
        let d = ExpertParams::default();
        let e = controller(PolicyKind::Sl, None, &map, d).err().unwrap();
        assert!(
            matches!(e, PolicyError::MissingModel { policy: "sl" }),
            "{e}"
        );
        assert!(controller(PolicyKind::Expert, None, &map, d).is_ok());
        let dqn = root().join("models/goal-dqn.safetensors");
        let two = [dqn.clone(), dqn.clone()];
        let e = controller_of_models(PolicyKind::Dqn, &two, &map, d)
            .err()
            .unwrap();
        assert!(matches!(e, PolicyError::EnsembleOfSlOnly), "{e}");
        assert!(controller_of_models(PolicyKind::Dqn, &two[..1], &map, d).is_ok());
        let e = sensing_controller(PolicyKind::Expert, &dqn).err().unwrap();
        assert!(e.to_string().contains("cannot drive from sensors"), "{e}");
        let missing = root().join("models/nope.safetensors");
        let e = load_ensemble(&[missing]).err().unwrap();
        assert!(matches!(e, PolicyError::Member { .. }), "{e}");
        assert_eq!(
            PolicyKind::ALL.map(PolicyKind::name),
            ["sl", "dqn", "expert"]
        );
    }
}
