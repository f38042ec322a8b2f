//! The reward predictor's part of a training run's checkpoint
//! (`predictor-<episode>.safetensors`): weights, optimiser, generator, normalisation, the
//! stored preference steps and the probes, written atomically and read back with every
//! field checked.

use crate::predictor_run::{PROBE_NAMES, PredictorRun};
use crate::preference_data::{PreferenceData, PreferenceStep};
use crate::train_error::TrainError;
use socnav_nn::{Matrix, TensorFile};
use socnav_sim::{Objective, RewardVector};
use std::path::Path;

impl PredictorRun {
    /// Writes the predictor state (weights, optimiser, generator, normalisation, data,
    /// probes) atomically to `path`.
    pub fn save(&self, path: &Path) -> Result<(), TrainError> {
        let p = self.predictor.read().unwrap_or_else(|e| e.into_inner());
        let mut f = TensorFile::default();
        f.insert_params("predictor.", &p.net.params);
        let (velocity, started) = p.sgd_state();
        for (id, v) in p.net.params.ids().zip(velocity) {
            f.insert(
                &format!("optim.{}", p.net.params.name(id)),
                p.net.params.shape(id),
                v.data.clone(),
            );
        }
        let mut steps: Vec<&PreferenceStep> = Vec::new();
        let mut lengths = Vec::new();
        for e in 0..self.data.episodes() {
            let ep = self.data.episode(e);
            lengths.push(ep.len() as f32);
            steps.extend(ep.iter());
        }
        for (i, probe) in self.probes.iter().enumerate() {
            if let Some(s) = probe {
                f.insert(
                    &format!("probe.{}", PROBE_NAMES[i]),
                    vec![s.rows.len()],
                    s.rows.clone(),
                );
            }
        }
        put_steps(&mut f, "data", &steps);
        f.insert("data.episode_lengths", vec![lengths.len()], lengths);
        let meta = serde_json::json!({
            "shift": p.calibration.shift,
            "scale": p.calibration.scale,
            "anchors": p.calibration.anchors,
            "rng_state": p.rng_state().to_string(),
            "optim_started": started,
            "fit_steps": self.fit_steps,
            "episodes_added": self.data.added().to_string(),
            "order": p.order.names(),
        });
        f.metadata
            .insert("socnav_predictor".into(), meta.to_string());
        f.save(path).map_err(|e| TrainError::Io {
            what: format!("writing {}", path.display()),
            source: std::io::Error::other(e.to_string()),
        })
    }

    /// Restores what [`PredictorRun::save`] wrote; every count is validated first.
    pub fn load(&mut self, path: &Path) -> Result<(), TrainError> {
        let name = path.display().to_string();
        let bad = |m: String| TrainError::Resume(format!("{name}: {m}"));
        let f = TensorFile::load(path).map_err(|e| bad(e.to_string()))?;
        let meta: serde_json::Value = f
            .metadata
            .get("socnav_predictor")
            .ok_or_else(|| bad("no predictor metadata".into()))
            .and_then(|t| serde_json::from_str(t).map_err(|e| bad(e.to_string())))?;
        let mut p = self.write();
        if meta["order"].as_str() != Some(p.order.names().as_str()) {
            return Err(bad(format!(
                "fitted for order {}, this run uses {}",
                meta["order"],
                p.order.names()
            )));
        }
        f.read_params("predictor.", &mut p.net.params, &name)
            .map_err(|e| bad(e.to_string()))?;
        let mut velocity = Vec::new();
        for id in p.net.params.ids() {
            let m = p.net.params.get(id);
            let key = format!("optim.{}", p.net.params.name(id));
            let data = f
                .get(&key, m.len(), &name)
                .map_err(|e| bad(e.to_string()))?;
            velocity.push(Matrix::from_vec(m.rows, m.cols, data.to_vec()));
        }
        let started = meta["optim_started"].as_bool().unwrap_or(false);
        p.restore_sgd(velocity, started).map_err(bad)?;
        let num = |k: &str| meta[k].as_f64().ok_or_else(|| bad(format!("{k} missing")));
        let (shift, scale) = (num("shift")?, num("scale")?);
        if !(shift.is_finite() && scale.is_finite() && scale > 0.0) {
            return Err(bad(format!(
                "normalisation shift {shift} / scale {scale}: allowed a finite shift and a \
                 finite scale > 0"
            )));
        }
        p.calibration.shift = shift as f32;
        p.calibration.scale = scale as f32;
        p.calibration.anchors = crate::reward_calibration::anchors_from_json(meta.get("anchors"))
            .map_err(|e| bad(format!("anchors: {e}")))?;
        let text = |k: &str| {
            meta[k]
                .as_str()
                .and_then(|s| s.parse::<u64>().ok())
                .ok_or_else(|| bad(format!("{k} missing")))
        };
        p.set_rng_state(text("rng_state")?);
        drop(p);
        let fit_steps = num("fit_steps")?;
        if !(fit_steps.fract() == 0.0 && (0.0..=1e15).contains(&fit_steps)) {
            return Err(bad(format!(
                "fit_steps {fit_steps}: allowed a whole number >= 0"
            )));
        }
        self.fit_steps = fit_steps as usize;
        let width = self.data.width();
        let steps = take_steps(&f, "data", width, &name)?;
        let lengths = f
            .tensors
            .get("data.episode_lengths")
            .map(|t| t.1.clone())
            .unwrap_or_default();
        // Whole counts, summed as integers (an f32 sum is inexact past 2^24 steps).
        if lengths
            .iter()
            .any(|l| !(l.fract() == 0.0 && *l >= 1.0 && *l <= 1e7))
            || lengths.iter().map(|&l| l as usize).sum::<usize>() != steps.len()
        {
            return Err(bad(
                "episode lengths do not add up to the stored steps".into()
            ));
        }
        let added = text("episodes_added")?;
        let mut data = PreferenceData::new(width, self.config.max_steps);
        let mut it = steps.into_iter();
        for l in &lengths {
            data.push_episode(it.by_ref().take(*l as usize).collect());
        }
        data.set_added(added);
        self.data = data;
        for (i, slot) in self.probes.iter_mut().enumerate() {
            *slot = match f.tensors.get(&format!("probe.{}", PROBE_NAMES[i])) {
                Some((_, rows)) if !rows.is_empty() && rows.len() % width == 0 => {
                    Some(PreferenceStep {
                        rows: rows.clone(),
                        humans: rows.len() / width,
                        vector: RewardVector::default(),
                    })
                }
                Some(_) => return Err(bad(format!("probe.{} has a bad length", PROBE_NAMES[i]))),
                None => None,
            };
        }
        Ok(())
    }
}

fn put_steps(f: &mut TensorFile, prefix: &str, steps: &[&PreferenceStep]) {
    let rows: Vec<f32> = steps.iter().flat_map(|s| s.rows.iter().copied()).collect();
    f.insert(&format!("{prefix}.rows"), vec![rows.len()], rows);
    f.insert(
        &format!("{prefix}.humans"),
        vec![steps.len()],
        steps.iter().map(|s| s.humans as f32).collect(),
    );
    // The labels must survive a resume bit for bit (two discomforts 1e-9 apart are ordered),
    // so each f64 is stored as its four 16-bit chunks, each exact in an f32.
    let vectors: Vec<f32> = steps
        .iter()
        .flat_map(|s| Objective::ALL.map(|o| s.vector.get(o)))
        .flat_map(|v| {
            let b = v.to_bits();
            [0, 16, 32, 48].map(|k| ((b >> k) & 0xffff) as f32)
        })
        .collect();
    f.insert(
        &format!("{prefix}.vectors"),
        vec![steps.len(), 5, 4],
        vectors,
    );
}

fn take_steps(
    f: &TensorFile,
    prefix: &str,
    width: usize,
    name: &str,
) -> Result<Vec<PreferenceStep>, TrainError> {
    let bad = |m: &str| TrainError::Resume(format!("{name}: {m}"));
    let get = |k: &str| {
        f.tensors
            .get(&format!("{prefix}.{k}"))
            .map(|t| t.1.clone())
            .ok_or_else(|| bad(&format!("{prefix}.{k} missing")))
    };
    let (rows, humans, vectors) = (get("rows")?, get("humans")?, get("vectors")?);
    if humans
        .iter()
        .any(|h| !(h.fract() == 0.0 && *h >= 1.0 && *h <= 1e6))
        || humans.iter().map(|&h| h as usize).sum::<usize>() * width != rows.len()
        || vectors.len() != humans.len() * 20
        || vectors
            .iter()
            .any(|c| !(c.fract() == 0.0 && (0.0..65536.0).contains(c)))
    {
        return Err(bad("stored steps are inconsistent (counts, rows, vectors)"));
    }
    let mut out = Vec::with_capacity(humans.len());
    let mut at = 0;
    for (i, &h) in humans.iter().enumerate() {
        let n = h as usize * width;
        let v: Vec<f64> = vectors[20 * i..20 * i + 20]
            .chunks(4)
            .map(|c| {
                f64::from_bits(
                    c.iter()
                        .enumerate()
                        .fold(0u64, |b, (k, &x)| b | ((x as u64) << (16 * k))),
                )
            })
            .collect();
        out.push(PreferenceStep {
            rows: rows[at..at + n].to_vec(),
            humans: h as usize,
            vector: RewardVector {
                collision: v[0],
                discomfort: v[1],
                goal: v[2],
                progress: v[3],
                time: v[4],
            },
        });
        at += n;
    }
    Ok(out)
}
