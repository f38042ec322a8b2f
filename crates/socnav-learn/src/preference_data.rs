//! What the reward predictor is fitted on (`spec/sarl-f.md` section 4): stored steps (the
//! state after the step and its reward vector) grouped by episode, and the pairs drawn from
//! them — state pairs and trajectory-segment pairs, labelled by an objective order, ties
//! skipped.
//!
//! Crowd episodes are dominated by uneventful steps, so a uniform pair draw is almost always
//! a tie of two "Other" steps. Pairs are drawn *stratified*: each side's step class (the first
//! objective of the order on which the step is non-zero, and its sign; or Other) is chosen
//! uniformly among the classes present, then a step within it. Held-out accuracy uses the
//! same sampler on held-out episodes. Segments end at their episode's end half of the time,
//! so that terminal steps (goal, collision) appear in segment pairs as often as in state pairs.

use crate::rollout::Rollout;
use crate::state::StateBatch;
use socnav_mo::ObjectiveOrder;
use socnav_nn::SplitMix64;
use socnav_sim::RewardVector;
use std::cmp::Ordering;
use std::collections::BTreeMap;

/// One stored step: the state after it (the predictor's input) and its reward vector.
#[derive(Clone, Debug, PartialEq)]
pub struct PreferenceStep {
    /// Transformed next-state rows (one per human).
    pub rows: Vec<f32>,
    /// Humans in the state.
    pub humans: usize,
    /// The step's reward vector.
    pub vector: RewardVector,
}

/// Steps grouped by episode, bounded (oldest episodes are dropped first).
#[derive(Clone, Debug)]
pub struct PreferenceData {
    width: usize,
    max_steps: usize,
    episodes: std::collections::VecDeque<Vec<PreferenceStep>>,
    steps: usize,
    /// Episodes ever added (ids stay stable while old ones are dropped).
    added: u64,
}

/// A class of steps for stratified sampling: the position in the order of the first
/// non-zero objective and its sign, or `Other` (zero on every listed objective).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum StepClass {
    /// Non-zero on the objective at this position of the order (positive or not).
    First(usize, bool),
    /// Zero on every objective of the order.
    Other,
}

/// Classifies a step under an order.
pub fn classify(order: &ObjectiveOrder, v: &RewardVector) -> StepClass {
    order
        .objectives()
        .iter()
        .position(|&o| v.get(o) != 0.0)
        .map_or(StepClass::Other, |i| {
            StepClass::First(i, v.get(order.objectives()[i]) > 0.0)
        })
}

/// How the two sides of a state pair are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// Each side's class uniformly among the classes present, then a step in it (training:
    /// rare classes are seen as often as common ones).
    Stratified,
    /// Steps uniformly (the natural distribution of untied pairs).
    Uniform,
}

/// A labelled pair of samples: `label` is 1 when the first is preferred.
#[derive(Clone, Debug, PartialEq)]
pub struct Pair<T> {
    /// First side.
    pub a: T,
    /// Second side.
    pub b: T,
    /// 1.0 when `a` is preferred to `b`, else 0.0.
    pub label: f32,
}

/// A step's address: (episode slot, step index).
pub type StepRef = (usize, usize);

/// A segment's address: (episode slot, first step, length).
pub type SegmentRef = (usize, usize, usize);

impl PreferenceData {
    /// Empty data for rows of `width`, keeping at most `max_steps` steps.
    pub fn new(width: usize, max_steps: usize) -> Self {
        Self {
            width,
            max_steps: max_steps.max(1),
            episodes: Default::default(),
            steps: 0,
            added: 0,
        }
    }

    /// Row width.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Episodes stored.
    pub fn episodes(&self) -> usize {
        self.episodes.len()
    }

    /// Steps stored.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Episodes ever added.
    pub fn added(&self) -> u64 {
        self.added
    }

    /// Restores the count of episodes ever added (checkpoints; keeps the held-out split).
    pub fn set_added(&mut self, added: u64) {
        self.added = added.max(self.episodes.len() as u64);
    }

    /// The steps of one stored episode.
    pub fn episode(&self, slot: usize) -> &[PreferenceStep] {
        &self.episodes[slot]
    }

    /// Adds a finished rollout (each step with the state after it).
    pub fn push_rollout(&mut self, r: &Rollout) {
        let mut steps = Vec::with_capacity(r.steps.len());
        for (i, v) in r.vectors.iter().enumerate() {
            let (rows, humans) = match r.steps.get(i + 1) {
                Some(next) => (next.rows.clone(), next.humans),
                None => (r.final_rows.clone(), r.final_rows.len() / self.width.max(1)),
            };
            steps.push(PreferenceStep {
                rows,
                humans,
                vector: *v,
            });
        }
        self.push_episode(steps);
    }

    /// Adds one episode's steps.
    pub fn push_episode(&mut self, steps: Vec<PreferenceStep>) {
        if steps.is_empty() {
            return;
        }
        self.steps += steps.len();
        self.episodes.push_back(steps);
        self.added += 1;
        while self.steps > self.max_steps && self.episodes.len() > 1 {
            let old = self.episodes.pop_front().expect("non-empty");
            self.steps -= old.len();
        }
    }

    /// Splits the stored episodes into (fit, held-out) slots: every `k`-th episode by id is
    /// held out, `k = round(1 / fraction)` (stable as episodes are added and dropped).
    pub fn split(&self, held_out_fraction: f64) -> (Vec<usize>, Vec<usize>) {
        let k = if held_out_fraction <= 0.0 {
            u64::MAX
        } else {
            (1.0 / held_out_fraction).round().max(2.0) as u64
        };
        let first_id = self.added - self.episodes.len() as u64;
        (0..self.episodes.len()).partition(|&s| (first_id + s as u64) % k != k - 1)
    }

    /// The steps of `slots` by class under `order`.
    pub fn classes(
        &self,
        order: &ObjectiveOrder,
        slots: &[usize],
    ) -> BTreeMap<StepClass, Vec<StepRef>> {
        let mut out: BTreeMap<StepClass, Vec<StepRef>> = BTreeMap::new();
        for &e in slots {
            for (i, s) in self.episodes[e].iter().enumerate() {
                out.entry(classify(order, &s.vector))
                    .or_default()
                    .push((e, i));
            }
        }
        out
    }

    /// `n` labelled, untied state pairs (fewer if the classes allow no untied pair, e.g.
    /// only Other steps). [`Sampling::Stratified`] picks each side's class uniformly first;
    /// [`Sampling::Uniform`] picks steps uniformly (the spec's definition, used for the
    /// reported accuracy).
    pub fn state_pairs(
        &self,
        order: &ObjectiveOrder,
        classes: &BTreeMap<StepClass, Vec<StepRef>>,
        n: usize,
        sampling: Sampling,
        rng: &mut SplitMix64,
    ) -> Vec<Pair<StepRef>> {
        let all: Vec<StepRef>;
        let keys: Vec<&Vec<StepRef>> = match sampling {
            Sampling::Stratified => classes.values().collect(),
            Sampling::Uniform => {
                all = classes.values().flatten().copied().collect();
                if all.is_empty() {
                    Vec::new()
                } else {
                    vec![&all]
                }
            }
        };
        let mut out = Vec::with_capacity(n);
        if keys.is_empty() {
            return out;
        }
        let mut attempts = 0;
        while out.len() < n && attempts < 20 * n.max(1) {
            attempts += 1;
            let pick = |rng: &mut SplitMix64| {
                let c = keys[rng.below(keys.len() as u64) as usize];
                c[rng.below(c.len() as u64) as usize]
            };
            let (a, b) = (pick(rng), pick(rng));
            let (va, vb) = (&self.step(a).vector, &self.step(b).vector);
            match order.compare(va, vb) {
                Ordering::Equal => continue,
                ord => out.push(Pair {
                    a,
                    b,
                    label: (ord == Ordering::Greater) as u8 as f32,
                }),
            }
        }
        out
    }

    /// `n` *tied* state pairs (label 0.5): two steps of one class that the order cannot
    /// tell apart, mostly two uneventful steps. Ties are what keeps the predictor flat where
    /// the order is indifferent: without them f is unconstrained among Other steps, and
    /// its spread there becomes a per-step reward the learner can farm (see
    /// `reward_predictor`).
    pub fn tied_state_pairs(
        &self,
        order: &ObjectiveOrder,
        classes: &BTreeMap<StepClass, Vec<StepRef>>,
        n: usize,
        rng: &mut SplitMix64,
    ) -> Vec<Pair<StepRef>> {
        let keys: Vec<&Vec<StepRef>> = classes.values().collect();
        let mut out = Vec::with_capacity(n);
        if keys.is_empty() {
            return out;
        }
        let mut attempts = 0;
        while out.len() < n && attempts < 20 * n.max(1) {
            attempts += 1;
            let c = keys[rng.below(keys.len() as u64) as usize];
            let (a, b) = (
                c[rng.below(c.len() as u64) as usize],
                c[rng.below(c.len() as u64) as usize],
            );
            if a != b
                && order.compare(&self.step(a).vector, &self.step(b).vector) == Ordering::Equal
            {
                out.push(Pair { a, b, label: 0.5 });
            }
        }
        out
    }

    /// `n` labelled, untied pairs of segments of up to `len` steps from `slots`; each side
    /// is a whole episode with probability `whole` (the spec's "also whole episodes").
    pub fn segment_pairs(
        &self,
        order: &ObjectiveOrder,
        slots: &[usize],
        len: usize,
        whole: f64,
        n: usize,
        rng: &mut SplitMix64,
    ) -> Vec<Pair<SegmentRef>> {
        let mut out = Vec::with_capacity(n);
        if slots.is_empty() {
            return out;
        }
        let segment = |rng: &mut SplitMix64| {
            let e = slots[rng.below(slots.len() as u64) as usize];
            let total = self.episodes[e].len();
            if rng.next_f64() < whole {
                return (e, 0, total);
            }
            let l = len.clamp(1, total);
            let start = if rng.next_f64() < 0.5 {
                total - l
            } else {
                rng.below((total - l + 1) as u64) as usize
            };
            (e, start, l)
        };
        let mut attempts = 0;
        while out.len() < n && attempts < 20 * n.max(1) {
            attempts += 1;
            let (a, b) = (segment(rng), segment(rng));
            let va: Vec<RewardVector> = self.segment(a).iter().map(|s| s.vector).collect();
            let vb: Vec<RewardVector> = self.segment(b).iter().map(|s| s.vector).collect();
            match order.compare_trajectories(&va, &vb) {
                Ordering::Equal => continue,
                ord => out.push(Pair {
                    a,
                    b,
                    label: (ord == Ordering::Greater) as u8 as f32,
                }),
            }
        }
        out
    }

    /// One step.
    pub fn step(&self, (e, i): StepRef) -> &PreferenceStep {
        &self.episodes[e][i]
    }

    /// One segment's steps.
    pub fn segment(&self, (e, start, len): SegmentRef) -> &[PreferenceStep] {
        &self.episodes[e][start..start + len]
    }

    /// The states of `steps` as one batch, in order.
    pub fn batch<'a>(&self, steps: impl IntoIterator<Item = &'a PreferenceStep>) -> StateBatch {
        let mut data = Vec::new();
        let mut sizes = Vec::new();
        for s in steps {
            data.extend_from_slice(&s.rows);
            sizes.push(s.humans);
        }
        StateBatch::new(data, self.width, &sizes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(collision: f64, discomfort: f64, goal: f64) -> PreferenceStep {
        PreferenceStep {
            rows: vec![0.0; 2],
            humans: 1,
            vector: RewardVector {
                collision,
                discomfort,
                goal,
                ..Default::default()
            },
        }
    }

    fn data() -> PreferenceData {
        let mut d = PreferenceData::new(2, 1000);
        for e in 0..10 {
            let mut steps = vec![step(0.0, 0.0, 0.0); 6];
            steps[2] = step(0.0, -0.01 * (e + 1) as f64, 0.0);
            steps[5] = if e % 2 == 0 {
                step(0.0, 0.0, 1.0)
            } else {
                step(-1.0, 0.0, 0.0)
            };
            d.push_episode(steps);
        }
        d
    }

    #[test]
    fn pairs_are_untied_and_labelled_by_the_order() {
        let d = data();
        let order = ObjectiveOrder::sarl_f_default();
        let (fit, _) = d.split(0.2);
        let classes = d.classes(&order, &fit);
        assert_eq!(classes.len(), 4, "collision, discomfort, goal and other");
        let mut rng = SplitMix64::new(1);
        let pairs = d.state_pairs(&order, &classes, 200, Sampling::Stratified, &mut rng);
        assert_eq!(pairs.len(), 200);
        for p in &pairs {
            let ord = order.compare(&d.step(p.a).vector, &d.step(p.b).vector);
            assert_ne!(ord, Ordering::Equal);
            assert_eq!(p.label == 1.0, ord == Ordering::Greater);
        }
        let segs = d.segment_pairs(&order, &fit, 3, 0.0, 100, &mut rng);
        assert_eq!(segs.len(), 100);
        assert!(segs.iter().all(|p| p.a.2 == 3 && p.b.2 == 3));
        let whole = d.segment_pairs(&order, &fit, 3, 1.0, 20, &mut rng);
        assert!(whole.iter().all(|p| p.a.1 == 0 && p.a.2 == 6 && p.b.2 == 6));
    }

    #[test]
    fn held_out_episodes_are_disjoint_and_stable_when_old_ones_drop() {
        let mut d = data();
        let (fit, held) = d.split(0.2);
        assert_eq!((fit.len(), held.len()), (8, 2));
        assert!(fit.iter().all(|s| !held.contains(s)));
        // Dropping the oldest episodes keeps each episode on its side.
        let held_ids: Vec<u64> = held.iter().map(|&s| s as u64).collect();
        let mut small = PreferenceData::new(2, 6 * 8);
        for e in 0..10 {
            small.push_episode(d.episode(e).to_vec());
        }
        let (_, held2) = small.split(0.2);
        let first = small.added() - small.episodes() as u64;
        let ids2: Vec<u64> = held2.iter().map(|&s| first + s as u64).collect();
        assert!(ids2.iter().all(|id| held_ids.contains(id)), "{ids2:?}");
        d.push_episode(Vec::new());
        assert_eq!(d.episodes(), 10, "empty episodes are not stored");
    }

    #[test]
    fn only_ties_yield_no_pairs_instead_of_looping() {
        let mut d = PreferenceData::new(2, 100);
        d.push_episode(vec![step(0.0, 0.0, 0.0); 5]);
        let order = ObjectiveOrder::sarl_f_default();
        let classes = d.classes(&order, &[0]);
        let mut rng = SplitMix64::new(2);
        assert!(
            d.state_pairs(&order, &classes, 10, Sampling::Uniform, &mut rng)
                .is_empty()
        );
        assert!(
            d.state_pairs(&order, &classes, 10, Sampling::Stratified, &mut rng)
                .is_empty()
        );
        assert!(
            d.segment_pairs(&order, &[0], 2, 0.5, 10, &mut rng)
                .is_empty()
        );
    }
}
