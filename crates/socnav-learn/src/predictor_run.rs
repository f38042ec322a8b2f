//! The reward predictor's side of a training run (`spec/sarl-f.md` section 5 schedule):
//! warm-up fit on the demonstrations, periodic refits on the steps stored during RL, the
//! four probe states (Success, Other, Discomfort, Collision) drawn once after the warm-up,
//! `predictor.csv` (loss, held-out ranking accuracy and probe rewards at every fit), and the
//! predictor's part of a checkpoint (`predictor-<episode>.safetensors`, named by the main
//! checkpoint so the pair is always consistent).
//!
//! The predictor's part of a checkpoint (save, load and the stored steps) is
//! `predictor_run_checkpoint`; the tests are `predictor_run_tests`.

use crate::preference_data::{PreferenceData, PreferenceStep, StepClass};
use crate::reward_config::PredictorConfig;
use crate::reward_predictor::{PredictorReward, RankingAccuracy, RewardPredictor};
use crate::reward_source::RewardSource;
use crate::rollout::{Rollout, next_states};
use crate::train_error::{TrainError, io};
use crate::train_log::open_truncated;
use socnav_mo::ObjectiveOrder;
use socnav_nn::SplitMix64;
use socnav_sim::{Kinematics, Objective, Outcome};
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
    pub(crate) config: PredictorConfig,
    pub(crate) fit_steps: usize,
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

    pub(crate) fn write(&mut self) -> std::sync::RwLockWriteGuard<'_, RewardPredictor> {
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
}

#[cfg(test)]
#[path = "predictor_run_tests.rs"]
mod tests;
