//! The reward-model file (`reward_model.safetensors`): the fitted predictor's weights with
//! the order, tolerances, layer sizes, kinematics and calibration as metadata, written for
//! inference and read back with every field checked.

use crate::network::SarlSizes;
use crate::reward_calibration::{Calibration, REWARD_CLIP, anchors_from_json};
use crate::reward_predictor_model::{FitConfig, RewardPredictor};
use socnav_mo::ObjectiveOrder;
use socnav_sim::Kinematics;

/// Metadata key of a reward-model file.
const REWARD_MODEL_KEY: &str = "socnav_reward_model";

impl RewardPredictor {
    /// Writes the fitted predictor for inference (`DIR/reward_model.safetensors`): weights
    /// with PyTorch-style names, and as metadata the order, tolerances, layer sizes and
    /// normalisation. Atomic.
    pub fn save_model(&self, path: &std::path::Path) -> Result<(), socnav_nn::TensorFileError> {
        let mut f = socnav_nn::TensorFile::default();
        f.insert_params("", &self.net.params);
        let mut meta = serde_json::json!({
            "order": self.order.names(),
            "tolerances": self.order.tolerances(),
            "sizes": self.net_sizes,
            "kinematics": self.net.encoding().kinematics,
            "shift": self.calibration.shift,
            "scale": self.calibration.scale,
            "anchors": self.calibration.anchors,
        });
        if let Some(m) = self.fit.nonterminal_max {
            meta["nonterminal_max"] = m.into();
        }
        f.metadata.insert(REWARD_MODEL_KEY.into(), meta.to_string());
        f.save(path)
    }

    /// Reads a file written by [`RewardPredictor::save_model`]; an unreadable file, a
    /// missing or bad metadata field, an unknown objective or mismatched weights is an
    /// error naming the file (and the field).
    pub fn load_model(path: &std::path::Path) -> Result<Self, RewardModelError> {
        let name = path.display().to_string();
        let bad = |field: &'static str, message: String| RewardModelError::Field {
            path: name.clone(),
            field,
            message,
        };
        let f = socnav_nn::TensorFile::load(path)?;
        let meta: serde_json::Value = f
            .metadata
            .get(REWARD_MODEL_KEY)
            .ok_or_else(|| RewardModelError::NotARewardModel { path: name.clone() })
            .and_then(|t| {
                serde_json::from_str(t).map_err(|e| bad(REWARD_MODEL_KEY, e.to_string()))
            })?;
        let field = |k: &'static str| {
            meta.get(k)
                .ok_or_else(|| bad(k, "missing from the metadata".into()))
        };
        let order = ObjectiveOrder::parse(field("order")?.as_str().unwrap_or_default())
            .map_err(|e| bad("order", e.to_string()))?;
        let tolerances: Vec<f64> = serde_json::from_value(field("tolerances")?.clone())
            .map_err(|e| bad("tolerances", e.to_string()))?;
        let order = order
            .with_tolerances(tolerances)
            .map_err(|e| bad("tolerances", e.to_string()))?;
        let sizes: SarlSizes = serde_json::from_value(field("sizes")?.clone())
            .map_err(|e| bad("sizes", e.to_string()))?;
        sizes.validate().map_err(|e| bad("sizes", e))?;
        let kinematics: Kinematics = serde_json::from_value(field("kinematics")?.clone())
            .map_err(|e| bad("kinematics", e.to_string()))?;
        let num = |k: &'static str| {
            field(k)?
                .as_f64()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(k, "not a finite number".into()))
        };
        let (shift, scale) = (num("shift")? as f32, num("scale")? as f32);
        if scale <= 0.0 {
            return Err(bad("scale", format!("{scale} (allowed: > 0)")));
        }
        let nonterminal_max = match meta.get("nonterminal_max") {
            None => None,
            Some(v) => Some(
                v.as_f64()
                    .filter(|m| (-REWARD_CLIP..=REWARD_CLIP).contains(m))
                    .ok_or_else(|| {
                        bad(
                            "nonterminal_max",
                            format!("{v} (allowed: a number in [-{REWARD_CLIP}, {REWARD_CLIP}])"),
                        )
                    })?,
            ),
        };
        let fit = FitConfig {
            nonterminal_max,
            ..FitConfig::default()
        };
        let mut p = Self::new(order, fit, &sizes, kinematics, 0);
        f.read_params("", &mut p.net.params, &name)?;
        let anchors = anchors_from_json(meta.get("anchors")).map_err(|e| bad("anchors", e))?;
        p.calibration = Calibration {
            shift,
            scale,
            anchors,
        };
        Ok(p)
    }
}

/// Why a reward-model file cannot be loaded.
#[derive(Debug, thiserror::Error)]
pub enum RewardModelError {
    /// The file is not a readable safetensors file, or its weights do not fit the network
    /// its metadata describes.
    #[error(transparent)]
    File(#[from] socnav_nn::TensorFileError),
    /// A safetensors file without the reward model's metadata (e.g. a value network).
    #[error("{path}: not a socnav reward model (no `{REWARD_MODEL_KEY}` metadata)")]
    NotARewardModel {
        /// The file.
        path: String,
    },
    /// A metadata field is missing or out of its range.
    #[error("{path}: metadata `{field}`: {message}")]
    Field {
        /// The file.
        path: String,
        /// The metadata field.
        field: &'static str,
        /// What is wrong, with the allowed range.
        message: String,
    },
}
