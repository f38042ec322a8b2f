//! The reward predictor's side of a training run (`spec/sarl-f.md` section 5 schedule):
//! warm-up fit on the demonstrations, periodic refits on the steps stored during RL, the
//! four probe states (Success, Other, Discomfort, Collision) drawn once after the warm-up,
//! `predictor.csv` (loss, held-out ranking accuracy and probe rewards at every fit), and the
//! predictor's part of a checkpoint (`predictor-<episode>.safetensors`, named by the main
//! checkpoint so the pair is always consistent).

use crate::preference_data::{PreferenceData, PreferenceStep, StepClass};
use crate::reward_config::PredictorConfig;
use crate::reward_predictor::{PredictorReward, RankingAccuracy, RewardPredictor};
use crate::reward_source::RewardSource;
use crate::rollout::{Rollout, next_states};
use crate::train_error::{TrainError, io};
use crate::train_log::open_truncated;
use socnav_mo::ObjectiveOrder;
use socnav_nn::{Matrix, SplitMix64, TensorFile};
use socnav_sim::{Kinematics, Objective, Outcome, RewardVector};
use std::io::Write;
use std::path::Path;
use std::sync::{Arc, RwLock};

/// Header of `predictor.csv` (the records' schema).
pub const PREDICTOR_CSV_HEADER: &str = socnav_records::predictor_csv::HEADER;

/// The probe classes, in `predictor.csv` column order.
pub const PROBE_NAMES: [&str; 4] = socnav_records::predictor_csv::PROBES;

/// The predictor, its data, its probes and its log.
pub struct PredictorRun {
    /// The shared predictor (the reward source reads it, refits write it).
    pub predictor: Arc<RwLock<RewardPredictor>>,
    /// Steps it is fitted on.
    pub data: PreferenceData,
    /// One state per probe class (absent when the class never occurred or is not in the order).
    pub probes: [Option<PreferenceStep>; 4],
    config: PredictorConfig,
    fit_steps: usize,
    csv: std::fs::File,
    /// Bytes written to `predictor.csv`.
    pub csv_bytes: u64,
}

/// One `predictor.csv` row.
#[derive(Clone, Debug, PartialEq)]
pub struct PredictorRow {
    /// `warmup` or `refit`.
    pub stage: &'static str,
    /// RL episode (0 for the warm-up).
    pub episode: usize,
    /// Mean loss of the fit.
    pub loss: f32,
    /// Held-out ranking accuracy after the fit.
    pub accuracy: RankingAccuracy,
    /// Normalised reward of each probe (NaN when absent).
    pub probes: [f64; 4],
}

impl PredictorRun {
    /// A fresh predictor for `order`; `predictor.csv` in `dir` is cut back to `keep` bytes
    /// on resume, or started anew.
    pub fn new(
        dir: &Path,
        config: &PredictorConfig,
        order: ObjectiveOrder,
        kinematics: Kinematics,
        width: usize,
        seed: u64,
        keep: Option<u64>,
    ) -> Result<Self, TrainError> {
        let predictor = RewardPredictor::new(order, config.fit(), &config.sizes, kinematics, seed);
        let (csv, csv_bytes) = open_truncated(
            &dir.join(socnav_records::names::run::PREDICTOR_CSV),
            keep,
            PREDICTOR_CSV_HEADER,
        )?;
        Ok(Self {
            predictor: Arc::new(RwLock::new(predictor)),
            data: PreferenceData::new(width, config.max_steps),
            probes: Default::default(),
            config: config.clone(),
            fit_steps: 0,
            csv,
            csv_bytes,
        })
    }

    /// The training reward backed by this predictor.
    pub fn source(&self) -> Arc<dyn RewardSource> {
        Arc::new(PredictorReward::new(self.predictor.clone()))
    }

    fn write(&mut self) -> std::sync::RwLockWriteGuard<'_, RewardPredictor> {
        self.predictor.write().unwrap_or_else(|e| e.into_inner())
    }

    /// Fits `steps` SGD steps, reports accuracy and probes, appends the row.
    fn fit(
        &mut self,
        stage: &'static str,
        episode: usize,
        steps: usize,
    ) -> Result<PredictorRow, TrainError> {
        let pairs = self.config.accuracy_pairs;
        let data = std::mem::replace(&mut self.data, PreferenceData::new(1, 1));
        let (loss, accuracy) = {
            let mut p = self.write();
            let loss = p.fit_steps(&data, steps);
            (loss, p.accuracy(&data, pairs))
        };
        self.data = data;
        self.fit_steps += steps;
        let row = PredictorRow {
            stage,
            episode,
            loss,
            accuracy,
            probes: self.probe_rewards(),
        };
        self.append(&row)?;
        Ok(row)
    }

    /// The warm-up fit on the demonstrations stored so far; draws the probes first.
    pub fn warm_up(&mut self, seed: u64) -> Result<PredictorRow, TrainError> {
        self.draw_probes(seed);
        self.fit("warmup", 0, self.config.warmup_steps)
    }

    /// Refits when `episode` (RL episodes done) is a multiple of the refit interval.
    pub fn maybe_refit(&mut self, episode: usize) -> Result<Option<PredictorRow>, TrainError> {
        if episode == 0 || !episode.is_multiple_of(self.config.refit_interval) {
            return Ok(None);
        }
        self.fit("refit", episode, self.config.refit_steps)
            .map(Some)
    }

    /// Rewards of a rollout's steps recomputed with the current predictor (the demonstrations
    /// are collected before the warm-up fit); returns the new discounted return.
    pub fn rescore(&self, r: &mut Rollout, gamma: f64, per_step: f64) -> f64 {
        let width = self.data.width();
        let humans = r.final_rows.len() / width.max(1);
        let next = next_states(&r.steps, &r.final_rows, humans, width);
        let p = self.predictor.read().unwrap_or_else(|e| e.into_inner());
        let rewards = p.predict(&next);
        let last = r.steps.len().saturating_sub(1);
        let mut ret = 0.0;
        for (i, (s, v)) in r.steps.iter_mut().zip(rewards).enumerate() {
            // Every step but the last ended nothing; the last ended the episode as it did.
            let outcome = if i == last {
                r.outcome
            } else {
                Outcome::Nothing
            };
            let v = p.step_reward(v, &outcome);
            s.reward = v;
            ret += gamma.powf(i as f64 * per_step) * v;
        }
        r.discounted_return = ret;
        ret
    }

    /// Takes over a fitted predictor read from a `reward_model.safetensors` (rebuilding a
    /// lost checkpoint): its weights and normalisation, with this run's fitting settings and
    /// a fresh optimiser; `fit_steps` is the count the run's `predictor.csv` reached. The
    /// model must have been fitted for this run's order, layer sizes and robot.
    pub fn adopt_model(
        &mut self,
        model: RewardPredictor,
        fit_steps: usize,
        name: &str,
    ) -> Result<(), TrainError> {
        let bad = |m: String| TrainError::Resume(format!("{name}: {m}"));
        let mut p = self.write();
        if model.order != p.order {
            return Err(bad(format!(
                "fitted for order {} (tolerances {:?}), this run uses {} (tolerances {:?})",
                model.order.names(),
                model.order.tolerances(),
                p.order.names(),
                p.order.tolerances()
            )));
        }
        if model.sizes() != p.sizes() {
            return Err(bad(format!(
                "layer sizes {:?} differ from this run's {:?}",
                model.sizes(),
                p.sizes()
            )));
        }
        if model.net.encoding().kinematics != p.net.encoding().kinematics {
            return Err(bad("fitted for another robot kinematics".into()));
        }
        if model.fit.nonterminal_max != p.fit.nonterminal_max {
            return Err(bad(format!(
                "nonterminal_max {:?} differs from this run's {:?}",
                model.fit.nonterminal_max, p.fit.nonterminal_max
            )));
        }
        p.net.params = model.net.params;
        p.calibration = model.calibration;
        drop(p);
        self.fit_steps = fit_steps;
        Ok(())
    }

    /// Draws the probe states from the steps stored now, as the warm-up does (the
    /// demonstrations and the run's seed give back the run's own probes).
    pub fn redraw_probes(&mut self, seed: u64) {
        self.draw_probes(seed);
    }

    /// Drops the stored steps; `added` episodes count as having been stored before (the
    /// held-out split goes by that count).
    pub fn clear_data(&mut self, added: u64) {
        self.data = PreferenceData::new(self.data.width(), self.config.max_steps);
        self.data.set_added(added);
    }

    fn draw_probes(&mut self, seed: u64) {
        let p = self.predictor.read().unwrap_or_else(|e| e.into_inner());
        let order = p.order.clone();
        drop(p);
        let (fit, _) = self.data.split(self.config.held_out);
        let classes = self.data.classes(&order, &fit);
        let position = |o: Objective| order.objectives().iter().position(|&x| x == o);
        let wanted = [
            position(Objective::Goal).map(|i| StepClass::First(i, true)),
            Some(StepClass::Other),
            position(Objective::Discomfort).map(|i| StepClass::First(i, false)),
            position(Objective::Collision).map(|i| StepClass::First(i, false)),
        ];
        let mut rng = SplitMix64::new(seed ^ 0x9C0BE);
        for (slot, class) in self.probes.iter_mut().zip(wanted) {
            *slot = class.and_then(|c| classes.get(&c)).map(|refs| {
                let r = refs[rng.below(refs.len() as u64) as usize];
                self.data.step(r).clone()
            });
        }
    }

    /// The normalised predicted reward of each probe (NaN when absent).
    pub fn probe_rewards(&self) -> [f64; 4] {
        let p = self.predictor.read().unwrap_or_else(|e| e.into_inner());
        let mut out = [f64::NAN; 4];
        for (o, probe) in out.iter_mut().zip(&self.probes) {
            if let Some(s) = probe {
                *o = p.predict(&self.data.batch([s]))[0];
            }
        }
        out
    }

    fn append(&mut self, row: &PredictorRow) -> Result<(), TrainError> {
        let p = self.predictor.read().unwrap_or_else(|e| e.into_inner());
        let f = |v: f64| {
            if v.is_nan() {
                String::new()
            } else {
                format!("{v:.6}")
            }
        };
        let line = format!(
            "{},{},{},{},{:.6},{:.4},{:.4},{:.4},{},{},{},{},{:.6},{:.6}\n",
            row.stage,
            row.episode,
            self.fit_steps,
            self.data.steps(),
            row.loss,
            row.accuracy.state,
            row.accuracy.state_balanced,
            row.accuracy.segment,
            f(row.probes[0]),
            f(row.probes[1]),
            f(row.probes[2]),
            f(row.probes[3]),
            p.calibration.shift,
            p.calibration.scale
        );
        drop(p);
        self.csv
            .write_all(line.as_bytes())
            .map_err(io("writing predictor.csv"))?;
        self.csv_bytes += line.len() as u64;
        Ok(())
    }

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
        p.calibration.anchors =
            crate::reward_calibration::anchors_from_json(meta.get("anchors")).map_err(bad)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reward_config::RewardConfig;

    fn run_in(dir: &Path) -> PredictorRun {
        let reward = RewardConfig::default();
        let order = reward.objective_order().unwrap();
        PredictorRun::new(
            dir,
            &reward.predictor,
            order,
            Kinematics::Holonomic,
            13,
            1,
            None,
        )
        .unwrap()
    }

    #[test]
    fn a_saved_predictor_state_loads_and_a_tampered_one_is_refused_by_field() {
        let dir = std::env::temp_dir().join(format!("socnav-predictor-run-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("predictor-0.safetensors");
        run_in(&dir).save(&path).unwrap();
        run_in(&dir).load(&path).unwrap();
        let saved = TensorFile::load(&path).unwrap();
        let tamper = |key: &str, value: serde_json::Value| {
            let mut f = saved.clone();
            let mut meta: serde_json::Value =
                serde_json::from_str(&f.metadata["socnav_predictor"]).unwrap();
            meta[key] = value;
            f.metadata
                .insert("socnav_predictor".into(), meta.to_string());
            let bad = dir.join("tampered.safetensors");
            f.save(&bad).unwrap();
            run_in(&dir).load(&bad).unwrap_err().to_string()
        };
        let e = tamper("scale", serde_json::json!(-1.0));
        assert!(e.contains("scale -1") && e.contains("scale > 0"), "{e}");
        let e = tamper("fit_steps", serde_json::json!(-3.5));
        assert!(e.contains("fit_steps -3.5"), "{e}");
        let mut f = saved.clone();
        f.insert("data.episode_lengths", vec![1], vec![2.0]);
        f.save(&dir.join("lengths.safetensors")).unwrap();
        let e = run_in(&dir)
            .load(&dir.join("lengths.safetensors"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("do not add up"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
