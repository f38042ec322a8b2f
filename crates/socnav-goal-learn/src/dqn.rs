//! Deep Q-learning (paper II.B): a Q-network over a discrete set of (v, omega) commands,
//! experience replay, a target network copied every `target_update` steps, epsilon-greedy
//! exploration decaying linearly, double-DQN targets, and the per-frame reward of
//! [`RewardParams`](socnav_goal::RewardParams) (paper eq. 1 plus terminal rewards).
//!
//! Terminated (goal, collision) and truncated (timeout) episodes are kept apart: a timeout
//! still bootstraps from the next state. Every `eval_every` steps the greedy policy runs
//! `eval_episodes` fixed episodes: the learning curves of paper fig. 5 (distance to reach
//! the goal, collision-free distance) come from these points.

//!
//! The settings are in [`crate::dqn_config`], the trained network as a controller in
//! [`crate::dqn_controller`].

use crate::controller::run_episode;
use crate::dqn_controller::argmax;
use crate::error::LearnError;
use crate::features::{sl_features, sl_width};
use crate::net::Net;
use crate::summary::Summary;
use serde::Serialize;
use socnav_goal::{GoalMap, GoalOutcome, GoalWorld};
use socnav_nn::Adam;
use socnav_nn::SplitMix64;
use std::sync::Arc;

pub use crate::dqn_config::DqnConfig;
pub use crate::dqn_controller::DqnController;

/// One greedy evaluation point of the learning curves.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurvePoint {
    /// Environment steps trained so far.
    pub steps: usize,
    /// Training episodes so far.
    pub episodes: usize,
    /// Exploration rate at this point.
    pub epsilon: f64,
    /// The evaluation's summary (mean of `eval_episodes` runs).
    pub summary: Summary,
}

/// One training episode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrainEpisode {
    /// Episode number.
    pub episode: usize,
    /// Steps trained when it ended.
    pub steps: usize,
    /// Map name.
    pub map: String,
    /// Outcome.
    pub outcome: GoalOutcome,
    /// Path length, metres.
    pub distance: f64,
    /// Sum of rewards.
    pub return_: f64,
}

/// What DQN training produced.
#[derive(Clone, Debug)]
pub struct DqnOutcome {
    /// The controller at the end of training.
    pub controller: DqnController,
    /// The controller at the best evaluation point (highest success rate, then shortest
    /// distance), and the steps it had trained; DQN's greedy policy swings between
    /// evaluations, so this is the one to keep.
    pub best: (usize, DqnController),
    /// Greedy evaluation points.
    pub curve: Vec<CurvePoint>,
    /// Every training episode.
    pub episodes: Vec<TrainEpisode>,
}

struct Replay {
    width: usize,
    cap: usize,
    s: Vec<f32>,
    s2: Vec<f32>,
    a: Vec<u16>,
    r: Vec<f32>,
    done: Vec<bool>,
    next: usize,
    len: usize,
}

impl Replay {
    fn new(width: usize, cap: usize) -> Self {
        Self {
            width,
            cap,
            s: vec![0.0; width * cap],
            s2: vec![0.0; width * cap],
            a: vec![0; cap],
            r: vec![0.0; cap],
            done: vec![false; cap],
            next: 0,
            len: 0,
        }
    }

    fn push(&mut self, s: &[f32], a: usize, r: f32, s2: &[f32], done: bool) {
        let (w, k) = (self.width, self.next);
        self.s[k * w..(k + 1) * w].copy_from_slice(s);
        self.s2[k * w..(k + 1) * w].copy_from_slice(s2);
        self.a[k] = a as u16;
        self.r[k] = r;
        self.done[k] = done;
        self.next = (self.next + 1) % self.cap;
        self.len = (self.len + 1).min(self.cap);
    }
}

/// Seeds of the fixed greedy evaluation episodes (disjoint from training seeds).
pub const EVAL_SEED_BASE: u64 = 900_000;

/// Trains a Q-network on `maps` (training episodes cycle through them). `on_step(steps)`
/// is called every 1000 steps and `on_point` at each evaluation.
pub fn train_dqn(
    maps: &[Arc<GoalMap>],
    cfg: &DqnConfig,
    mut on_step: impl FnMut(usize),
    mut on_point: impl FnMut(&CurvePoint),
) -> Result<DqnOutcome, LearnError> {
    cfg.validate()?;
    if maps.is_empty() {
        return Err(LearnError::Config {
            field: "maps",
            value: "none".into(),
            allowed: "at least one map",
        });
    }
    let actions = cfg.actions();
    let layout = cfg.layout.clone();
    let width = sl_width(layout.angles.len(), usize::from(cfg.history));
    let distance_scale = maps
        .iter()
        .map(|m| socnav_goal::distance_scale(m))
        .fold(0.0, f64::max);
    let mut net = Net::new(width, &cfg.hidden, actions.len(), cfg.seed);
    let mut target = net.clone();
    let mut adam = Adam::new(&net.params, cfg.lr as f32);
    let mut replay = Replay::new(width, cfg.replay);
    let mut rng = SplitMix64::new(cfg.seed.wrapping_mul(0x2545_f491_4f6c_dd1d).wrapping_add(7));
    let (mut steps, mut episode) = (0usize, 0usize);
    let mut curve = Vec::new();
    let mut episodes = Vec::new();
    let mut best: Option<(f64, usize, Net)> = None;
    let decay_steps = (cfg.steps as f64 * cfg.eps_fraction).max(1.0);
    let epsilon_at = |s: usize| {
        cfg.eps_start + (cfg.eps_end - cfg.eps_start) * (s as f64 / decay_steps).min(1.0)
    };
    let evaluate = |net: &Net| -> Summary {
        let mut c = DqnController {
            net: net.clone(),
            layout: layout.clone(),
            distance_scale,
            actions: actions.clone(),
            history: cfg.history,
            past: Default::default(),
        };
        let results: Vec<_> = (0..cfg.eval_episodes)
            .map(|i| {
                run_episode(
                    &maps[i % maps.len()],
                    EVAL_SEED_BASE + i as u64,
                    &mut c,
                    None,
                )
            })
            .collect();
        Summary::of(&results)
    };
    while steps < cfg.steps {
        let map = &maps[episode % maps.len()];
        let mut world = GoalWorld::new(
            Arc::clone(map),
            cfg.seed
                .wrapping_mul(1_000_003)
                .wrapping_add(episode as u64),
        );
        let mut obs = world.observe(&layout);
        let frames = usize::from(cfg.history);
        let mut feats = sl_features(&obs, &[], distance_scale, layout.range, frames);
        let mut ret = 0.0;
        while !world.outcome.is_terminal() && steps < cfg.steps {
            let eps = epsilon_at(steps);
            let a = if rng.next_f64() < eps {
                rng.below(actions.len() as u64) as usize
            } else {
                argmax(&net.forward(&feats, 1))
            };
            let info = world.step(actions[a]);
            let obs2 = world.observe(&layout);
            let feats2 = sl_features(
                &obs2,
                std::slice::from_ref(&obs),
                distance_scale,
                layout.range,
                frames,
            );
            let r = cfg.reward.frame(&obs, &obs2, info.outcome, layout.range);
            ret += r;
            let terminated = matches!(info.outcome, GoalOutcome::Reached | GoalOutcome::Collision);
            replay.push(&feats, a, r as f32, &feats2, terminated);
            obs = obs2;
            feats = feats2;
            steps += 1;
            if steps >= cfg.warmup && replay.len >= cfg.batch {
                learn(&mut net, &target, &replay, cfg, &mut rng, &mut adam);
            }
            if steps % cfg.target_update == 0 {
                target.params.copy_from(&net.params);
            }
            if steps % 1000 == 0 {
                on_step(steps);
            }
            if steps % cfg.eval_every == 0 || steps == cfg.steps {
                let p = CurvePoint {
                    steps,
                    episodes: episode + 1,
                    epsilon: eps,
                    summary: evaluate(&net),
                };
                let d = if p.summary.distance_mean.is_finite() {
                    p.summary.distance_mean
                } else {
                    1e3
                };
                let score = p.summary.success_rate - 1e-4 * d;
                if best.as_ref().is_none_or(|b| score > b.0) {
                    best = Some((score, steps, net.clone()));
                }
                on_point(&p);
                curve.push(p);
            }
        }
        episodes.push(TrainEpisode {
            episode,
            steps,
            map: map.name.clone(),
            outcome: world.outcome,
            distance: world.distance,
            return_: ret,
        });
        episode += 1;
    }
    let (best_steps, best_net) = best.map_or((steps, net.clone()), |b| (b.1, b.2));
    let best = (
        best_steps,
        DqnController {
            net: best_net,
            layout: layout.clone(),
            distance_scale,
            actions: actions.clone(),
            history: cfg.history,
            past: Default::default(),
        },
    );
    Ok(DqnOutcome {
        controller: DqnController {
            net,
            layout,
            distance_scale,
            actions,
            history: cfg.history,
            past: Default::default(),
        },
        best,
        curve,
        episodes,
    })
}

fn learn(
    net: &mut Net,
    target: &Net,
    replay: &Replay,
    cfg: &DqnConfig,
    rng: &mut SplitMix64,
    adam: &mut Adam,
) {
    let (w, b) = (replay.width, cfg.batch);
    let n_act = net.output;
    let idx: Vec<usize> = (0..b)
        .map(|_| rng.below(replay.len as u64) as usize)
        .collect();
    let mut s = Vec::with_capacity(b * w);
    let mut s2 = Vec::with_capacity(b * w);
    for &k in &idx {
        s.extend_from_slice(&replay.s[k * w..(k + 1) * w]);
        s2.extend_from_slice(&replay.s2[k * w..(k + 1) * w]);
    }
    let q = net.forward(&s, b);
    let q_next_online = net.forward(&s2, b);
    let q_next_target = target.forward(&s2, b);
    let mut tgt = q.clone();
    for (row, &k) in idx.iter().enumerate() {
        let next = &q_next_online[row * n_act..(row + 1) * n_act];
        let a_star = argmax(next);
        let boot = if replay.done[k] {
            0.0
        } else {
            cfg.gamma as f32 * q_next_target[row * n_act + a_star]
        };
        tgt[row * n_act + replay.a[k] as usize] = replay.r[k] + boot;
    }
    net.fit_step(&s, b, tgt, b as f32, adam);
}
