//! Supervised learning from demonstrations (paper II.A): a regressor observation ->
//! (v, omega), trained with a train/test split *by episode* (frames of one episode never
//! fall on both sides), reported as the RMSE of v and omega on the test episodes.
//!
//! Inputs are the observation's features (goal distance / map diagonal, heading error / pi,
//! readings / range); targets are v / v_max and omega / omega_max, so both outputs weigh
//! the same in the loss. By default omega is classified over bins and v regressed
//! ([`CommandHead`]): the reported RMSE is of the decoded command either way.
//!
//! The settings are in [`crate::sl_config`], the inputs in [`crate::features`] and the
//! trained controller in [`crate::sl_controller`]; they are re-exported here.

use crate::command_head::CommandHead;
use crate::error::LearnError;
pub use crate::features::{
    near_obstacle_weight, odometry_features, sl_features, sl_input_width, sl_width,
};
use crate::net::Net;
pub use crate::sl_config::SlConfig;
pub use crate::sl_controller::SlController;
use serde::Serialize;
use socnav_goal::{DemoFrame, Demos, SensorLayout};
use socnav_nn::Adam;
use socnav_nn::SplitMix64;
use std::collections::BTreeMap;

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
                // The frames before this one, newest first, as long as they are
                // consecutive steps of the episode.
                let mut past = Vec::with_capacity(cfg.frames());
                while past.len() < cfg.frames() && past.len() < k {
                    let (newer, older) = (&e[k - past.len()], &e[k - past.len() - 1]);
                    if older.step + 1 != newer.step {
                        break;
                    }
                    past.push(older.observation.clone());
                }
                x.extend(sl_features(
                    &f.observation,
                    &past,
                    distance_scale,
                    h_range,
                    cfg.frames(),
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
        .map(|f| {
            near_obstacle_weight(&f.observation, cfg.near_weight, cfg.near_distance)
                * f.weight.unwrap_or(1.0)
        })
        .collect();
    let (x_test, y_test, test_frames) = rows(test);
    let width = sl_input_width(scales.layout.angles.len(), cfg.frames(), cfg.odometry);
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
        history_frames: cfg.frames(),
        odometry: cfg.odometry,
        past: Default::default(),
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
