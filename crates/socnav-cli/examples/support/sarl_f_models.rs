//! Shared set-up of the SARL_f diagnostic examples (`predictor_returns`,
//! `goal_step_rewards`): the environment at a density, a run's reward model as the scoring
//! reward, and a value network driving with either that reward or CrowdNav's in its
//! look-ahead. Not an example itself (Cargo only builds `examples/*.rs`).

use anyhow::{Context, Result};
use socnav_learn::policy_loader::load_policy;
use socnav_learn::reward_predictor::{PredictorReward, RewardPredictor};
use socnav_learn::{NetKind, ValueNetwork, ValuePolicy};
use socnav_sim::{CrowdEnv, EnvConfig};
use std::path::Path;
use std::sync::{Arc, RwLock};

/// What both examples run with.
pub struct SarlFModels {
    /// CrowdNav's environment at the requested density (`env.config()` for its settings).
    pub env: CrowdEnv,
    /// The reward model, the reward every rollout is scored with.
    pub reward: PredictorReward,
    /// The policy's value network.
    pub net: ValueNetwork,
    /// The greedy policy on `net`.
    pub policy: ValuePolicy,
}

/// Loads everything: `humans` as given on the command line, the reward model and policy
/// model files; `crowdnav` gives the policy CrowdNav's reward in its look-ahead (a SARL
/// model), otherwise the reward model (a SARL_f model). The policy is loaded by
/// [`load_policy`], so its recorded discount and reward are honoured and checked.
pub fn load(
    humans: &str,
    reward_model: &str,
    policy_model: &str,
    crowdnav: bool,
) -> Result<SarlFModels> {
    let humans: u32 = humans
        .parse()
        .with_context(|| format!("HUMANS: `{humans}` is not a count"))?;
    let mut config = EnvConfig::default();
    config.sim.human_num = humans;
    config.validate()?;
    let env = CrowdEnv::new(config)?;
    let predictor = RewardPredictor::load_model(Path::new(reward_model))
        .map_err(anyhow::Error::msg)
        .with_context(|| format!("loading reward model {reward_model}"))?;
    let reward = PredictorReward::new(Arc::new(RwLock::new(predictor)));
    // The library's loader, with every check `socnav eval` makes (family, kinematics,
    // recorded discount and reward, the reward model's fingerprint).
    let (policy, _gamma) = load_policy(
        Path::new(policy_model),
        (!crowdnav).then_some(Path::new(reward_model)),
        Some(NetKind::Sarl),
        env.config(),
        None,
    )?;
    let net = (**policy.network()).clone();
    Ok(SarlFModels {
        env,
        reward,
        net,
        policy,
    })
}
