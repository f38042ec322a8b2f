//! Deep Q-learning (paper II.B): a Q-network over a discrete set of (v, omega) commands,
//! experience replay, a target network copied every `target_update` steps, epsilon-greedy
//! exploration decaying linearly, double-DQN targets, and the per-frame reward of
//! [`RewardParams`] (paper eq. 1 plus terminal rewards).
//!
//! Terminated (goal, collision) and truncated (timeout) episodes are kept apart: a timeout
//! still bootstraps from the next state. Every `eval_every` steps the greedy policy runs
//! `eval_episodes` fixed episodes: the learning curves of paper fig. 5 (distance to reach
//! the goal, collision-free distance) come from these points.

use crate::adam::Adam;
use crate::controller::{GoalController, Summary, run_episode};
use crate::error::{LearnError, check, check_hidden};
use crate::features::{sl_features, sl_width};
use crate::model_meta::ModelMeta;
use crate::net::Net;
use serde::{Deserialize, Serialize};
use socnav_goal::{
    Command, GoalMap, GoalOutcome, GoalWorld, Observation, RewardParams, SensorLayout,
};
use socnav_nn::SplitMix64;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// DQN settings; each default says where it comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DqnConfig {
    /// Hidden widths. Default [64, 64] (the inputs are only 5 numbers).
    pub hidden: Vec<usize>,
    /// Environment steps. Default 150000 (a few minutes on one core).
    pub steps: usize,
    /// Replay batch. Default 64.
    pub batch: usize,
    /// Adam learning rate. Default 5e-4.
    pub lr: f64,
    /// Discount per step (0.2 s). Default 0.98 (horizon of about 10 s).
    pub gamma: f64,
    /// Replay capacity. Default 100000.
    pub replay: usize,
    /// Steps before learning starts. Default 2000.
    pub warmup: usize,
    /// Target network copy period, steps. Default 1000.
    pub target_update: usize,
    /// Initial exploration rate. Default 1.
    pub eps_start: f64,
    /// Final exploration rate. Default 0.05.
    pub eps_end: f64,
    /// Share of the steps over which epsilon decays. Default 0.4.
    pub eps_fraction: f64,
    /// Greedy evaluation period, steps. Default 5000.
    pub eval_every: usize,
    /// Episodes per evaluation point, cycling through the maps (the paper averages 10;
    /// 40 = 10 per shipped map, which also makes the best-model choice less noisy). Default 40.
    pub eval_episodes: usize,
    /// Linear velocities of the action set, m/s. Default [0.2, 0.5, 1.0].
    pub v_actions: Vec<f64>,
    /// Angular velocities of the action set, rad/s. Default [-2, -1, 0, 1, 2].
    pub omega_actions: Vec<f64>,
    /// The sensors (default: the paper's three rays fanned ahead).
    pub layout: SensorLayout,
    /// Reward weights.
    pub reward: RewardParams,
    /// Also feed each reading's change since the previous frame (as the supervised
    /// model's `history`). Default false (the paper's inputs).
    pub history: bool,
    /// Seed of initialisation, exploration, replay sampling and training episodes.
    pub seed: u64,
}

impl Default for DqnConfig {
    fn default() -> Self {
        Self {
            hidden: vec![64, 64],
            steps: 150_000,
            batch: 64,
            lr: 5e-4,
            gamma: 0.98,
            replay: 100_000,
            warmup: 2000,
            target_update: 1000,
            eps_start: 1.0,
            eps_end: 0.05,
            eps_fraction: 0.4,
            eval_every: 5000,
            eval_episodes: 40,
            v_actions: vec![0.2, 0.5, 1.0],
            omega_actions: vec![-2.0, -1.0, 0.0, 1.0, 2.0],
            layout: SensorLayout::front3(),
            reward: RewardParams::default(),
            history: false,
            seed: 0,
        }
    }
}

impl DqnConfig {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), LearnError> {
        check_hidden(&self.hidden)?;
        check(
            (1..=100_000_000).contains(&self.steps),
            "steps",
            self.steps,
            "1..=100000000",
        )?;
        check(
            (1..=4096).contains(&self.batch),
            "batch",
            self.batch,
            "1..=4096",
        )?;
        check(
            self.lr.is_finite() && self.lr > 0.0 && self.lr <= 1.0,
            "lr",
            self.lr,
            "(0, 1]",
        )?;
        check(
            (0.0..1.0).contains(&self.gamma),
            "gamma",
            self.gamma,
            "[0, 1)",
        )?;
        check(self.replay >= self.batch, "replay", self.replay, ">= batch")?;
        check(
            self.target_update >= 1,
            "target_update",
            self.target_update,
            ">= 1",
        )?;
        check(
            (0.0..=1.0).contains(&self.eps_start) && (0.0..=1.0).contains(&self.eps_end),
            "eps_start/eps_end",
            format!("{}/{}", self.eps_start, self.eps_end),
            "[0, 1]",
        )?;
        check(
            self.eps_fraction > 0.0 && self.eps_fraction <= 1.0,
            "eps_fraction",
            self.eps_fraction,
            "(0, 1]",
        )?;
        check(
            self.eval_every >= 1 && self.eval_episodes >= 1,
            "eval_every/eval_episodes",
            format!("{}/{}", self.eval_every, self.eval_episodes),
            ">= 1",
        )?;
        let n = self.v_actions.len() * self.omega_actions.len();
        check(
            (1..=256).contains(&n)
                && self
                    .v_actions
                    .iter()
                    .chain(&self.omega_actions)
                    .all(|v| v.is_finite()),
            "v_actions x omega_actions",
            n,
            "1..=256 finite actions",
        )?;
        self.layout.validate().map_err(|m| LearnError::Config {
            field: "layout",
            value: m,
            allowed: "a valid sensor layout",
        })?;
        self.reward.validate().map_err(|m| LearnError::Config {
            field: "reward",
            value: m,
            allowed: "finite weights, beta > 0",
        })
    }

    /// The action set, v-major.
    pub fn actions(&self) -> Vec<Command> {
        self.v_actions
            .iter()
            .flat_map(|&v| {
                self.omega_actions
                    .iter()
                    .map(move |&omega| Command { v, omega })
            })
            .collect()
    }
}

/// The greedy Q-network controller.
#[derive(Clone, Debug)]
pub struct DqnController {
    /// Q-network.
    pub net: Net,
    /// Sensors.
    pub layout: SensorLayout,
    /// Goal-distance normalisation, metres.
    pub distance_scale: f64,
    /// The discrete commands, one per network output.
    pub actions: Vec<Command>,
    /// Whether reading changes are inputs.
    pub history: bool,
    /// The previous observation of the episode (with `history`).
    pub past: std::collections::VecDeque<Observation>,
}

fn argmax(q: &[f32]) -> usize {
    let mut best = 0;
    for (i, v) in q.iter().enumerate() {
        if *v > q[best] {
            best = i;
        }
    }
    best
}

impl DqnController {
    /// The greedy action index for a feature vector.
    pub fn greedy(&self, features: &[f32]) -> usize {
        argmax(&self.net.forward(features, 1))
    }

    /// Saves weights, layout, scale and actions.
    pub fn save(&self, path: &Path) -> Result<(), LearnError> {
        let mut m = BTreeMap::new();
        m.insert("kind".into(), "dqn".into());
        m.insert(
            "layout".into(),
            serde_json::to_string(&self.layout).unwrap_or_default(),
        );
        m.insert("distance_scale".into(), self.distance_scale.to_string());
        m.insert(
            "actions".into(),
            serde_json::to_string(&self.actions).unwrap_or_default(),
        );
        m.insert("history".into(), self.history.to_string());
        self.net.save(path, m)
    }

    /// Loads a model saved by [`DqnController::save`].
    pub fn load(path: &Path) -> Result<Self, LearnError> {
        let (net, m) = Net::load(path)?;
        let m = ModelMeta::new(path, m);
        m.expect_kind("dqn", "a DQN model")?;
        let layout: SensorLayout = m.json("layout")?;
        let actions: Vec<Command> = m.json("actions")?;
        let distance_scale: f64 = m.number("distance_scale")?;
        let history = m.flag("history");
        if net.input != sl_width(layout.angles.len(), usize::from(history))
            || net.output != actions.len()
        {
            return Err(m.error(
                "actions",
                format!(
                    "{} rays and {} actions do not fit a network of {} inputs and {} outputs",
                    layout.angles.len(),
                    actions.len(),
                    net.input,
                    net.output
                ),
            ));
        }
        Ok(Self {
            net,
            layout,
            distance_scale,
            actions,
            history,
            past: Default::default(),
        })
    }
}

impl crate::controller::SensingController for DqnController {
    fn layout(&self) -> &SensorLayout {
        &self.layout
    }

    fn start(&mut self) {
        self.past.clear();
    }

    fn act_observed(&mut self, obs: Observation, limits: socnav_goal::DriveLimits) -> Command {
        let f = crate::features::step_features(
            obs,
            &mut self.past,
            self.distance_scale,
            self.layout.range,
            usize::from(self.history),
        );
        limits.clamp(self.actions[self.greedy(&f)])
    }
}

impl GoalController for DqnController {
    fn reset(&mut self, _world: &GoalWorld) {
        crate::controller::SensingController::start(self);
    }

    fn act(&mut self, world: &GoalWorld) -> Command {
        let obs = world.observe(&self.layout);
        crate::controller::SensingController::act_observed(self, obs, world.map().robot.limits())
    }
}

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
