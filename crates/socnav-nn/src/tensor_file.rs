//! safetensors files: named f32 tensors plus string metadata, written atomically
//! (temp file + rename) and read with clear errors. Network weights use PyTorch's
//! `state_dict` names and shapes, so a CrowdNav model maps one to one.

use crate::params::ParamSet;
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// The one safetensors metadata entry socnav writes (JSON of [`TensorFile::metadata`]).
const META_KEY: &str = "socnav";

/// A file that cannot be read or does not fit.
#[derive(Debug, thiserror::Error)]
pub enum TensorFileError {
    /// I/O failure.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// Not a valid safetensors file (truncated, corrupt header, ...).
    #[error("{path}: not a valid safetensors file: {message}")]
    Corrupt {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A tensor is missing, has the wrong dtype or the wrong shape.
    #[error("{path}: tensor `{name}`: {problem}")]
    Mismatch {
        /// The file.
        path: String,
        /// Tensor name.
        name: String,
        /// Expected vs found.
        problem: String,
    },
}

/// An in-memory safetensors file of f32 tensors.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TensorFile {
    /// Tensors by name: shape and row-major data.
    pub tensors: BTreeMap<String, (Vec<usize>, Vec<f32>)>,
    /// String metadata (`__metadata__`).
    pub metadata: BTreeMap<String, String>,
}

impl TensorFile {
    /// Adds a tensor.
    pub fn insert(&mut self, name: &str, shape: Vec<usize>, data: Vec<f32>) {
        debug_assert_eq!(shape.iter().product::<usize>(), data.len());
        self.tensors.insert(name.to_string(), (shape, data));
    }

    /// Adds every parameter under `prefix` (e.g. `""` for plain weights, `"target."`).
    pub fn insert_params(&mut self, prefix: &str, params: &ParamSet) {
        for id in params.ids() {
            let name = format!("{prefix}{}", params.name(id));
            self.insert(&name, params.shape(id), params.get(id).data.clone());
        }
    }

    /// Reads parameters saved by [`TensorFile::insert_params`] into `params` (same names
    /// and shapes required, every value finite; extra tensors are ignored). `path` is for
    /// error messages. A NaN or infinite weight (a diverged training) is refused here:
    /// loaded, it would make every value NaN, and a greedy policy would then silently take
    /// its first action forever.
    pub fn read_params(
        &self,
        prefix: &str,
        params: &mut ParamSet,
        path: &str,
    ) -> Result<(), TensorFileError> {
        for id in params.ids() {
            let name = format!("{prefix}{}", params.name(id));
            let (shape, data) =
                self.tensors
                    .get(&name)
                    .ok_or_else(|| TensorFileError::Mismatch {
                        path: path.to_string(),
                        name: name.clone(),
                        problem: "missing (the file was written for a different network)".into(),
                    })?;
            let want = params.shape(id);
            if *shape != want {
                return Err(TensorFileError::Mismatch {
                    path: path.to_string(),
                    name,
                    problem: format!("shape {shape:?} in the file, the network expects {want:?}"),
                });
            }
            if let Some(i) = data.iter().position(|v| !v.is_finite()) {
                return Err(TensorFileError::Mismatch {
                    path: path.to_string(),
                    name,
                    problem: format!(
                        "value {} at index {i} is not finite (a diverged training?); \
                         allowed finite weights",
                        data[i]
                    ),
                });
            }
            params.get_mut(id).data.copy_from_slice(data);
        }
        Ok(())
    }

    /// The tensor `name` with the expected number of values.
    pub fn get(&self, name: &str, len: usize, path: &str) -> Result<&[f32], TensorFileError> {
        match self.tensors.get(name) {
            Some((_, d)) if d.len() == len => Ok(d),
            Some((_, d)) => Err(TensorFileError::Mismatch {
                path: path.to_string(),
                name: name.to_string(),
                problem: format!("{} values, expected {len}", d.len()),
            }),
            None => Err(TensorFileError::Mismatch {
                path: path.to_string(),
                name: name.to_string(),
                problem: "missing".into(),
            }),
        }
    }

    /// Serialises to safetensors bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let bytes: Vec<(String, Vec<usize>, Vec<u8>)> = self
            .tensors
            .iter()
            .map(|(n, (s, d))| {
                (
                    n.clone(),
                    s.clone(),
                    d.iter().flat_map(|v| v.to_le_bytes()).collect(),
                )
            })
            .collect();
        let views: Vec<(String, TensorView<'_>)> = bytes
            .iter()
            .map(|(n, s, b)| {
                (
                    n.clone(),
                    TensorView::new(Dtype::F32, s.clone(), b).expect("shape matches data"),
                )
            })
            .collect();
        // All metadata goes into one entry holding ordered JSON: safetensors writes its
        // metadata map in hash order, so several entries would make identical files differ.
        let packed = serde_json::to_string(&self.metadata).expect("string map serialises");
        let meta: HashMap<String, String> = [(META_KEY.to_string(), packed)].into_iter().collect();
        safetensors::tensor::serialize(views, Some(meta)).expect("f32 tensors serialise")
    }

    /// Parses safetensors bytes (f32 tensors only).
    pub fn from_bytes(bytes: &[u8], path: &str) -> Result<Self, TensorFileError> {
        let corrupt = |message: String| TensorFileError::Corrupt {
            path: path.to_string(),
            message,
        };
        let st = SafeTensors::deserialize(bytes).map_err(|e| corrupt(e.to_string()))?;
        let (_, meta) = SafeTensors::read_metadata(bytes).map_err(|e| corrupt(e.to_string()))?;
        let mut file = TensorFile::default();
        if let Some(m) = meta.metadata() {
            match m.get(META_KEY) {
                Some(packed) => {
                    file.metadata = serde_json::from_str(packed)
                        .map_err(|e| corrupt(format!("metadata entry `{META_KEY}`: {e}")))?;
                }
                None => file.metadata = m.iter().map(|(k, v)| (k.clone(), v.clone())).collect(),
            }
        }
        for (name, view) in st.tensors() {
            if view.dtype() != Dtype::F32 {
                return Err(TensorFileError::Mismatch {
                    path: path.to_string(),
                    name,
                    problem: format!("dtype {:?}, expected F32", view.dtype()),
                });
            }
            let data: Vec<f32> = view
                .data()
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect();
            file.tensors.insert(name, (view.shape().to_vec(), data));
        }
        Ok(file)
    }

    /// Writes the file atomically: a temporary file in the same folder, synced, then renamed.
    pub fn save(&self, path: &Path) -> Result<(), TensorFileError> {
        let p = path.display().to_string();
        let io = |source| TensorFileError::Io {
            path: p.clone(),
            source,
        };
        let bytes = self.to_bytes();
        socnav_records::write_atomic(path, |w| w.write_all(&bytes)).map_err(io)
    }

    /// Reads a file.
    pub fn load(path: &Path) -> Result<Self, TensorFileError> {
        let p = path.display().to_string();
        let io = |source| TensorFileError::Io {
            path: p.clone(),
            source,
        };
        // A regular file only: a device or a pipe (`/dev/zero`) would be read forever.
        let bytes = socnav_records::read_regular(path, u64::MAX).map_err(io)?;
        Self::from_bytes(&bytes, &p)
    }
}
