//! The model file of a value network (`model.safetensors`, `models/*.safetensors`): the
//! weights alone, with PyTorch's `state_dict` names and shapes, and what using them needs
//! in the metadata, so a model is only ever used as it was trained.
//!
//! Schema `socnav-model/1`, one plain string per entry (no JSON inside the strings):
//!
//! | key | value |
//! |---|---|
//! | `schema` | `socnav-model/1` |
//! | `family` | `cadrl`, `lstm_rl`, `sarl`, `lm_sarl` |
//! | `kinematics` | `holonomic`, `unicycle` (the action set) |
//! | `multiagent` | `true` / `false`: trained against a crowd (CADRL: one human), as the family implies |
//! | `gamma` | the training discount, e.g. `0.9` |
//! | `reward` | `crowdnav`, `weighted`, `predictor`: the reward the look-ahead adds |
//! | `reward_weights` | with `weighted`: e.g. `collision=1,discomfort=2,goal=1` |
//! | `reward_model` | with `predictor`: the 16-hex-digit fingerprint of the reward model it was trained with |
//!
//! Files written before the schema (a `policy` entry, JSON-quoted `kinematics` and `reward`,
//! or no entry for them) are still read, as before; [`upgrade_model_file`] rewrites one in
//! the schema without touching its tensors.

use crate::checkpoint_error::CheckpointError;
use crate::network::{NetKind, ValueNetwork};
use serde::{Deserialize, Serialize};
use socnav_nn::{TensorFile, TensorFileError};
use socnav_sim::Kinematics;
use std::path::Path;

/// The discount of a model file that does not record one: every model written before the
/// discount was recorded was trained with CrowdNav's 0.9.
pub const CROWDNAV_GAMMA: f64 = 0.9;

/// The schema name a model file records under `schema`.
pub const MODEL_SCHEMA: &str = "socnav-model/1";

/// The reward a value network was trained on, as its model file records it: the greedy
/// look-ahead adds the reward of each candidate step, so a model plans as trained only
/// with the same reward (for the predictor, its `reward_model.safetensors`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "snake_case")]
pub enum TrainingReward {
    /// CrowdNav's scalar reward.
    Crowdnav,
    /// A weighted sum of the reward vector (`[reward] weights` syntax).
    Weighted {
        /// The weights, e.g. `collision=1,discomfort=2,goal=1`.
        weights: String,
    },
    /// The learned reward predictor, saved beside the model.
    Predictor,
}

/// How a network was trained, as far as using it needs to know.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainedWith {
    /// The robot's kinematics (the action set).
    pub kinematics: Kinematics,
    /// The discount of the look-ahead's next-state value.
    pub gamma: f64,
    /// The reward of the look-ahead.
    pub reward: TrainingReward,
    /// For [`TrainingReward::Predictor`]: the [fingerprint] of the reward model the
    /// weights were trained with (the `reward_model.safetensors` saved beside them).
    ///
    /// [fingerprint]: crate::reward_predictor::RewardPredictor::fingerprint
    pub reward_model: Option<String>,
}

/// Writes network weights alone (PyTorch names), with the family and [`TrainedWith`] in
/// the metadata (schema [`MODEL_SCHEMA`]), so a model is only used as it was trained.
pub fn save_model(
    path: &Path,
    net: &ValueNetwork,
    trained: &TrainedWith,
) -> Result<(), TensorFileError> {
    let mut f = TensorFile::default();
    f.insert_params("", &net.params);
    write_metadata(&mut f, net.kind(), trained);
    f.save(path)
}

/// The schema's entries for a network of `family` trained as `trained`.
fn write_metadata(f: &mut TensorFile, family: NetKind, trained: &TrainedWith) {
    let mut put = |k: &str, v: String| {
        f.metadata.insert(k.to_string(), v);
    };
    put("schema", MODEL_SCHEMA.into());
    put("family", family.name().into());
    put("kinematics", trained.kinematics.name().into());
    put("multiagent", family.multiagent().to_string());
    put("gamma", trained.gamma.to_string());
    match &trained.reward {
        TrainingReward::Crowdnav => put("reward", "crowdnav".into()),
        TrainingReward::Weighted { weights } => {
            put("reward", "weighted".into());
            put("reward_weights", weights.clone());
        }
        TrainingReward::Predictor => put("reward", "predictor".into()),
    }
    if let Some(fp) = &trained.reward_model {
        put("reward_model", fp.clone());
    }
}

/// A model file as [`save_model`] wrote it.
#[derive(Clone, Debug)]
pub struct SavedModel {
    /// The value network.
    pub net: ValueNetwork,
    /// The training discount; `None` for files written before it was recorded (every
    /// such model in this project was trained with CrowdNav's 0.9).
    pub gamma: Option<f64>,
    /// The training reward; `None` for files written before it was recorded.
    pub reward: Option<TrainingReward>,
    /// The fingerprint of the reward model it was trained with (predictor runs); `None`
    /// for other rewards and for files written before it was recorded.
    pub reward_model: Option<String>,
}

/// Loads weights saved by [`save_model`]; `expected` (if given) must match the file's family.
pub fn load_model(path: &Path, expected: Option<NetKind>) -> Result<ValueNetwork, CheckpointError> {
    load_saved_model(path, expected).map(|m| m.net)
}

/// [`load_model`] with what the file records of the training (discount, reward).
pub fn load_saved_model(
    path: &Path,
    expected: Option<NetKind>,
) -> Result<SavedModel, CheckpointError> {
    let p = path.display().to_string();
    let f = TensorFile::load(path)?;
    match f.metadata.get("schema") {
        Some(s) if s == MODEL_SCHEMA => read_schema(&f, &p, expected),
        Some(s) => Err(CheckpointError::Metadata {
            path: p,
            message: format!(
                "schema {s:?}: this build reads {MODEL_SCHEMA:?} (and older files without a \
                 schema entry); a newer socnav wrote it"
            ),
        }),
        None => read_legacy(&f, &p, expected),
    }
}

/// The family check shared by both readers.
fn check_family(kind: NetKind, expected: Option<NetKind>) -> Result<(), String> {
    match expected {
        Some(e) if e != kind => Err(format!(
            "the file holds a {} network, but --policy {} was asked for",
            kind.name(),
            e.name()
        )),
        _ => Ok(()),
    }
}

/// A 16-hex-digit reward-model fingerprint, or the error naming it.
fn fingerprint(s: &str) -> Result<String, String> {
    if s.len() == 16 && s.bytes().all(|b| b.is_ascii_hexdigit()) {
        Ok(s.to_string())
    } else {
        Err(format!(
            "reward_model must be a fingerprint of 16 hex digits, got {s:?}"
        ))
    }
}

/// A training discount in (0, 1], or the error naming it.
fn gamma_of(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(g) if g > 0.0 && g <= 1.0 => Ok(g),
        _ => Err(format!("gamma must be a number in (0, 1], got {s:?}")),
    }
}

/// Reads a file in [`MODEL_SCHEMA`].
fn read_schema(
    f: &TensorFile,
    p: &str,
    expected: Option<NetKind>,
) -> Result<SavedModel, CheckpointError> {
    let meta = |message: String| CheckpointError::Metadata {
        path: p.to_string(),
        message,
    };
    let get = |k: &str| {
        f.metadata
            .get(k)
            .map(String::as_str)
            .ok_or_else(|| meta(format!("no `{k}` entry (schema {MODEL_SCHEMA})")))
    };
    let kind: NetKind = get("family")?
        .parse()
        .map_err(|e| meta(format!("family: {e}")))?;
    check_family(kind, expected).map_err(&meta)?;
    let kinematics: Kinematics = get("kinematics")?
        .parse()
        .map_err(|e| meta(format!("kinematics: {e}")))?;
    let multiagent = get("multiagent")?;
    if multiagent != kind.multiagent().to_string() {
        return Err(meta(format!(
            "multiagent = {multiagent:?}, but a {} network is trained {}",
            kind.name(),
            if kind.multiagent() {
                "against a crowd (true)"
            } else {
                "against one human (false)"
            }
        )));
    }
    let gamma = gamma_of(get("gamma")?).map_err(&meta)?;
    let reward = match get("reward")? {
        "crowdnav" => TrainingReward::Crowdnav,
        "weighted" => TrainingReward::Weighted {
            weights: get("reward_weights")?.to_string(),
        },
        "predictor" => TrainingReward::Predictor,
        other => {
            return Err(meta(format!(
                "reward {other:?}: allowed crowdnav, weighted, predictor"
            )));
        }
    };
    let reward_model = f
        .metadata
        .get("reward_model")
        .map(|s| fingerprint(s))
        .transpose()
        .map_err(&meta)?;
    let mut net = ValueNetwork::new(kind, kinematics, 0);
    f.read_params("", &mut net.params, p)?;
    Ok(SavedModel {
        net,
        gamma: Some(gamma),
        reward: Some(reward),
        reward_model,
    })
}

/// Rewrites the model file at `path` in [`MODEL_SCHEMA`], tensors untouched. A file
/// that does not record its gamma or reward was trained with CrowdNav's 0.9 and, unless
/// `reward` says otherwise, CrowdNav's reward (true of every model committed here before
/// the schema). For a SARL_f file give its `reward_model`: its fingerprint is recorded (and
/// the reward becomes the predictor), so evaluation refuses any other reward model.
/// Returns `false` (and writes nothing) when the file is in the schema already.
pub fn upgrade_model_file(
    path: &Path,
    reward: Option<TrainingReward>,
    reward_model: Option<&Path>,
) -> Result<bool, CheckpointError> {
    let mut f = TensorFile::load(path)?;
    if f.metadata.get("schema").map(String::as_str) == Some(MODEL_SCHEMA) {
        return Ok(false);
    }
    let saved = load_saved_model(path, None)?;
    let refuse = |message: String| CheckpointError::Metadata {
        path: path.display().to_string(),
        message,
    };
    // The fingerprint of the paired reward model, so that evaluation can check the pairing
    // (files written before the fingerprint was recorded cannot be checked otherwise).
    let paired = match reward_model {
        Some(r) => Some(
            crate::reward_predictor::RewardPredictor::load_model(r)
                .map_err(|e| refuse(format!("reward model: {e}")))?
                .fingerprint(),
        ),
        None => None,
    };
    let reward_model = match (saved.reward_model, paired) {
        (Some(recorded), Some(given)) if recorded != given => {
            return Err(refuse(format!(
                "the file records reward model {recorded}, the one given is {given}"
            )));
        }
        (recorded, given) => recorded.or(given),
    };
    let reward = match reward {
        None if reward_model.is_some() => Some(TrainingReward::Predictor),
        r => r,
    };
    let trained = TrainedWith {
        kinematics: saved.net.encoding().kinematics,
        gamma: saved.gamma.unwrap_or(CROWDNAV_GAMMA),
        reward: match (saved.reward, reward) {
            (Some(recorded), Some(given)) if recorded != given => {
                return Err(refuse(format!(
                    "the file records reward {recorded:?}, not the {given:?} given"
                )));
            }
            (Some(r), _) | (None, Some(r)) => r,
            (None, None) => TrainingReward::Crowdnav,
        },
        reward_model,
    };
    if trained.reward_model.is_some() && trained.reward != TrainingReward::Predictor {
        return Err(refuse(format!(
            "a reward model was given, but the file was trained on {:?}",
            trained.reward
        )));
    }
    f.metadata.clear();
    write_metadata(&mut f, saved.net.kind(), &trained);
    f.save(path)?;
    Ok(true)
}

/// Reads a file written before the schema: `policy`, and JSON-quoted `kinematics` and
/// `reward` entries (every model committed before issue 24).
fn read_legacy(
    f: &TensorFile,
    p: &str,
    expected: Option<NetKind>,
) -> Result<SavedModel, CheckpointError> {
    let meta = |message: String| CheckpointError::Metadata {
        path: p.to_string(),
        message,
    };
    let kind: NetKind = f
        .metadata
        .get("policy")
        .map(|s| serde_json::from_value(serde_json::Value::String(s.clone())))
        .ok_or_else(|| meta("no `policy` entry: not a socnav model file".into()))?
        .map_err(|e| meta(format!("unknown policy: {e}")))?;
    check_family(kind, expected).map_err(meta)?;
    let kinematics: Kinematics = f
        .metadata
        .get("kinematics")
        .map(|s| serde_json::from_str(s))
        .transpose()
        .map_err(|e| meta(format!("bad kinematics: {e}")))?
        .unwrap_or(Kinematics::Holonomic);
    let gamma = f
        .metadata
        .get("gamma")
        .map(|s| gamma_of(s))
        .transpose()
        .map_err(meta)?;
    let reward: Option<TrainingReward> = f
        .metadata
        .get("reward")
        .map(|s| serde_json::from_str(s))
        .transpose()
        .map_err(|e| meta(format!("bad reward: {e}")))?;
    let reward_model = f
        .metadata
        .get("reward_model")
        .map(|s| fingerprint(s))
        .transpose()
        .map_err(meta)?;
    let mut net = ValueNetwork::new(kind, kinematics, 0);
    f.read_params("", &mut net.params, p)?;
    Ok(SavedModel {
        net,
        gamma,
        reward,
        reward_model,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> std::path::PathBuf {
        let d =
            std::env::temp_dir().join(format!("socnav-model-file-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn trained(reward: TrainingReward, reward_model: Option<&str>) -> TrainedWith {
        TrainedWith {
            kinematics: Kinematics::Unicycle,
            gamma: 0.95,
            reward,
            reward_model: reward_model.map(str::to_string),
        }
    }

    #[test]
    fn a_saved_model_records_the_schema_in_plain_strings_and_loads_back_as_trained() {
        let d = dir("round");
        for (kind, reward, fp) in [
            (NetKind::Cadrl, TrainingReward::Crowdnav, None),
            (
                NetKind::LstmRl,
                TrainingReward::Weighted {
                    weights: "collision=1,goal=2".into(),
                },
                None,
            ),
            (
                NetKind::Sarl,
                TrainingReward::Predictor,
                Some("0123456789abcdef"),
            ),
        ] {
            let path = d.join(format!("{}.safetensors", kind.name()));
            let net = ValueNetwork::new(kind, Kinematics::Unicycle, 7);
            save_model(&path, &net, &trained(reward.clone(), fp)).unwrap();
            let f = TensorFile::load(&path).unwrap();
            assert_eq!(f.metadata["schema"], MODEL_SCHEMA);
            assert_eq!(f.metadata["family"], kind.name());
            assert_eq!(f.metadata["kinematics"], "unicycle");
            assert_eq!(f.metadata["multiagent"], kind.multiagent().to_string());
            assert!(
                f.metadata.values().all(|v| !v.contains('"')),
                "{:?}",
                f.metadata
            );
            let back = load_saved_model(&path, Some(kind)).unwrap();
            assert_eq!(back.net.params, net.params);
            assert_eq!(
                (back.gamma, back.reward, back.reward_model.as_deref()),
                (Some(0.95), Some(reward), fp)
            );
            let e = load_saved_model(&path, Some(NetKind::LmSarl))
                .unwrap_err()
                .to_string();
            assert!(e.contains("--policy lm_sarl"), "{e}");
        }
        std::fs::remove_dir_all(d).ok();
    }

    #[test]
    fn bad_schema_entries_are_refused_naming_the_entry() {
        let d = dir("bad");
        let path = d.join("m.safetensors");
        let net = ValueNetwork::new(NetKind::Sarl, Kinematics::Holonomic, 1);
        save_model(&path, &net, &trained(TrainingReward::Crowdnav, None)).unwrap();
        let good = TensorFile::load(&path).unwrap();
        for (key, value, says) in [
            ("schema", "socnav-model/9", "schema \"socnav-model/9\""),
            ("family", "transformer", "family"),
            ("kinematics", "legs", "kinematics"),
            ("multiagent", "false", "multiagent"),
            ("gamma", "1.5", "gamma must be"),
            ("reward", "vibes", "allowed crowdnav, weighted, predictor"),
            ("reward_model", "xyz", "16 hex digits"),
        ] {
            let mut f = good.clone();
            f.metadata.insert(key.into(), value.into());
            f.save(&path).unwrap();
            let e = load_saved_model(&path, None).unwrap_err().to_string();
            assert!(e.contains(says), "{key}: {e}");
        }
        std::fs::remove_dir_all(d).ok();
    }

    #[test]
    fn upgrading_a_legacy_file_keeps_its_tensors_and_what_it_recorded() {
        let d = dir("upgrade");
        let path = d.join("old.safetensors");
        let net = ValueNetwork::new(NetKind::LstmRl, Kinematics::Holonomic, 2);
        // A file as written before the schema: `policy` and a JSON-quoted kinematics.
        let mut f = TensorFile::default();
        f.insert_params("", &net.params);
        f.metadata.insert("policy".into(), "lstm_rl".into());
        f.metadata
            .insert("kinematics".into(), "\"holonomic\"".into());
        f.save(&path).unwrap();
        let before = load_saved_model(&path, None).unwrap();
        assert_eq!((before.gamma, before.reward.clone()), (None, None));
        assert!(upgrade_model_file(&path, None, None).unwrap());
        assert!(
            !upgrade_model_file(&path, None, None).unwrap(),
            "already in the schema"
        );
        let after = load_saved_model(&path, Some(NetKind::LstmRl)).unwrap();
        assert_eq!(after.net.params, before.net.params);
        assert_eq!(
            (after.gamma, after.reward),
            (Some(0.9), Some(TrainingReward::Crowdnav))
        );
        assert_eq!(TensorFile::load(&path).unwrap().tensors, f.tensors);
        std::fs::remove_dir_all(d).ok();
    }
}
