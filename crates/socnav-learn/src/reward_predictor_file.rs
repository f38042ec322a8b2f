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

    /// Reads a file written by [`RewardPredictor::save_model`]; a missing field, an unknown
    /// objective or mismatched weights is an error naming the file.
    pub fn load_model(path: &std::path::Path) -> Result<Self, String> {
        let name = path.display().to_string();
        let f = socnav_nn::TensorFile::load(path).map_err(|e| e.to_string())?;
        let meta: serde_json::Value = f
            .metadata
            .get(REWARD_MODEL_KEY)
            .ok_or_else(|| {
                format!("{name}: not a socnav reward model (no `{REWARD_MODEL_KEY}` metadata)")
            })
            .and_then(|t| serde_json::from_str(t).map_err(|e| format!("{name}: {e}")))?;
        let field = |k: &str| {
            meta.get(k)
                .ok_or_else(|| format!("{name}: metadata lacks `{k}`"))
        };
        let order = ObjectiveOrder::parse(field("order")?.as_str().unwrap_or_default())
            .map_err(|e| format!("{name}: {e}"))?;
        let tolerances: Vec<f64> = serde_json::from_value(field("tolerances")?.clone())
            .map_err(|e| format!("{name}: tolerances: {e}"))?;
        let order = order
            .with_tolerances(tolerances)
            .map_err(|e| format!("{name}: {e}"))?;
        let sizes: SarlSizes = serde_json::from_value(field("sizes")?.clone())
            .map_err(|e| format!("{name}: sizes: {e}"))?;
        sizes.validate().map_err(|e| format!("{name}: {e}"))?;
        let kinematics: Kinematics = serde_json::from_value(field("kinematics")?.clone())
            .map_err(|e| format!("{name}: kinematics: {e}"))?;
        let num = |k: &str| {
            field(k)?
                .as_f64()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("{name}: `{k}` is not a finite number"))
        };
        let (shift, scale) = (num("shift")? as f32, num("scale")? as f32);
        if scale <= 0.0 {
            return Err(format!("{name}: scale {scale} must be > 0"));
        }
        let nonterminal_max = match meta.get("nonterminal_max") {
            None => None,
            Some(v) => Some(
                v.as_f64()
                    .filter(|m| (-REWARD_CLIP..=REWARD_CLIP).contains(m))
                    .ok_or_else(|| {
                        format!("{name}: `nonterminal_max` {v} is not a number in [-{REWARD_CLIP}, {REWARD_CLIP}]")
                    })?,
            ),
        };
        let fit = FitConfig {
            nonterminal_max,
            ..FitConfig::default()
        };
        let mut p = Self::new(order, fit, &sizes, kinematics, 0);
        f.read_params("", &mut p.net.params, &name)
            .map_err(|e| e.to_string())?;
        let anchors = anchors_from_json(meta.get("anchors")).map_err(|e| format!("{name}: {e}"))?;
        p.calibration = Calibration {
            shift,
            scale,
            anchors,
        };
        Ok(p)
    }
}
