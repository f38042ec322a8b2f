//! Mapping CLI policy names to socnav-learn's networks, and loading trained models.

use crate::cli::{LearnedPolicy, PolicyName};
use anyhow::{Context, Result, bail};
use socnav_learn::checkpoint::load_model;
use socnav_learn::reward_predictor::{PredictorReward, RewardPredictor};
use socnav_learn::{CrowdNavReward, NetKind, RewardSource, ValuePolicy};
use socnav_sim::EnvConfig;
use std::path::Path;
use std::sync::{Arc, RwLock};

/// The network family of a learnable policy.
pub fn kind(p: LearnedPolicy) -> NetKind {
    match p {
        LearnedPolicy::Cadrl => NetKind::Cadrl,
        LearnedPolicy::LstmRl => NetKind::LstmRl,
        LearnedPolicy::Sarl => NetKind::Sarl,
        LearnedPolicy::LmSarl => NetKind::LmSarl,
    }
}

/// The family of an `eval` policy name, if it is a learned one.
pub fn eval_kind(p: PolicyName) -> Option<NetKind> {
    match p {
        PolicyName::Orca | PolicyName::Linear => None,
        PolicyName::Cadrl => Some(NetKind::Cadrl),
        PolicyName::LstmRl => Some(NetKind::LstmRl),
        PolicyName::Sarl => Some(NetKind::Sarl),
        PolicyName::LmSarl => Some(NetKind::LmSarl),
    }
}

/// The look-ahead reward of a learned policy: its reward model (SARL_f), else CrowdNav's.
pub fn look_ahead_reward(reward_model: Option<&Path>) -> Result<Arc<dyn RewardSource>> {
    Ok(match reward_model {
        Some(p) => {
            let predictor = RewardPredictor::load_model(p)
                .map_err(anyhow::Error::msg)
                .with_context(|| format!("loading reward model {}", p.display()))?;
            Arc::new(PredictorReward::new(Arc::new(RwLock::new(predictor))))
        }
        None => Arc::new(CrowdNavReward),
    })
}

/// A greedy policy from a model file (and, for SARL_f, its reward model), checked against
/// the expected family and kinematics.
pub fn load_policy(
    path: &Path,
    reward_model: Option<&Path>,
    kind: NetKind,
    env: &EnvConfig,
    gamma: f64,
) -> Result<ValuePolicy> {
    let net = load_model(path, Some(kind))
        .with_context(|| format!("loading model {}", path.display()))?;
    if net.encoding().kinematics != env.robot.kinematics {
        bail!(
            "{} was trained for a {:?} robot but the environment has robot.kinematics = {:?}",
            path.display(),
            net.encoding().kinematics,
            env.robot.kinematics
        );
    }
    Ok(ValuePolicy::new(
        Arc::new(net),
        look_ahead_reward(reward_model)?,
        gamma,
        env.robot.kinematics,
        env.robot.max_rotation,
    ))
}
