//! The learned reward predictor f of the priority-based framework (`spec/sarl-f.md`
//! sections 3-5): a SARL-shaped network (embedding, attention and prediction modules) that
//! maps the state after a step to one scalar, fitted so that its differences rank steps and
//! trajectory segments as an objective order does, then used as the training reward of any
//! value learner through [`RewardSource`].
//!
//! Losses (slides 11-12): for a state pair, `P = sigmoid(f(s_i) - f(s_j))`; for a segment
//! pair, `P = sigmoid(sum f(s_i) - sum f(s_j))`; binary cross-entropy against the
//! lexicographic label; total = state loss + lambda * segment loss.
//!
//! Ties **\[choice\]**: the slides fit on untied pairs only, which leaves f free among steps
//! the order cannot tell apart (two uneventful steps), and any spread of f there is a
//! per-step reward the learner can collect for as long as it lingers (at gamma 0.974 per
//! step, +0.1 per step is worth more than +0.6 once). Measured on the quick schedule at 5
//! humans: 0 % validation success after imitation (81 % timeouts) without ties, 9 % with
//! them (SARL on CrowdNav's reward: 90 %; the rest of the gap is the order itself, which
//! ranks any discomfort below missing the goal). So each SGD step also fits `tie_pairs`
//! tied pairs with the Bradley-Terry label 1/2, which pulls f flat where the order is
//! indifferent (configurable; 0 restores the slides' loss).
//!
//! Normalisation **\[choice\]**: after every fit the raw f is recalibrated into the training
//! reward, by default through anchors at configured levels per class of step
//! (`reward_calibration` explains both maps and what the affine one did to SARL_f).

use crate::network::{SarlSizes, ValueNetwork};
use crate::preference_data::{Pair, PreferenceData, Sampling, SegmentRef, StepClass, StepRef};
use crate::reward_calibration::{
    AnchorLevels, Calibration, ClassSample, Normalisation, REWARD_CLIP, anchors_from_json,
};
use crate::reward_source::RewardSource;
use crate::state::{JOINT_DIM, StateBatch};
use socnav_mo::ObjectiveOrder;
use socnav_nn::{Groups, Matrix, Sgd, SplitMix64, Tape, TapePool};
use socnav_sim::{Kinematics, Objective, Outcome, Transition};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, RwLock};

/// How the predictor is fitted (every field documented with its default and why).
#[derive(Clone, Debug, PartialEq)]
pub struct FitConfig {
    /// Segment length L of trajectory pairs (spec default 8 steps).
    pub segment_len: usize,
    /// Share of segment sides that are whole episodes instead (spec: "also whole
    /// episodes"). Default 0: at 0.25 the warm-up fit's held-out state accuracy fell from
    /// 0.991 to 0.757 and the collision probe rose to the level of uneventful steps
    /// (quick schedule, 5 humans) — sums over 40-97 steps swamp the per-state signal.
    pub whole_episodes: f64,
    /// Weight lambda of the segment loss (spec default 1).
    pub lambda: f64,
    /// State pairs per SGD step.
    pub state_pairs: usize,
    /// Tied state pairs (label 0.5) per SGD step.
    pub tie_pairs: usize,
    /// Segment pairs per SGD step.
    pub segment_pairs: usize,
    /// SGD learning rate.
    pub learning_rate: f64,
    /// SGD momentum (PyTorch's rule).
    pub momentum: f64,
    /// Share of episodes held out for the ranking accuracy.
    pub held_out: f64,
    /// How raw f becomes the training reward.
    pub normalisation: Normalisation,
    /// Reward levels of the class anchors (anchored normalisation).
    pub levels: AnchorLevels,
    /// Bound on the reward of a step that reaches neither the goal nor a collision
    /// ([`RewardPredictor::step_reward`]); `None`: no bound.
    pub nonterminal_max: Option<f64>,
}

impl Default for FitConfig {
    fn default() -> Self {
        Self {
            segment_len: 8,
            whole_episodes: 0.0,
            lambda: 1.0,
            state_pairs: 64,
            tie_pairs: 32,
            segment_pairs: 16,
            learning_rate: 0.003,
            momentum: 0.9,
            held_out: 0.2,
            normalisation: Normalisation::default(),
            levels: AnchorLevels::default(),
            nonterminal_max: None,
        }
    }
}

/// Held-out pairwise ranking accuracy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RankingAccuracy {
    /// Share of held-out state pairs (drawn uniformly among untied pairs, the spec's
    /// definition) that f orders as the objective order does.
    pub state: f64,
    /// The same on class-balanced pairs ([`Sampling::Stratified`]): harder, because rare
    /// close calls (collision vs discomfort, two discomforts) weigh as much as easy pairs.
    pub state_balanced: f64,
    /// Share of held-out segment pairs f orders as the objective order does.
    pub segment: f64,
    /// State pairs evaluated.
    pub state_pairs: usize,
    /// Segment pairs evaluated.
    pub segment_pairs: usize,
}

/// The predictor: network, objective order, normalisation and its optimiser.
#[derive(Clone, Debug)]
pub struct RewardPredictor {
    /// The network f (PyTorch-style names, SARL's modules).
    pub net: ValueNetwork,
    /// The order the preferences come from.
    pub order: ObjectiveOrder,
    /// Fitting settings.
    pub fit: FitConfig,
    /// How raw f maps to the training reward (refitted after every fit).
    pub calibration: Calibration,
    net_sizes: SarlSizes,
    sgd: Sgd,
    rng: SplitMix64,
    pool: TapePool,
}

impl RewardPredictor {
    /// A fresh predictor with layer `sizes` (SARL's by default).
    pub fn new(
        order: ObjectiveOrder,
        fit: FitConfig,
        sizes: &SarlSizes,
        kinematics: Kinematics,
        seed: u64,
    ) -> Self {
        let net = ValueNetwork::sarl_sized(kinematics, sizes, seed);
        let sgd = Sgd::new(&net.params, fit.learning_rate as f32, fit.momentum as f32);
        Self {
            net,
            order,
            fit,
            calibration: Calibration::default(),
            net_sizes: sizes.clone(),
            sgd,
            rng: SplitMix64::new(seed ^ 0x5EED_F00D),
            pool: TapePool::default(),
        }
    }

    /// The layer sizes of the network.
    pub fn sizes(&self) -> &SarlSizes {
        &self.net_sizes
    }

    /// A 64-bit FNV-1a hash (16 hex digits) of what the reward depends on: the weights,
    /// the normalisation, the order and the bound. A value network's model file records
    /// the fingerprint of the predictor it was trained with, so evaluation can refuse a
    /// reward model from another run (or another checkpoint of the same run).
    pub fn fingerprint(&self) -> String {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |bytes: &[u8]| {
            for b in bytes {
                h ^= u64::from(*b);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        for id in self.net.params.ids() {
            for v in &self.net.params.get(id).data {
                eat(&v.to_le_bytes());
            }
        }
        let c = &self.calibration;
        eat(&c.shift.to_le_bytes());
        eat(&c.scale.to_le_bytes());
        for (a, b) in &c.anchors {
            eat(&a.to_le_bytes());
            eat(&b.to_le_bytes());
        }
        eat(self.order.names().as_bytes());
        for t in self.order.tolerances() {
            eat(&t.to_le_bytes());
        }
        if let Some(m) = self.fit.nonterminal_max {
            eat(&m.to_le_bytes());
        }
        format!("{h:016x}")
    }

    /// The optimiser's momentum buffers and whether it has stepped (checkpoints).
    pub fn sgd_state(&self) -> (&[Matrix], bool) {
        self.sgd.state()
    }

    /// Restores the optimiser saved by [`RewardPredictor::sgd_state`].
    pub fn restore_sgd(&mut self, velocity: Vec<Matrix>, started: bool) -> Result<(), String> {
        self.sgd.restore(velocity, started)
    }

    /// The pair-sampling generator's state (checkpoints).
    pub fn rng_state(&self) -> u64 {
        self.rng.state()
    }

    /// Restores the pair-sampling generator.
    pub fn set_rng_state(&mut self, state: u64) {
        self.rng = SplitMix64::new(state);
    }

    /// Raw f of every sample of `batch` (only its first 13 columns are read, so the rows of
    /// any value network's encoding work).
    pub fn raw(&self, batch: &StateBatch) -> Vec<f32> {
        self.raw_pooled(batch, &mut TapePool::default())
    }

    /// As [`RewardPredictor::raw`], with the forward pass's buffers from (and back to)
    /// `pool`: the look-ahead calls it every step on 81 states, whose megabyte-sized
    /// buffers would otherwise be returned to the OS and faulted in again each time.
    pub fn raw_pooled(&self, batch: &StateBatch, pool: &mut TapePool) -> Vec<f32> {
        let joint;
        let batch = if batch.rows.cols == JOINT_DIM {
            batch
        } else {
            joint = joint_only(batch);
            &joint
        };
        self.net.values_pooled(batch, pool).0
    }

    /// The calibrated reward of every sample of `batch`, clipped to
    /// [-[`REWARD_CLIP`], +REWARD_CLIP].
    pub fn predict(&self, batch: &StateBatch) -> Vec<f64> {
        self.predict_pooled(batch, &mut TapePool::default())
    }

    /// As [`RewardPredictor::predict`], allocating from `pool`.
    pub fn predict_pooled(&self, batch: &StateBatch, pool: &mut TapePool) -> Vec<f64> {
        self.raw_pooled(batch, pool)
            .into_iter()
            .map(|f| self.calibration.apply(f))
            .collect()
    }

    /// The training reward of a step whose next state f scored `reward` (calibrated):
    /// bounded by [`FitConfig::nonterminal_max`] unless the step reached the goal or
    /// collided (those are the steps an episode ends on by an event).
    pub fn step_reward(&self, reward: f64, outcome: &Outcome) -> f64 {
        match self.fit.nonterminal_max {
            Some(max) if !matches!(outcome, Outcome::ReachGoal | Outcome::Collision { .. }) => {
                reward.min(max)
            }
            _ => reward,
        }
    }

    /// `steps` SGD steps on pairs from the fit episodes of `data`; returns the mean loss.
    /// Renormalises afterwards.
    pub fn fit_steps(&mut self, data: &PreferenceData, steps: usize) -> f32 {
        let (fit, _) = data.split(self.fit.held_out);
        let classes = data.classes(&self.order, &fit);
        let mut total = 0.0;
        let mut done = 0;
        for _ in 0..steps {
            let mut sp = data.state_pairs(
                &self.order,
                &classes,
                self.fit.state_pairs,
                Sampling::Stratified,
                &mut self.rng,
            );
            sp.extend(data.tied_state_pairs(
                &self.order,
                &classes,
                self.fit.tie_pairs,
                &mut self.rng,
            ));
            let gp = data.segment_pairs(
                &self.order,
                &fit,
                self.fit.segment_len,
                self.fit.whole_episodes,
                self.fit.segment_pairs,
                &mut self.rng,
            );
            if sp.is_empty() && gp.is_empty() {
                break;
            }
            total += self.step(data, &sp, &gp);
            done += 1;
        }
        self.normalise(data, &classes);
        if done == 0 { 0.0 } else { total / done as f32 }
    }

    fn step(
        &mut self,
        data: &PreferenceData,
        sp: &[Pair<StepRef>],
        gp: &[Pair<SegmentRef>],
    ) -> f32 {
        // One forward pass over every state involved: the state pairs' 2P states, then the
        // segments' states in order.
        let mut states = Vec::new();
        for p in sp {
            states.push(data.step(p.a));
            states.push(data.step(p.b));
        }
        let mut seg_sizes = Vec::new();
        for p in gp {
            for s in [p.a, p.b] {
                let seg = data.segment(s);
                seg_sizes.push(seg.len());
                states.extend(seg.iter());
            }
        }
        let batch = joint_only_owned(data.batch(states));
        let mut grads = self.net.params.zeros_like();
        let mut tape = Tape::with_pool(&self.net.params, std::mem::take(&mut self.pool));
        let f = self.net.forward(&mut tape, &batch).value;
        let mut loss = None;
        if !sp.is_empty() {
            let a = tape.gather(f, (0..sp.len()).map(|i| Some(2 * i)).collect());
            let b = tape.gather(f, (0..sp.len()).map(|i| Some(2 * i + 1)).collect());
            let d = tape.sub(a, b);
            let labels = sp.iter().map(|p| p.label).collect();
            loss = Some(tape.bce_with_logits(d, labels, sp.len() as f32));
        }
        if !gp.is_empty() {
            let first = 2 * sp.len();
            let rows = (first..first + seg_sizes.iter().sum::<usize>())
                .map(Some)
                .collect();
            let seg_f = tape.gather(f, rows);
            let groups = Arc::new(Groups::from_sizes(&seg_sizes));
            let sums = tape.group_sum(seg_f, &groups);
            let a = tape.gather(sums, (0..gp.len()).map(|i| Some(2 * i)).collect());
            let b = tape.gather(sums, (0..gp.len()).map(|i| Some(2 * i + 1)).collect());
            let d = tape.sub(a, b);
            let labels = gp.iter().map(|p| p.label).collect();
            let denom = gp.len() as f32 / self.fit.lambda.max(1e-12) as f32;
            let l = tape.bce_with_logits(d, labels, denom);
            loss = Some(match loss {
                Some(s) => tape.add(s, l),
                None => l,
            });
        }
        let loss = loss.expect("at least one kind of pair");
        tape.backward(loss, &mut grads);
        let value = tape.value(loss).data[0];
        self.pool = tape.into_pool();
        self.sgd.step(&mut self.net.params, &grads);
        value
    }

    /// Recomputes the normalisation on up to 512 fit steps per class (see module docs).
    fn normalise(&mut self, data: &PreferenceData, classes: &BTreeMap<StepClass, Vec<StepRef>>) {
        let mut rng = SplitMix64::new(17);
        // f of up to 512 steps drawn (with replacement, seeded) from one class.
        let mut sample = |class: Option<StepClass>| -> Vec<f32> {
            let Some(refs) = class.and_then(|c| classes.get(&c)) else {
                return Vec::new();
            };
            let pick: Vec<StepRef> = (0..refs.len().min(512))
                .map(|_| refs[rng.below(refs.len() as u64) as usize])
                .collect();
            self.raw(&data.batch(pick.iter().map(|&r| data.step(r))))
        };
        let objectives = self.order.objectives().to_vec();
        let position = |o: Objective| objectives.iter().position(|&x| x == o);
        let other = sample(Some(StepClass::Other));
        let success = sample(position(Objective::Goal).map(|i| StepClass::First(i, true)));
        let collision = sample(position(Objective::Collision).map(|i| StepClass::First(i, false)));
        let mut anchored = Vec::new();
        for &class in classes.keys() {
            if let StepClass::First(i, positive) = class {
                let level = self.fit.levels.get(objectives[i]);
                anchored.push(ClassSample {
                    level: if positive { level } else { -level },
                    raw: sample(Some(class)),
                });
            }
        }
        self.calibration = Calibration::fit(
            self.fit.normalisation,
            &other,
            self.fit.levels.other,
            &anchored,
            Some(&success).filter(|v| !v.is_empty()).map(Vec::as_slice),
            Some(&collision)
                .filter(|v| !v.is_empty())
                .map(Vec::as_slice),
        );
    }

    /// Ranking accuracy on `n` state pairs and `n` segment pairs of the held-out episodes
    /// (a fixed seed, so successive reports compare like with like).
    pub fn accuracy(&mut self, data: &PreferenceData, n: usize) -> RankingAccuracy {
        let (_, held) = data.split(self.fit.held_out);
        let classes = data.classes(&self.order, &held);
        let mut rng = SplitMix64::new(4242);
        let sp = data.state_pairs(&self.order, &classes, n, Sampling::Uniform, &mut rng);
        let balanced = data.state_pairs(&self.order, &classes, n, Sampling::Stratified, &mut rng);
        let gp = data.segment_pairs(
            &self.order,
            &held,
            self.fit.segment_len,
            self.fit.whole_episodes,
            n,
            &mut rng,
        );
        let correct = |d: f32, label: f32| (d > 0.0) == (label == 1.0) && d != 0.0;
        let state_correct = |pairs: &[Pair<StepRef>]| {
            let mut ok = 0;
            for chunk in pairs.chunks(256) {
                let f = self
                    .raw(&data.batch(chunk.iter().flat_map(|p| [data.step(p.a), data.step(p.b)])));
                ok += chunk
                    .iter()
                    .enumerate()
                    .filter(|(i, p)| correct(f[2 * i] - f[2 * i + 1], p.label))
                    .count();
            }
            ok
        };
        let state_ok = state_correct(&sp);
        let balanced_ok = state_correct(&balanced);
        let mut seg_ok = 0;
        for chunk in gp.chunks(64) {
            let states = chunk
                .iter()
                .flat_map(|p| data.segment(p.a).iter().chain(data.segment(p.b)));
            let f = self.raw(&data.batch(states));
            let mut k = 0;
            for p in chunk {
                let mut sum = |len: usize| {
                    let s: f32 = f[k..k + len].iter().sum();
                    k += len;
                    s
                };
                let (a, b) = (sum(p.a.2), sum(p.b.2));
                seg_ok += correct(a - b, p.label) as usize;
            }
        }
        let rate = |ok: usize, n: usize| if n == 0 { 0.0 } else { ok as f64 / n as f64 };
        RankingAccuracy {
            state: rate(state_ok, sp.len()),
            state_balanced: rate(balanced_ok, balanced.len()),
            segment: rate(seg_ok, gp.len()),
            state_pairs: sp.len(),
            segment_pairs: gp.len(),
        }
    }
}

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

fn joint_only(batch: &StateBatch) -> StateBatch {
    let cols = batch.rows.cols;
    let mut data = Vec::with_capacity(batch.rows.rows * JOINT_DIM);
    for r in 0..batch.rows.rows {
        data.extend_from_slice(&batch.rows.data[r * cols..r * cols + JOINT_DIM]);
    }
    StateBatch {
        rows: Matrix::from_vec(batch.rows.rows, JOINT_DIM, data),
        groups: batch.groups.clone(),
    }
}

fn joint_only_owned(batch: StateBatch) -> StateBatch {
    if batch.rows.cols == JOINT_DIM {
        batch
    } else {
        joint_only(&batch)
    }
}

/// The predictor as a training reward: `f(s_{t+1})`, normalised. Shared behind a lock so
/// the trainer can refit it while policies hold it. It keeps scratch buffers for the
/// look-ahead's forward pass (a clone gets its own); a thread that finds them in use, when
/// one source is shared by several, computes with fresh ones instead of waiting.
#[derive(Debug)]
pub struct PredictorReward {
    predictor: Arc<RwLock<RewardPredictor>>,
    pool: Mutex<TapePool>,
}

impl PredictorReward {
    /// The reward backed by `predictor`.
    pub fn new(predictor: Arc<RwLock<RewardPredictor>>) -> Self {
        Self {
            predictor,
            pool: Mutex::default(),
        }
    }
}

impl Clone for PredictorReward {
    fn clone(&self) -> Self {
        Self::new(self.predictor.clone())
    }
}

impl RewardSource for PredictorReward {
    fn name(&self) -> String {
        let p = self.predictor.read().unwrap_or_else(|e| e.into_inner());
        format!("predictor({})", p.order.names())
    }
    fn needs_next_states(&self) -> bool {
        true
    }
    fn rewards(&self, transitions: &[Transition], next: Option<&StateBatch>, out: &mut Vec<f64>) {
        let next = next.expect("a predictor reward is always given the next states");
        debug_assert_eq!(next.len(), transitions.len());
        let p = self.predictor.read().unwrap_or_else(|e| e.into_inner());
        // Scratch buffers only: a caller that finds them in use (two threads sharing one
        // source) computes with fresh ones, with the same result.
        let start = out.len();
        match self.pool.try_lock() {
            Ok(mut pool) => out.extend(p.predict_pooled(next, &mut pool)),
            Err(_) => out.extend(p.predict(next)),
        }
        if p.fit.nonterminal_max.is_some() {
            for (r, t) in out[start..].iter_mut().zip(transitions) {
                *r = p.step_reward(*r, &t.outcome);
            }
        }
    }
}
