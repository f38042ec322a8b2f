//! Fitting the reward predictor: SGD steps on state, tied and segment pairs drawn from
//! the preference data (the losses of `crate::reward_predictor`), the recalibration into
//! the training reward after each fit, and the held-out ranking accuracy.

use crate::preference_data::{Pair, PreferenceData, Sampling, SegmentRef, StepClass, StepRef};
use crate::reward_calibration::{Calibration, ClassSample};
use crate::reward_predictor_model::{RankingAccuracy, RewardPredictor, joint_only_owned};
use socnav_nn::{Groups, SplitMix64, Tape};
use socnav_sim::Objective;
use std::collections::BTreeMap;
use std::sync::Arc;

impl RewardPredictor {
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
