//! Run state on disk: `checkpoint.safetensors` holds everything a killed run needs to
//! continue bit for bit (weights, target weights, momentum buffers, the replay memory and
//! its sampling permutation, generator states, case counters, progress), and
//! `model.safetensors` the weights alone (what `socnav eval --model` loads). Both are
//! written atomically; nothing in them executes code on load.

use crate::learner::Learner;
use crate::memory::{ReplayMemory, Sample};
use crate::network::NetKind;
use serde::{Deserialize, Serialize};
use socnav_nn::{Matrix, SplitMix64, TensorFile, TensorFileError};
use socnav_sim::Kinematics;
use std::path::Path;

/// Where training stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Imitation learning not finished (a resume goes on after the last finished epoch, or
    /// restarts it when the demonstrations were not stored yet).
    Imitation,
    /// RL episodes.
    Rl,
    /// RL done; final test pending or done.
    Done,
}

/// Progress and generator states, stored as JSON metadata.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// Format version.
    pub version: u32,
    /// Network family.
    pub policy: NetKind,
    /// Robot kinematics the network was built for.
    pub kinematics: Kinematics,
    /// Name of the training reward source (checkpoints written before it was recorded
    /// trained on CrowdNav's reward).
    #[serde(default = "crowdnav_reward_name")]
    pub reward: String,
    /// Stage.
    pub stage: Stage,
    /// RL episodes completed.
    pub episode: usize,
    /// Batch-sampling generator state (decimal string: JSON numbers lose u64 precision).
    pub rng_state: String,
    /// Environment case counters (train, val, test).
    pub env_counters: [u64; 3],
    /// Replay ring write position.
    pub memory_position: usize,
    /// Whether the optimiser has taken a step (momentum initialised).
    pub optim_started: bool,
    /// Current learning rate.
    pub learning_rate: f32,
    /// Bytes of `train.csv` written when the checkpoint was taken.
    pub csv_bytes: u64,
    /// Bytes of `train.log` written when the checkpoint was taken.
    pub log_bytes: u64,
    /// The reward predictor's state file of this checkpoint (predictor runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predictor_file: Option<String>,
    /// Bytes of `predictor.csv` written when the checkpoint was taken.
    #[serde(default)]
    pub predictor_csv_bytes: u64,
    /// The run this checkpoint belongs to (absent in checkpoints written before it was
    /// recorded); a resume refuses a directory that does not match it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identity: Option<crate::run_guard::RunIdentity>,
    /// In [`Stage::Imitation`]: the demonstrations are stored and this many imitation
    /// epochs are done (absent: imitation restarts from its first demonstration).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imitation_epoch: Option<usize>,
}

pub use crate::checkpoint_error::CheckpointError;

const META_KEY: &str = "socnav_checkpoint";

fn crowdnav_reward_name() -> String {
    "crowdnav".into()
}

/// Writes the checkpoint atomically.
pub fn save(path: &Path, learner: &Learner, progress: &Progress) -> Result<(), TensorFileError> {
    let mut f = TensorFile::default();
    f.insert_params("model.", &learner.net.params);
    f.insert_params("target.", &learner.target.params);
    let (velocity, _) = learner.sgd.state();
    for (id, v) in learner.net.params.ids().zip(velocity) {
        f.insert(
            &format!("optim.{}", learner.net.params.name(id)),
            learner.net.params.shape(id),
            v.data.clone(),
        );
    }
    let m = &learner.memory;
    let rows: Vec<f32> = m
        .items()
        .iter()
        .flat_map(|s| s.rows.iter().copied())
        .collect();
    let n = m.len();
    f.insert("memory.rows", vec![rows.len()], rows);
    f.insert(
        "memory.humans",
        vec![n],
        m.items().iter().map(|s| s.humans as f32).collect(),
    );
    f.insert(
        "memory.values",
        vec![n],
        m.items().iter().map(|s| s.value).collect(),
    );
    f.insert(
        "memory.permutation",
        vec![n],
        m.permutation().iter().map(|&i| i as f32).collect(),
    );
    f.metadata.insert(
        META_KEY.into(),
        serde_json::to_string(progress).expect("progress serialises"),
    );
    f.save(path)
}

/// Reads a checkpoint into a learner built for the same network and memory layout.
/// `reward` is the name of the run's training reward; it must match the checkpoint's.
pub fn load(path: &Path, learner: &mut Learner, reward: &str) -> Result<Progress, CheckpointError> {
    let p = path.display().to_string();
    let f = TensorFile::load(path)?;
    let meta = |message: String| CheckpointError::Metadata {
        path: p.clone(),
        message,
    };
    let text = f
        .metadata
        .get(META_KEY)
        .ok_or_else(|| meta(format!("no `{META_KEY}` entry (not a socnav checkpoint)")))?;
    let progress: Progress = serde_json::from_str(text).map_err(|e| meta(e.to_string()))?;
    if progress.kinematics != learner.net.encoding().kinematics {
        return Err(meta(format!(
            "written for a {:?} robot, this run's robot is {:?}",
            progress.kinematics,
            learner.net.encoding().kinematics
        )));
    }
    if progress.reward != reward {
        return Err(meta(format!(
            "written with training reward `{}`, this run uses `{reward}`",
            progress.reward
        )));
    }
    if progress.policy != learner.net.kind() {
        return Err(meta(format!(
            "written for policy {}, this run trains {}",
            progress.policy.name(),
            learner.net.kind().name()
        )));
    }
    f.read_params("model.", &mut learner.net.params, &p)?;
    f.read_params("target.", &mut learner.target.params, &p)?;
    let mut velocity = Vec::new();
    for id in learner.net.params.ids() {
        let m = learner.net.params.get(id);
        let name = format!("optim.{}", learner.net.params.name(id));
        velocity.push(Matrix::from_vec(
            m.rows,
            m.cols,
            f.get(&name, m.len(), &p)?.to_vec(),
        ));
    }
    learner
        .sgd
        .restore(velocity, progress.optim_started)
        .map_err(meta)?;
    learner.sgd.lr = progress.learning_rate;

    let humans = &f
        .tensors
        .get("memory.humans")
        .ok_or_else(|| meta("memory.humans missing".into()))?
        .1;
    let n = humans.len();
    let width = learner.memory.width();
    // Validate before indexing anything: counts are whole numbers >= 1, the permutation
    // covers 0..n exactly once, and the ring position agrees with the fill level.
    if let Some(bad) = humans
        .iter()
        .find(|h| !(h.is_finite() && **h >= 1.0 && h.fract() == 0.0 && **h <= 1e6))
    {
        return Err(meta(format!(
            "memory.humans holds {bad}, expected whole numbers in 1..=1000000"
        )));
    }
    if n > learner.memory.capacity() {
        return Err(meta(format!(
            "{n} stored samples exceed this run's capacity {}",
            learner.memory.capacity()
        )));
    }
    let total = humans
        .iter()
        .try_fold(0usize, |acc, &h| acc.checked_add(h as usize));
    let total = total
        .and_then(|t| t.checked_mul(width))
        .ok_or_else(|| meta("memory size overflows".into()))?;
    let rows = f.get("memory.rows", total, &p)?;
    let values = f.get("memory.values", n, &p)?;
    let perm = f.get("memory.permutation", n, &p)?;
    let mut seen = vec![false; n];
    for &i in perm {
        let ok =
            i.is_finite() && i >= 0.0 && i.fract() == 0.0 && (i as usize) < n && !seen[i as usize];
        if !ok {
            return Err(meta(
                "memory.permutation is not a permutation of the stored samples".into(),
            ));
        }
        seen[i as usize] = true;
    }
    let capacity = learner.memory.capacity();
    let expected_position = if n < capacity {
        n
    } else {
        progress.memory_position
    };
    if progress.memory_position >= capacity.max(1)
        || progress.memory_position != expected_position % capacity.max(1)
    {
        return Err(meta(format!(
            "memory position {} does not fit {n} samples in a ring of {capacity}",
            progress.memory_position
        )));
    }
    let mut items = Vec::with_capacity(n);
    let mut at = 0;
    for (h, v) in humans.iter().zip(values) {
        let len = *h as usize * width;
        items.push(Sample {
            rows: rows[at..at + len].to_vec(),
            humans: *h as usize,
            value: *v,
        });
        at += len;
    }
    learner.memory = ReplayMemory::restore(
        learner.memory.capacity(),
        width,
        items,
        progress.memory_position,
        perm.iter().map(|&i| i as u32).collect(),
    );
    let state: u64 = progress
        .rng_state
        .parse()
        .map_err(|_| meta("rng_state is not an integer".into()))?;
    learner.rng = SplitMix64::new(state);
    Ok(progress)
}

// The model file's schema lives in `model_file`; re-exported here for the callers that
// know it as part of the run's state on disk.
pub use crate::model_file::{
    SavedModel, TrainedWith, TrainingReward, load_model, load_saved_model, save_model,
};
