//! The small MLP both controllers use (ReLU hidden layers, linear output), with batched
//! inference, one regression step on a batch, and safetensors save/load carrying the
//! controller's settings as metadata.

use crate::error::LearnError;
use socnav_nn::Adam;
use socnav_nn::{Matrix, Mlp, ParamSet, SplitMix64, Tape, TensorFile};
use std::collections::BTreeMap;
use std::path::Path;

/// One network of a model file with its metadata (the controller's settings).
pub type Member = (Net, BTreeMap<String, String>);

/// A network to write with its metadata ([`Net::save_members`]).
pub type MemberRef<'a> = (&'a Net, BTreeMap<String, String>);

/// An MLP and its parameters.
#[derive(Clone, Debug)]
pub struct Net {
    /// The weights (names `mlp.0.weight`, `mlp.0.bias`, `mlp.2.weight`, ...).
    pub params: ParamSet,
    mlp: Mlp,
    /// Input width.
    pub input: usize,
    /// Hidden widths.
    pub hidden: Vec<usize>,
    /// Output width.
    pub output: usize,
}

impl Net {
    /// A freshly initialised network (PyTorch's Linear initialisation from `seed`).
    pub fn new(input: usize, hidden: &[usize], output: usize, seed: u64) -> Self {
        let mut params = ParamSet::new();
        let mut dims = hidden.to_vec();
        dims.push(output);
        let mut rng = SplitMix64::new(seed);
        let mlp = Mlp::new(&mut params, "mlp", input, &dims, false, &mut rng);
        Self {
            params,
            mlp,
            input,
            hidden: hidden.to_vec(),
            output,
        }
    }

    /// Outputs for `rows` inputs laid out row-major in `x`.
    pub fn forward(&self, x: &[f32], rows: usize) -> Vec<f32> {
        let mut tape = Tape::new(&self.params);
        let v = tape.input(Matrix::from_vec(rows, self.input, x.to_vec()));
        let out = self.mlp.forward(&mut tape, v);
        tape.value(out).data.clone()
    }

    /// One Adam step on the squared error between outputs and `target` (same layout as
    /// the outputs), summed and divided by `denom`; returns that loss.
    pub fn fit_step(
        &mut self,
        x: &[f32],
        rows: usize,
        target: Vec<f32>,
        denom: f32,
        adam: &mut Adam,
    ) -> f32 {
        let mut grads = self.params.zeros_like();
        let loss = {
            let mut tape = Tape::new(&self.params);
            let v = tape.input(Matrix::from_vec(rows, self.input, x.to_vec()));
            let out = self.mlp.forward(&mut tape, v);
            let loss = tape.sse_over(out, target, denom);
            let value = tape.value(loss).data[0];
            tape.backward(loss, &mut grads);
            value
        };
        adam.step(&mut self.params, &grads);
        loss
    }

    /// Writes weights and `metadata` (plus the layer sizes) atomically.
    pub fn save(&self, path: &Path, metadata: BTreeMap<String, String>) -> Result<(), LearnError> {
        Self::save_members(path, &[(self, metadata)])
    }

    /// Writes several networks into one file (an ensemble), atomically: member k's tensors
    /// under the prefix `m{k}.`, their count as `members`. Members that share sizes and
    /// metadata keep one set of keys; otherwise each member's keys (sizes included) are
    /// written under its prefix too. One network is written as by [`Net::save`] (no
    /// prefix, no count), so single-model files stay as they were.
    pub fn save_members(path: &Path, members: &[MemberRef]) -> Result<(), LearnError> {
        let Some((first, first_meta)) = members.first() else {
            return Err(LearnError::Config {
                field: "members",
                value: "0".into(),
                allowed: "at least one network",
            });
        };
        let sizes = |n: &Net, prefix: &str, meta: &mut BTreeMap<String, String>| {
            meta.insert(format!("{prefix}input"), n.input.to_string());
            meta.insert(
                format!("{prefix}hidden"),
                serde_json::to_string(&n.hidden).unwrap_or_default(),
            );
            meta.insert(format!("{prefix}output"), n.output.to_string());
        };
        let shared = members.iter().all(|(n, m)| {
            (n.input, &n.hidden, n.output) == (first.input, &first.hidden, first.output)
                && m == first_meta
        });
        let mut f = TensorFile::default();
        let mut metadata = BTreeMap::new();
        if members.len() == 1 {
            f.insert_params("", &first.params);
        } else {
            for (k, (n, _)) in members.iter().enumerate() {
                f.insert_params(&format!("m{k}."), &n.params);
            }
            metadata.insert("members".into(), members.len().to_string());
        }
        if shared {
            metadata.extend(first_meta.clone());
            sizes(first, "", &mut metadata);
        } else {
            for (k, (n, m)) in members.iter().enumerate() {
                let prefix = format!("m{k}.");
                for (key, value) in m {
                    metadata.insert(format!("{prefix}{key}"), value.clone());
                }
                sizes(n, &prefix, &mut metadata);
            }
        }
        f.metadata = metadata;
        f.save(path)?;
        Ok(())
    }

    /// Reads a network saved by [`Net::save`]; returns it with the file's metadata. An
    /// ensemble file is an error that says so.
    pub fn load(path: &Path) -> Result<(Self, BTreeMap<String, String>), LearnError> {
        let mut members = Self::load_members(path)?;
        if members.len() > 1 {
            return Err(LearnError::Metadata {
                path: path.display().to_string(),
                field: "members",
                problem: format!(
                    "an ensemble of {} networks; load it as an ensemble (SlEnsemble::load)",
                    members.len()
                ),
            });
        }
        Ok(members.remove(0))
    }

    /// Reads the networks of a file written by [`Net::save_members`] (or [`Net::save`]:
    /// one), each with its metadata (the shared keys, overridden by its own).
    pub fn load_members(path: &Path) -> Result<Vec<Member>, LearnError> {
        let p = path.display().to_string();
        let f = TensorFile::load(path)?;
        let bad = |field: &'static str, e: String| LearnError::Metadata {
            path: p.clone(),
            field,
            problem: e,
        };
        let count = match f.metadata.get("members") {
            None => 1,
            Some(k) => k
                .parse::<usize>()
                .ok()
                .filter(|k| (2..=64).contains(k))
                .ok_or_else(|| bad("members", format!("`{k}`: allowed 2..=64")))?,
        };
        let is_member_key = |key: &str| {
            key.strip_prefix('m')
                .and_then(|r| r.split_once('.'))
                .is_some_and(|(k, _)| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
        };
        let shared: BTreeMap<String, String> = f
            .metadata
            .iter()
            .filter(|(key, _)| !is_member_key(key))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        let mut members = Vec::with_capacity(count);
        for k in 0..count {
            let prefix = if count == 1 {
                String::new()
            } else {
                format!("m{k}.")
            };
            let mut meta = shared.clone();
            if count > 1 {
                for (key, value) in &f.metadata {
                    if let Some(own) = key.strip_prefix(&prefix) {
                        meta.insert(own.to_string(), value.clone());
                    }
                }
            }
            let get = |field: &'static str| -> Result<&String, LearnError> {
                meta.get(field).ok_or_else(|| LearnError::Metadata {
                    path: p.clone(),
                    field,
                    problem: "missing (not a socnav goal-seeking model?)".into(),
                })
            };
            let input: usize = get("input")?
                .parse()
                .map_err(|e: std::num::ParseIntError| bad("input", e.to_string()))?;
            let output: usize = get("output")?
                .parse()
                .map_err(|e: std::num::ParseIntError| bad("output", e.to_string()))?;
            let hidden: Vec<usize> =
                serde_json::from_str(get("hidden")?).map_err(|e| bad("hidden", e.to_string()))?;
            if input == 0
                || output == 0
                || input > 1024
                || output > 1024
                || hidden.len() > 8
                || hidden.iter().any(|&h| h == 0 || h > 4096)
            {
                return Err(bad(
                    "hidden",
                    format!(
                        "layer sizes {input} -> {hidden:?} -> {output}: allowed 1..=1024 in/out, up to 8 hidden layers of 1..=4096"
                    ),
                ));
            }
            let mut net = Net::new(input, &hidden, output, 0);
            f.read_params(&prefix, &mut net.params, &p)?;
            members.push((net, meta));
        }
        Ok(members)
    }
}
