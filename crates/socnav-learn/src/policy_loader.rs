//! Loading a trained crowd policy from its model file, with every check that makes it plan
//! as it was trained: the network family, the robot's kinematics, the training discount
//! (`gamma`), the training reward (CrowdNav's, a weighted sum, or the learned reward model of
//! SARL_f, whose fingerprint must match the one the value network recorded) and the crowd
//! (a value network needs at least one human). Every front end (the CLI's `eval` and
//! experiments, the examples, bindings) loads policies here.

use crate::checkpoint_error::CheckpointError;
use crate::model_file::{TrainingReward, load_saved_model};
use crate::reward_predictor::{PredictorReward, RewardPredictor};
use crate::{CrowdNavReward, NetKind, RewardSource, ValuePolicy, WeightedSum};
use socnav_sim::EnvConfig;
use std::path::Path;
use std::sync::Arc;

pub use crate::model_file::CROWDNAV_GAMMA;

/// A model that cannot be used as asked.
#[derive(Debug, thiserror::Error)]
pub enum LoadPolicyError {
    /// The model file is unreadable or not a socnav model of the expected family.
    #[error("loading model {path}: {source}")]
    Model {
        /// The model file.
        path: String,
        /// Why.
        source: CheckpointError,
    },
    /// The reward model is unreadable.
    #[error("loading the reward model: {0}")]
    RewardModel(#[from] crate::RewardModelError),
    /// The model, the reward model, the discount or the environment do not go together.
    #[error("{0}")]
    Mismatch(String),
}

fn mismatch(message: String) -> LoadPolicyError {
    LoadPolicyError::Mismatch(message)
}

/// The look-ahead reward of a learned policy: its reward model (SARL_f), else CrowdNav's.
/// `fingerprint` (what the value network's file records) must match the reward model's.
pub fn look_ahead_reward(
    reward_model: Option<&Path>,
    fingerprint: Option<&str>,
) -> Result<Arc<dyn RewardSource>, LoadPolicyError> {
    Ok(match reward_model {
        Some(p) => {
            let predictor = RewardPredictor::load_model(p)?;
            if let Some(fp) = fingerprint.filter(|fp| *fp != predictor.fingerprint()) {
                return Err(mismatch(format!(
                    "{} (fingerprint {}) is not the reward model this network was trained \
                     with (fingerprint {fp}): give the reward_model.safetensors of the same \
                     run and checkpoint",
                    p.display(),
                    predictor.fingerprint()
                )));
            }
            Arc::new(PredictorReward::fixed(predictor))
        }
        None => Arc::new(CrowdNavReward),
    })
}

/// A greedy policy from a model file (and, for SARL_f, its reward model), checked against
/// the expected family (`kind`, if given) and the environment, with the discount its
/// look-ahead uses: the model's own training gamma. `gamma` (a user's `--gamma`) may only
/// confirm it; a file that does not record it was trained with [`CROWDNAV_GAMMA`], which
/// `gamma` may only confirm too. Returns the policy and that discount.
pub fn load_policy(
    path: &Path,
    reward_model: Option<&Path>,
    kind: Option<NetKind>,
    env: &EnvConfig,
    gamma: Option<f64>,
) -> Result<(ValuePolicy, f64), LoadPolicyError> {
    let saved = load_saved_model(path, kind).map_err(|source| LoadPolicyError::Model {
        path: path.display().to_string(),
        source,
    })?;
    let gamma = match (saved.gamma, gamma) {
        (Some(trained), Some(asked)) if trained != asked => {
            return Err(mismatch(format!(
                "--gamma {asked}: {} was trained with gamma {trained}, and its look-ahead must \
                 discount as in training; drop --gamma",
                path.display()
            )));
        }
        (None, Some(asked)) if asked != CROWDNAV_GAMMA => {
            return Err(mismatch(format!(
                "--gamma {asked}: {} does not record its training discount, and every model \
                 written before the discount was recorded was trained with CrowdNav's \
                 {CROWDNAV_GAMMA}; its look-ahead must discount as in training: drop --gamma",
                path.display()
            )));
        }
        (trained, asked) => trained.or(asked).unwrap_or(CROWDNAV_GAMMA),
    };
    let look_ahead = match (&saved.reward, reward_model) {
        (Some(TrainingReward::Predictor), None) => {
            return Err(mismatch(format!(
                "{} was trained on the learned reward (SARL_f): give its reward model with \
                 --reward-model (the reward_model.safetensors of its run)",
                path.display()
            )));
        }
        (Some(fixed @ (TrainingReward::Crowdnav | TrainingReward::Weighted { .. })), Some(r)) => {
            let what = match fixed {
                TrainingReward::Weighted { weights } => format!("the weighted sum {weights}"),
                _ => "CrowdNav's reward".into(),
            };
            return Err(mismatch(format!(
                "{} was trained on {what}, not on a reward model: drop --reward-model {}",
                path.display(),
                r.display()
            )));
        }
        // The look-ahead adds the reward the network was trained on.
        (Some(TrainingReward::Weighted { weights }), None) => {
            let sum = WeightedSum::parse(weights).map_err(|e| {
                mismatch(format!(
                    "{}: bad recorded reward weights {weights:?}: {e}",
                    path.display()
                ))
            })?;
            Arc::new(sum) as Arc<dyn RewardSource>
        }
        // Files that do not record their reward: the look-ahead of the reward model if
        // one is given, else CrowdNav's.
        _ => {
            look_ahead_reward(reward_model, saved.reward_model.as_deref()).map_err(|e| match e {
                LoadPolicyError::Mismatch(m) => mismatch(format!(
                    "pairing {} with its reward model: {m}",
                    path.display()
                )),
                other => other,
            })?
        }
    };
    let net = saved.net;
    if env.sim.human_num == 0 {
        return Err(mismatch(format!(
            "{} is a value network, whose input is one row per human, and the environment \
             has none (sim.human_num = 0): its values would be undefined; use --humans 1 or \
             more, or a policy that needs no humans (orca, linear)",
            path.display()
        )));
    }
    if net.encoding().kinematics != env.robot.kinematics {
        return Err(mismatch(format!(
            "{} was trained for a {:?} robot but the environment has robot.kinematics = {:?}",
            path.display(),
            net.encoding().kinematics,
            env.robot.kinematics
        )));
    }
    let policy = ValuePolicy::new(
        Arc::new(net),
        look_ahead,
        gamma,
        env.robot.kinematics,
        env.robot.max_rotation,
    );
    Ok((policy, gamma))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ValueNetwork;
    use crate::checkpoint::{TrainedWith, save_model};
    use socnav_sim::Kinematics;

    fn model_trained_on(reward: TrainingReward, name: &str) -> std::path::PathBuf {
        model_paired_with(reward, None, name)
    }

    fn model_paired_with(
        reward: TrainingReward,
        reward_model: Option<String>,
        name: &str,
    ) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("socnav-policy-loader-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        let net = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 1);
        let trained = TrainedWith {
            kinematics: Kinematics::Holonomic,
            gamma: 0.9,
            reward,
            reward_model,
        };
        save_model(&path, &net, &trained).unwrap();
        path
    }

    #[test]
    fn a_model_plans_only_with_the_reward_it_was_trained_on() {
        let env = EnvConfig::default();
        let weighted = model_trained_on(
            TrainingReward::Weighted {
                weights: "collision=1,goal=2".into(),
            },
            "weighted.safetensors",
        );
        let (_, gamma) = load_policy(&weighted, None, Some(NetKind::Sarl), &env, None).unwrap();
        assert_eq!(gamma, 0.9);
        let e = load_policy(&weighted, Some(&weighted), Some(NetKind::Sarl), &env, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("the weighted sum collision=1,goal=2"), "{e}");
        let sarl_f = model_trained_on(TrainingReward::Predictor, "sarl_f.safetensors");
        let e = load_policy(&sarl_f, None, Some(NetKind::Sarl), &env, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--reward-model"), "{e}");
        let bad = model_trained_on(
            TrainingReward::Weighted {
                weights: "speed=1".into(),
            },
            "bad.safetensors",
        );
        let e = format!(
            "{:#}",
            load_policy(&bad, None, Some(NetKind::Sarl), &env, None).unwrap_err()
        );
        assert!(e.contains("bad recorded reward weights"), "{e}");
    }

    #[test]
    fn a_sarl_f_model_plans_only_with_the_reward_model_of_its_own_run() {
        use crate::SarlSizes;
        use crate::reward_predictor::FitConfig;
        let env = EnvConfig::default();
        let dir = std::env::temp_dir().join(format!("socnav-policy-loader-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let order = socnav_mo::ObjectiveOrder::parse("collision,discomfort,goal").unwrap();
        let reward_model = |seed: u64, name: &str| {
            let p = RewardPredictor::new(
                order.clone(),
                FitConfig::default(),
                &SarlSizes::default(),
                Kinematics::Holonomic,
                seed,
            );
            let path = dir.join(name);
            p.save_model(&path).unwrap();
            (path, p.fingerprint())
        };
        let (own, fingerprint) = reward_model(1, "own-reward.safetensors");
        let (other, other_fingerprint) = reward_model(2, "other-reward.safetensors");
        assert_ne!(fingerprint, other_fingerprint);
        let model = model_paired_with(
            TrainingReward::Predictor,
            Some(fingerprint.clone()),
            "paired.safetensors",
        );
        load_policy(&model, Some(&own), Some(NetKind::Sarl), &env, None).unwrap();
        let e = format!(
            "{:#}",
            load_policy(&model, Some(&other), Some(NetKind::Sarl), &env, None).unwrap_err()
        );
        assert!(
            e.contains("is not the reward model this network was trained with")
                && e.contains(&fingerprint)
                && e.contains(&other_fingerprint),
            "{e}"
        );
    }
}
