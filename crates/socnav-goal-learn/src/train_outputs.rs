//! What a training run writes besides the model, as text: the supervised regressor's
//! held-out predictions, losses and the run it drives after training ([`driven_run`],
//! its commands against the expert's as [`CommandPair`]s: the data of the paper's figs.
//! 3-4), and the DQN's learning curve and training episodes (fig. 5's data, with
//! [`trailing_mean`] for the smoothed curve). Charts are drawn from these by
//! `socnav_render::goal_charts`.

use crate::dagger::drive_and_label;
use crate::dqn::{CurvePoint, TrainEpisode};
use crate::sl::PredictionRow;
use crate::sl_ensemble::SlEnsemble;
use socnav_goal::{DemoFrame, Expert, ExpertParams, GoalMap, GoalOutcome};
use std::fmt::Write as _;
use std::sync::Arc;

/// Scenarios tried for the run the regressor drives after training: the first evaluation
/// seeds, in order; the figure shows the first one it finishes (or the last tried).
pub const DRIVEN_RUN_SEEDS: std::ops::Range<u64> = 1_000_000..1_000_010;

/// One frame of a command figure: the reference command (the expert's) and the
/// regressor's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandPair {
    /// Step within the episode.
    pub step: u32,
    /// The expert's v, m/s.
    pub v_expert: f64,
    /// The regressor's v, m/s.
    pub v_model: f64,
    /// The expert's omega, rad/s.
    pub omega_expert: f64,
    /// The regressor's omega, rad/s.
    pub omega_model: f64,
}

/// The first held-out demonstration episode of `rows`.
pub fn test_episode_pairs(rows: &[PredictionRow]) -> Vec<CommandPair> {
    let Some(first) = rows.first() else {
        return Vec::new();
    };
    rows.iter()
        .filter(|r| r.episode == first.episode)
        .map(|r| CommandPair {
            step: r.step,
            v_expert: r.v,
            v_model: r.v_pred,
            omega_expert: r.omega,
            omega_model: r.omega_pred,
        })
        .collect()
}

/// The frames of a driven run (labels: the expert's; executed: the regressor's).
pub fn driven_pairs(frames: &[DemoFrame]) -> Vec<CommandPair> {
    frames
        .iter()
        .map(|f| {
            let c = f.executed_command();
            CommandPair {
                step: f.step,
                v_expert: f.v,
                v_model: c.v,
                omega_expert: f.omega,
                omega_model: c.omega,
            }
        })
        .collect()
}

/// The CSV of a driven run: one row per frame.
pub fn driven_csv(pairs: &[CommandPair]) -> String {
    let mut csv = String::from("step,v_expert,v_regressor,omega_expert,omega_regressor\n");
    for p in pairs {
        let _ = writeln!(
            csv,
            "{},{},{},{},{}",
            p.step, p.v_expert, p.v_model, p.omega_expert, p.omega_model
        );
    }
    csv
}

/// The run the regressor drove after training, the expert labelling.
#[derive(Clone, Debug, PartialEq)]
pub struct DrivenRun {
    /// The scenario drawn.
    pub seed: u64,
    /// How it ended.
    pub outcome: GoalOutcome,
    /// Its frames.
    pub pairs: Vec<CommandPair>,
    /// Every scenario tried, in order, with its outcome.
    pub tried: Vec<(u64, GoalOutcome)>,
}

/// Drives `model` through [`DRIVEN_RUN_SEEDS`] on `map` until it finishes one (the expert
/// with `expert` labelling every state); the last tried when it finishes none.
pub fn driven_run(model: &SlEnsemble, map: &Arc<GoalMap>, expert: ExpertParams) -> DrivenRun {
    let mut learner = model.clone();
    let mut expert = Expert::new(map, expert);
    let mut run = DrivenRun {
        seed: 0,
        outcome: GoalOutcome::Running,
        pairs: Vec::new(),
        tried: Vec::new(),
    };
    for seed in DRIVEN_RUN_SEEDS {
        let (frames, outcome) = drive_and_label(&mut learner, &mut expert, map, seed);
        run.tried.push((seed, outcome));
        (run.seed, run.outcome, run.pairs) = (seed, outcome, driven_pairs(&frames));
        if outcome == GoalOutcome::Reached {
            break;
        }
    }
    run
}

/// `test_predictions.csv`: every held-out frame, demonstrated against predicted.
pub fn test_predictions_csv(rows: &[PredictionRow]) -> String {
    let mut csv = String::from("episode,step,v,v_pred,omega,omega_pred\n");
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{}",
            r.episode, r.step, r.v, r.v_pred, r.omega, r.omega_pred
        );
    }
    csv
}

/// `losses.csv`: the training loss per epoch.
pub fn losses_csv(losses: &[f32]) -> String {
    let mut csv = String::from("epoch,loss\n");
    for (i, l) in losses.iter().enumerate() {
        let _ = writeln!(csv, "{i},{l}");
    }
    csv
}

/// `curve.csv`: the DQN's greedy evaluations over training.
pub fn curve_csv(curve: &[CurvePoint]) -> String {
    let mut csv = String::from(
        "steps,episodes,epsilon,success_rate,collision_rate,timeout_rate,distance_mean,distance_std,collision_free_distance_mean\n",
    );
    for p in curve {
        let s = &p.summary;
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{}",
            p.steps,
            p.episodes,
            p.epsilon,
            s.success_rate,
            s.collision_rate,
            s.timeout_rate,
            s.distance_mean,
            s.distance_std,
            s.collision_free_distance_mean
        );
    }
    csv
}

/// The DQN's training episodes as CSV.
pub fn train_episodes_csv(episodes: &[TrainEpisode]) -> String {
    let mut csv = String::from("episode,steps,map,outcome,distance,return\n");
    for e in episodes {
        let _ = writeln!(
            csv,
            "{},{},{},{:?},{},{}",
            e.episode, e.steps, e.map, e.outcome, e.distance, e.return_
        );
    }
    csv
}

/// Each point's y replaced by the mean of it and up to `window - 1` points before it
/// (the paper's "smoothened" curve with `window` 5).
pub fn trailing_mean(points: &[(f64, f64)], window: usize) -> Vec<(f64, f64)> {
    let back = window.max(1) - 1;
    points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let from = i.saturating_sub(back);
            let sum = points[from..=i].iter().map(|q| q.1).sum::<f64>();
            (p.0, sum / (i - from + 1) as f64)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trailing_means_average_at_most_the_window() {
        let pts: Vec<(f64, f64)> = (0..7).map(|i| (i as f64, i as f64)).collect();
        let s = trailing_mean(&pts, 5);
        assert_eq!(s[0], (0.0, 0.0));
        assert_eq!(s[1], (1.0, 0.5));
        assert_eq!(s[6], (6.0, 4.0));
    }

    #[test]
    fn held_out_pairs_are_the_first_episode_and_csvs_have_one_row_per_item() {
        let row = |episode, step| PredictionRow {
            episode,
            step,
            v: 0.5,
            v_pred: 0.4,
            omega: 0.1,
            omega_pred: 0.2,
        };
        let rows = [row(3, 0), row(3, 1), row(4, 0)];
        let pairs = test_episode_pairs(&rows);
        assert_eq!(pairs.len(), 2);
        assert_eq!(pairs[1].v_model, 0.4);
        assert_eq!(test_predictions_csv(&rows).lines().count(), 4);
        assert_eq!(driven_csv(&pairs).lines().nth(1), Some("0,0.5,0.4,0.1,0.2"));
        assert_eq!(losses_csv(&[0.5, 0.25]), "epoch,loss\n0,0.5\n1,0.25\n");
        assert!(test_episode_pairs(&[]).is_empty());
    }
}
