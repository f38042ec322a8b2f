//! Supervised learning from demonstrations (paper II.A): a regressor observation ->
//! (v, omega), trained with a train/test split *by episode* (frames of one episode never
//! fall on both sides), reported as the RMSE of v and omega on the test episodes.
//!
//! Inputs are the observation's features (goal distance / map diagonal, heading error / pi,
//! readings / range); targets are v / v_max and omega / omega_max, so both outputs weigh
//! the same in the loss. By default omega is classified over bins and v regressed
//! ([`CommandHead`]): the reported RMSE is of the decoded command either way.

use crate::adam::Adam;
use crate::command_head::CommandHead;
use crate::controller::{GoalController, SensingController};
use crate::error::{LearnError, check};
use crate::net::Net;
use serde::{Deserialize, Serialize};
use socnav_goal::{Command, DemoFrame, Demos, DriveLimits, GoalWorld, Observation, SensorLayout};
use socnav_nn::SplitMix64;
use std::collections::BTreeMap;
use std::path::Path;

/// Supervised training settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SlConfig {
    /// Hidden layer widths. Default [64, 64].
    pub hidden: Vec<usize>,
    /// Passes over the training frames. Default 40.
    pub epochs: usize,
    /// Frames per batch. Default 128.
    pub batch: usize,
    /// Adam learning rate. Default 1e-3.
    pub lr: f64,
    /// Share of episodes held out for testing, in (0, 0.9]. Default 0.2.
    pub test_fraction: f64,
    /// Omega classes (0: plain regression of omega); see [`CommandHead`]. Default 21.
    pub omega_bins: usize,
    /// v classes over [0, v_max] (0: plain regression of v, the default); see
    /// [`CommandHead`]. Needs demonstrations that never reverse.
    pub v_bins: usize,
    /// With `v_bins`: decode v as this quantile of its class distribution (0: around the
    /// most likely class, the default); see [`CommandHead`]. In [0, 1).
    pub v_quantile: f64,
    /// Classify (v, omega) as one pair over the `v_bins x omega_bins` grid (both > 0,
    /// `v_quantile` 0) instead of each on its own; see [`CommandHead`]. Default false.
    pub joint: bool,
    /// Also feed how each reading changed since the previous frame (how fast obstacles
    /// approach, which a single frame cannot show). Default false (the paper's inputs).
    pub history: bool,
    /// Also feed the command executed in the previous frame (v / v_max, omega /
    /// omega_max; zeros at the start, where the robot stands), what wheel odometry
    /// reports on a real robot. With `history` it separates the robot's own approach
    /// from an obstacle's. Default false.
    pub odometry: bool,
    /// Extra loss weight of frames near obstacles: a frame weighs
    /// `1 + near_weight * exp(-d / near_distance)`, d its smallest reading, so the rare
    /// frames where a wrong command collides count more than the many in free space.
    /// Default 0 (every frame weighs 1).
    pub near_weight: f64,
    /// Distance scale of `near_weight`, metres, in (0, 10]. Default 0.5.
    pub near_distance: f64,
    /// Seed of initialisation, split and shuffling.
    pub seed: u64,
}

impl Default for SlConfig {
    fn default() -> Self {
        Self {
            hidden: vec![64, 64],
            epochs: 40,
            batch: 128,
            lr: 1e-3,
            test_fraction: 0.2,
            omega_bins: 21,
            v_bins: 0,
            v_quantile: 0.0,
            joint: false,
            history: false,
            odometry: false,
            near_weight: 0.0,
            near_distance: 0.5,
            seed: 0,
        }
    }
}

impl SlConfig {
    /// Checks every setting.
    pub fn validate(&self) -> Result<(), LearnError> {
        check(
            !self.hidden.is_empty()
                && self.hidden.len() <= 8
                && self.hidden.iter().all(|&h| (1..=4096).contains(&h)),
            "hidden",
            format!("{:?}", self.hidden),
            "1..=8 layers of 1..=4096",
        )?;
        check(
            (1..=100_000).contains(&self.epochs),
            "epochs",
            self.epochs,
            "1..=100000",
        )?;
        check(
            (1..=65_536).contains(&self.batch),
            "batch",
            self.batch,
            "1..=65536",
        )?;
        check(
            self.lr.is_finite() && self.lr > 0.0 && self.lr <= 1.0,
            "lr",
            self.lr,
            "(0, 1]",
        )?;
        check(
            self.omega_bins == 0 || (3..=255).contains(&self.omega_bins),
            "omega_bins",
            self.omega_bins,
            "0 (regression) or 3..=255",
        )?;
        check(
            self.v_bins == 0 || (3..=255).contains(&self.v_bins),
            "v_bins",
            self.v_bins,
            "0 (regression) or 3..=255",
        )?;
        check(
            (0.0..1.0).contains(&self.v_quantile),
            "v_quantile",
            self.v_quantile,
            "[0, 1)",
        )?;
        check(
            !self.joint || (self.v_bins > 0 && self.omega_bins > 0 && self.v_quantile == 0.0),
            "joint",
            self.joint,
            "false, or true with v_bins and omega_bins > 0 and v_quantile = 0",
        )?;
        check(
            self.near_weight.is_finite() && (0.0..=100.0).contains(&self.near_weight),
            "near_weight",
            self.near_weight,
            "[0, 100]",
        )?;
        check(
            self.near_distance.is_finite()
                && self.near_distance > 0.0
                && self.near_distance <= 10.0,
            "near_distance",
            self.near_distance,
            "(0, 10] m",
        )?;
        check(
            self.test_fraction > 0.0 && self.test_fraction <= 0.9,
            "test_fraction",
            self.test_fraction,
            "(0, 0.9]",
        )
    }
}

/// The features of `obs` with the change since `prev`, which becomes `obs` (one
/// controller step; shared by the SL and DQN controllers).
pub fn step_features(
    obs: Observation,
    prev: &mut Option<Observation>,
    distance_scale: f64,
    range: f64,
    history: bool,
) -> Vec<f32> {
    let f = sl_features(&obs, prev.as_ref(), distance_scale, range, history);
    *prev = Some(obs);
    f
}

/// The regressor's input: the observation's features, then with `history` each reading's
/// change since `prev` (over the range, times 5: a disc closing at 1.5 m/s over a 0.2 s
/// step gives 0.5), zeros without a previous frame.
pub fn sl_features(
    obs: &Observation,
    prev: Option<&Observation>,
    distance_scale: f64,
    range: f64,
    history: bool,
) -> Vec<f32> {
    let mut f = obs.features(distance_scale, range);
    if history {
        f.extend(
            obs.readings
                .iter()
                .enumerate()
                .map(|(i, r)| prev.map_or(0.0, |p| 5.0 * (r - p.readings[i]) / range) as f32),
        );
    }
    f
}

/// The loss weight of a frame with observation `obs` (see [`SlConfig::near_weight`]).
pub fn near_obstacle_weight(obs: &Observation, near_weight: f64, near_distance: f64) -> f32 {
    if near_weight == 0.0 {
        return 1.0;
    }
    let d = obs.readings.iter().copied().fold(f64::INFINITY, f64::min);
    if !d.is_finite() {
        return 1.0;
    }
    (1.0 + near_weight * (-d.max(0.0) / near_distance).exp()) as f32
}

/// Input width of the regressor for `rays` sensors.
pub fn sl_width(rays: usize, history: bool) -> usize {
    Observation::feature_width(rays) + if history { rays } else { 0 }
}

/// Inputs added by [`SlConfig::odometry`].
pub const ODOMETRY_FEATURES: usize = 2;

/// The odometry inputs: the previous frame's executed command over the drive's limits
/// (zeros at the start of an episode, where the robot stands still).
pub fn odometry_features(last: Option<Command>, v_max: f64, omega_max: f64) -> [f32; 2] {
    last.map_or([0.0, 0.0], |c| {
        [(c.v / v_max) as f32, (c.omega / omega_max) as f32]
    })
}

/// Input width of the supervised regressor.
pub fn sl_input_width(rays: usize, history: bool, odometry: bool) -> usize {
    sl_width(rays, history) + if odometry { ODOMETRY_FEATURES } else { 0 }
}

/// The trained regressor as a controller.
#[derive(Clone, Debug)]
pub struct SlController {
    /// The network.
    pub net: Net,
    /// The sensors it was trained on.
    pub layout: SensorLayout,
    /// Goal-distance normalisation, metres.
    pub distance_scale: f64,
    /// Output scale of v, m/s.
    pub v_max: f64,
    /// Output scale of omega, rad/s.
    pub omega_max: f64,
    /// How v and omega are output.
    pub head: CommandHead,
    /// Whether reading changes are inputs.
    pub history: bool,
    /// Whether the previous executed command is an input.
    pub odometry: bool,
    /// The previous observation of the episode (with `history`).
    pub prev: Option<Observation>,
    /// The command executed in the previous frame (with `odometry`).
    pub last_command: Option<Command>,
}

impl SlController {
    /// (v, omega) for a feature vector.
    pub fn predict(&self, features: &[f32]) -> (f64, f64) {
        let out = self.net.forward(features, 1);
        let (v, w) = self.head.decode(&out);
        (v as f64 * self.v_max, w as f64 * self.omega_max)
    }

    /// Saves to safetensors (weights + layout and scales as metadata).
    pub fn save(&self, path: &Path) -> Result<(), LearnError> {
        let mut m = BTreeMap::new();
        m.insert("kind".into(), "sl".into());
        m.insert(
            "layout".into(),
            serde_json::to_string(&self.layout).unwrap_or_default(),
        );
        m.insert("distance_scale".into(), self.distance_scale.to_string());
        m.insert("v_max".into(), self.v_max.to_string());
        m.insert("omega_max".into(), self.omega_max.to_string());
        m.insert("omega_bins".into(), self.head.omega_bins.to_string());
        m.insert("v_bins".into(), self.head.v_bins.to_string());
        m.insert("v_quantile".into(), self.head.v_quantile.to_string());
        m.insert("joint".into(), self.head.joint.to_string());
        m.insert("history".into(), self.history.to_string());
        m.insert("odometry".into(), self.odometry.to_string());
        self.net.save(path, m)
    }

    /// Loads a model saved by [`SlController::save`].
    pub fn load(path: &Path) -> Result<Self, LearnError> {
        let (net, m) = Net::load(path)?;
        let p = path.display().to_string();
        let get = |k: &'static str| {
            m.get(k).cloned().ok_or_else(|| LearnError::Metadata {
                path: p.clone(),
                field: k,
                problem: "missing".into(),
            })
        };
        if get("kind")? != "sl" {
            return Err(LearnError::Metadata {
                path: p.clone(),
                field: "kind",
                problem: format!("`{}`, expected `sl` (a supervised model)", get("kind")?),
            });
        }
        let num = |k: &'static str| -> Result<f64, LearnError> {
            get(k)?.parse().map_err(|_| LearnError::Metadata {
                path: p.clone(),
                field: k,
                problem: "not a number".into(),
            })
        };
        let layout: SensorLayout =
            serde_json::from_str(&get("layout")?).map_err(|e| LearnError::Metadata {
                path: p.clone(),
                field: "layout",
                problem: e.to_string(),
            })?;
        let bins = |k: &'static str| -> Result<usize, LearnError> {
            get(k)?
                .parse()
                .ok()
                .filter(|&b: &usize| b == 0 || (3..=255).contains(&b))
                .ok_or_else(|| LearnError::Metadata {
                    path: p.clone(),
                    field: k,
                    problem: "not 0 (regression) or a class count in 3..=255".into(),
                })
        };
        // Models written before `v_bins` existed regress v.
        let head = CommandHead {
            v_bins: if m.contains_key("v_bins") {
                bins("v_bins")?
            } else {
                0
            },
            omega_bins: bins("omega_bins")?,
            // Models written before `joint` existed classify v and omega apart.
            joint: m.get("joint").is_some_and(|j| j == "true"),
            v_quantile: match m.get("v_quantile") {
                None => 0.0,
                Some(q) => q
                    .parse::<f32>()
                    .ok()
                    .filter(|q| (0.0..1.0).contains(q))
                    .ok_or_else(|| LearnError::Metadata {
                        path: p.clone(),
                        field: "v_quantile",
                        problem: format!("`{q}`, allowed a number in [0, 1)"),
                    })?,
            },
        };
        if head.joint && (head.v_bins == 0 || head.omega_bins == 0) {
            return Err(LearnError::Metadata {
                path: p.clone(),
                field: "joint",
                problem: "joint classes need v_bins and omega_bins > 0".into(),
            });
        }
        // Models written before `history` existed have none: no history.
        let history = m.get("history").is_some_and(|h| h == "true");
        let odometry = m.get("odometry").is_some_and(|h| h == "true");
        if net.input != sl_input_width(layout.angles.len(), history, odometry)
            || net.output != head.outputs()
        {
            return Err(LearnError::Metadata {
                path: p.clone(),
                field: "layout",
                problem: format!(
                    "{} rays do not fit a network of {} inputs and {} outputs",
                    layout.angles.len(),
                    net.input,
                    net.output
                ),
            });
        }
        Ok(Self {
            net,
            layout,
            distance_scale: num("distance_scale")?,
            v_max: num("v_max")?,
            omega_max: num("omega_max")?,
            head,
            history,
            odometry,
            prev: None,
            last_command: None,
        })
    }
}

impl SensingController for SlController {
    fn layout(&self) -> &SensorLayout {
        &self.layout
    }

    fn start(&mut self) {
        self.prev = None;
        self.last_command = None;
    }

    fn act_observed(&mut self, obs: Observation, limits: DriveLimits) -> Command {
        let mut f = step_features(
            obs,
            &mut self.prev,
            self.distance_scale,
            self.layout.range,
            self.history,
        );
        if self.odometry {
            f.extend(odometry_features(
                self.last_command,
                self.v_max,
                self.omega_max,
            ));
        }
        let (v, omega) = self.predict(&f);
        // What the drive will execute (the simulator clamps the same way).
        let cmd = limits.clamp(Command { v, omega });
        self.last_command = Some(cmd);
        cmd
    }
}

impl GoalController for SlController {
    fn reset(&mut self, _world: &GoalWorld) {
        self.start();
    }

    fn act(&mut self, world: &GoalWorld) -> Command {
        let obs = world.observe(&self.layout);
        self.act_observed(obs, world.map().robot.limits())
    }
}

/// One test frame: demonstrated and predicted commands (paper figs. 3-4).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PredictionRow {
    /// Episode of the frame.
    pub episode: u32,
    /// Step within the episode.
    pub step: u32,
    /// Demonstrated v.
    pub v: f64,
    /// Predicted v.
    pub v_pred: f64,
    /// Demonstrated omega.
    pub omega: f64,
    /// Predicted omega.
    pub omega_pred: f64,
}

/// What supervised training produced.
#[derive(Clone, Debug)]
pub struct SlOutcome {
    /// The model.
    pub controller: SlController,
    /// RMSE of v on the test episodes, m/s.
    pub rmse_v: f64,
    /// RMSE of omega on the test episodes, rad/s.
    pub rmse_omega: f64,
    /// Training-set RMSE of v and omega.
    pub train_rmse: (f64, f64),
    /// Training loss per epoch.
    pub losses: Vec<f32>,
    /// Every test frame with its prediction.
    pub test_predictions: Vec<PredictionRow>,
    /// Frames used for training and testing.
    pub frames: (usize, usize),
}

/// What the regressor's inputs and outputs are scaled by, from the demonstration headers.
#[derive(Clone, Debug, PartialEq)]
pub struct SlScales {
    /// The sensors.
    pub layout: SensorLayout,
    /// Goal-distance normalisation, metres.
    pub distance_scale: f64,
    /// v scale, m/s.
    pub v_max: f64,
    /// omega scale, rad/s.
    pub omega_max: f64,
}

/// The demonstrations split into episodes, with their common scales (one layout required).
pub fn demo_episodes(demos: &[Demos]) -> Result<(Vec<Vec<DemoFrame>>, SlScales), LearnError> {
    let first = demos
        .first()
        .ok_or_else(|| LearnError::Demos("no demonstration files".into()))?;
    let h = &first.header;
    if let Some(d) = demos.iter().find(|d| d.header.layout != h.layout) {
        return Err(LearnError::Demos(format!(
            "sensor layouts differ between files (map `{}` vs `{}`); train one layout at a time",
            h.map, d.header.map
        )));
    }
    let scales = SlScales {
        layout: h.layout.clone(),
        distance_scale: demos
            .iter()
            .map(|d| d.header.distance_scale)
            .fold(0.0, f64::max),
        v_max: h.v_max,
        omega_max: h.omega_max,
    };
    let mut episodes = Vec::new();
    for d in demos {
        let mut by: BTreeMap<u32, Vec<DemoFrame>> = BTreeMap::new();
        for f in &d.frames {
            by.entry(f.episode).or_default().push(f.clone());
        }
        episodes.extend(by.into_values());
    }
    Ok((episodes, scales))
}

/// Trains the regressor on one or more demonstration files (same layout required).
/// `on_epoch(epoch, loss)` reports progress.
pub fn train_sl(
    demos: &[Demos],
    cfg: &SlConfig,
    on_epoch: impl FnMut(usize, f32),
) -> Result<SlOutcome, LearnError> {
    let (episodes, scales) = demo_episodes(demos)?;
    train_sl_episodes(episodes, &[], &scales, cfg, on_epoch)
}

/// Trains on demonstration `episodes` (split into train and test by episode) plus
/// `extra_train` episodes that only ever train (e.g. DAgger's expert-labelled visits).
pub fn train_sl_episodes(
    episodes: Vec<Vec<DemoFrame>>,
    extra_train: &[Vec<DemoFrame>],
    scales: &SlScales,
    cfg: &SlConfig,
    on_epoch: impl FnMut(usize, f32),
) -> Result<SlOutcome, LearnError> {
    train_sl_from(episodes, extra_train, scales, cfg, None, on_epoch)
}

/// As [`train_sl_episodes`], continuing from `init`'s weights when given (same layout
/// and head required; DAgger's later rounds).
pub fn train_sl_from(
    mut episodes: Vec<Vec<DemoFrame>>,
    extra_train: &[Vec<DemoFrame>],
    scales: &SlScales,
    cfg: &SlConfig,
    init: Option<&Net>,
    mut on_epoch: impl FnMut(usize, f32),
) -> Result<SlOutcome, LearnError> {
    cfg.validate()?;
    let (v_max, omega_max, distance_scale) =
        (scales.v_max, scales.omega_max, scales.distance_scale);
    if episodes.len() < 2 {
        return Err(LearnError::Demos(format!(
            "{} episode(s): at least 2 needed for a train/test split",
            episodes.len()
        )));
    }
    let mut rng = SplitMix64::new(cfg.seed ^ 0x5eed);
    for i in (1..episodes.len()).rev() {
        let j = rng.below(i as u64 + 1) as usize;
        episodes.swap(i, j);
    }
    let n_test =
        ((episodes.len() as f64 * cfg.test_fraction).round() as usize).clamp(1, episodes.len() - 1);
    let (test, train) = episodes.split_at(n_test);
    let train: Vec<Vec<DemoFrame>> = train.iter().chain(extra_train).cloned().collect();
    let h_range = scales.layout.range;
    let rows = |eps: &[Vec<DemoFrame>]| -> (Vec<f32>, Vec<f32>, Vec<DemoFrame>) {
        let (mut x, mut y, mut fr) = (Vec::new(), Vec::new(), Vec::new());
        for e in eps {
            for (k, f) in e.iter().enumerate() {
                let prev = (k > 0 && e[k - 1].step + 1 == f.step).then(|| &e[k - 1]);
                x.extend(sl_features(
                    &f.observation,
                    prev.map(|p| &p.observation),
                    distance_scale,
                    h_range,
                    cfg.history,
                ));
                if cfg.odometry {
                    x.extend(odometry_features(
                        prev.map(DemoFrame::executed_command),
                        v_max,
                        omega_max,
                    ));
                }
                y.push((f.v / v_max) as f32);
                y.push((f.omega / omega_max) as f32);
                fr.push(f.clone());
            }
        }
        (x, y, fr)
    };
    let (x_train, y_train, train_frames) = rows(&train);
    let weights: Vec<f32> = train_frames
        .iter()
        .map(|f| near_obstacle_weight(&f.observation, cfg.near_weight, cfg.near_distance))
        .collect();
    let (x_test, y_test, test_frames) = rows(test);
    let width = sl_input_width(scales.layout.angles.len(), cfg.history, cfg.odometry);
    let n = y_train.len() / 2;
    let head = CommandHead {
        v_bins: cfg.v_bins,
        v_quantile: cfg.v_quantile as f32,
        omega_bins: cfg.omega_bins,
        joint: cfg.joint,
    };
    if head.v_bins > 0 && train_frames.iter().chain(&test_frames).any(|f| f.v < 0.0) {
        return Err(LearnError::Demos(
            "v_bins classifies v over [0, v_max], but the demonstrations reverse (v < 0); use v_bins = 0".into(),
        ));
    }
    let outs = head.outputs();
    let mut net = match init {
        Some(n) if n.input == width && n.output == outs && n.hidden == cfg.hidden => n.clone(),
        _ => Net::new(width, &cfg.hidden, outs, cfg.seed),
    };
    let mut adam = Adam::new(&net.params, cfg.lr as f32);
    let mut order: Vec<usize> = (0..n).collect();
    let mut losses = Vec::with_capacity(cfg.epochs);
    for epoch in 0..cfg.epochs {
        for i in (1..n).rev() {
            let j = rng.below(i as u64 + 1) as usize;
            order.swap(i, j);
        }
        let mut total = 0.0;
        for chunk in order.chunks(cfg.batch) {
            let mut xb = Vec::with_capacity(chunk.len() * width);
            for &k in chunk {
                xb.extend_from_slice(&x_train[k * width..(k + 1) * width]);
            }
            let pred = net.forward(&xb, chunk.len());
            let mut yb = Vec::with_capacity(chunk.len() * outs);
            for (row, &k) in chunk.iter().enumerate() {
                let p = &pred[row * outs..(row + 1) * outs];
                head.targets(p, y_train[2 * k], y_train[2 * k + 1], &mut yb);
                if weights[k] != 1.0 {
                    // Scales this row's gradient by its weight: d/dp (p - t')^2 with
                    // t' = p + w (t - p) is w times d/dp (p - t)^2.
                    let start = yb.len() - outs;
                    for (t, &pv) in yb[start..].iter_mut().zip(p) {
                        *t = pv + weights[k] * (*t - pv);
                    }
                }
            }
            total += net.fit_step(&xb, chunk.len(), yb, chunk.len() as f32, &mut adam)
                * chunk.len() as f32;
        }
        let loss = total / n.max(1) as f32;
        losses.push(loss);
        on_epoch(epoch, loss);
    }
    let controller = SlController {
        net,
        layout: scales.layout.clone(),
        distance_scale,
        v_max,
        omega_max,
        head,
        history: cfg.history,
        odometry: cfg.odometry,
        prev: None,
        last_command: None,
    };
    let rmse = |x: &[f32], y: &[f32]| -> (f64, f64, Vec<f32>) {
        let m = y.len() / 2;
        if m == 0 {
            return (f64::NAN, f64::NAN, Vec::new());
        }
        let raw = controller.net.forward(x, m);
        let out: Vec<f32> = raw
            .chunks(outs)
            .flat_map(|r| {
                let (v, w) = head.decode(r);
                [v, w]
            })
            .collect();
        let (mut sv, mut sw) = (0.0, 0.0);
        for k in 0..m {
            sv += ((out[2 * k] - y[2 * k]) as f64 * v_max).powi(2);
            sw += ((out[2 * k + 1] - y[2 * k + 1]) as f64 * omega_max).powi(2);
        }
        ((sv / m as f64).sqrt(), (sw / m as f64).sqrt(), out)
    };
    let train_rmse = rmse(&x_train, &y_train);
    let (rmse_v, rmse_omega, out) = rmse(&x_test, &y_test);
    let test_predictions = test_frames
        .iter()
        .enumerate()
        .map(|(k, f)| PredictionRow {
            episode: f.episode,
            step: f.step,
            v: f.v,
            v_pred: out[2 * k] as f64 * v_max,
            omega: f.omega,
            omega_pred: out[2 * k + 1] as f64 * omega_max,
        })
        .collect();
    Ok(SlOutcome {
        controller,
        rmse_v,
        rmse_omega,
        train_rmse: (train_rmse.0, train_rmse.1),
        losses,
        test_predictions,
        frames: (n, y_test.len() / 2),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_features_are_reading_changes_and_zero_on_first_frame() {
        let a = Observation {
            goal_distance: 2.0,
            heading_error: 0.0,
            readings: vec![3.0, 1.5],
        };
        let b = Observation {
            goal_distance: 1.8,
            heading_error: 0.0,
            readings: vec![3.0, 1.2],
        };
        let plain = sl_features(&b, Some(&a), 10.0, 3.0, false);
        assert_eq!(plain.len(), Observation::feature_width(2));
        let first = sl_features(&b, None, 10.0, 3.0, true);
        assert_eq!(first.len(), sl_width(2, true));
        assert_eq!(&first[plain.len()..], &[0.0, 0.0]);
        let next = sl_features(&b, Some(&a), 10.0, 3.0, true);
        assert_eq!(next[plain.len()], 0.0);
        assert!((next[plain.len() + 1] + 0.5).abs() < 1e-6, "{next:?}");
    }

    #[test]
    fn odometry_features_are_the_last_command_over_the_limits_and_zero_at_rest() {
        assert_eq!(odometry_features(None, 1.0, 2.0), [0.0, 0.0]);
        let c = Command {
            v: 0.5,
            omega: -1.0,
        };
        assert_eq!(odometry_features(Some(c), 1.0, 2.0), [0.5, -0.5]);
        assert_eq!(sl_input_width(6, true, true), sl_width(6, true) + 2);
        assert_eq!(sl_input_width(6, true, false), sl_width(6, true));
    }

    #[test]
    fn near_obstacle_weight_grows_as_the_nearest_reading_shrinks_and_is_one_when_off() {
        let at = |d: f64| Observation {
            goal_distance: 2.0,
            heading_error: 0.0,
            readings: vec![3.0, d],
        };
        assert_eq!(near_obstacle_weight(&at(0.1), 0.0, 0.5), 1.0);
        let close = near_obstacle_weight(&at(0.0), 4.0, 0.5);
        let mid = near_obstacle_weight(&at(0.5), 4.0, 0.5);
        let far = near_obstacle_weight(&at(3.0), 4.0, 0.5);
        assert!((close - 5.0).abs() < 1e-6, "{close}");
        assert!(
            (mid - (1.0 + 4.0 / std::f32::consts::E)).abs() < 1e-5,
            "{mid}"
        );
        assert!(close > mid && mid > far && far > 1.0);
    }
}
