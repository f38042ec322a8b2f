//! Goal-seeking summaries: success, collision and timeout rates with 95 % Wilson
//! intervals (socnav-eval's [`socnav_eval::wilson`], as the crowd metrics) and the
//! distance of successful runs ([`Summary`]), and [`evaluate`], the evaluation of one
//! controller on consecutive seeds of a map ([`evaluate_logged`] also writes every
//! episode's per-step log for the viewer, [`socnav_goal::episode_log`]).

use serde::Serialize;
use socnav_goal::{
    EpisodeResult, GoalController, GoalLogError, GoalLogWriter, GoalMap, GoalOutcome, run_episodes,
    run_logged_episodes,
};
use std::path::Path;
use std::sync::Arc;

/// Success, collision and timeout rates with their 95 % Wilson intervals (socnav-eval's,
/// as the crowd metrics), and the distance of successful runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Episodes run.
    pub episodes: usize,
    /// Share that reached the goal.
    pub success_rate: f64,
    /// 95 % Wilson interval of `success_rate`.
    pub success_rate_ci: [f64; 2],
    /// Share that collided.
    pub collision_rate: f64,
    /// 95 % Wilson interval of `collision_rate`.
    pub collision_rate_ci: [f64; 2],
    /// Share that timed out.
    pub timeout_rate: f64,
    /// 95 % Wilson interval of `timeout_rate`.
    pub timeout_rate_ci: [f64; 2],
    /// Mean path length of successful runs, metres.
    pub distance_mean: f64,
    /// Standard deviation of the path length of successful runs, metres.
    pub distance_std: f64,
    /// Mean path length before the first collision, all runs, metres.
    pub collision_free_distance_mean: f64,
}

impl Summary {
    /// The rates with their intervals and the distance as one line: `success 95.0% [90.1,
    /// 97.6], collision ..., timeout ... (95 % Wilson intervals), distance 7.12 +/- 0.80 m`.
    pub fn line(&self) -> String {
        let pct = |r: f64, ci: [f64; 2]| {
            format!(
                "{:.1}% [{:.1}, {:.1}]",
                100.0 * r,
                100.0 * ci[0],
                100.0 * ci[1]
            )
        };
        format!(
            "success {}, collision {}, timeout {} (95 % Wilson intervals), distance {:.2} +/- {:.2} m",
            pct(self.success_rate, self.success_rate_ci),
            pct(self.collision_rate, self.collision_rate_ci),
            pct(self.timeout_rate, self.timeout_rate_ci),
            self.distance_mean,
            self.distance_std
        )
    }

    /// Summarises a set of episodes.
    pub fn of(results: &[EpisodeResult]) -> Self {
        let n = results.len().max(1) as f64;
        let count = |o: GoalOutcome| results.iter().filter(|r| r.outcome == o).count();
        let rate = |o: GoalOutcome| count(o) as f64 / n;
        let ci = |o: GoalOutcome| socnav_eval::wilson(count(o), results.len());
        let d: Vec<f64> = results
            .iter()
            .filter(|r| r.outcome == GoalOutcome::Reached)
            .map(|r| r.distance)
            .collect();
        let mean = if d.is_empty() {
            f64::NAN
        } else {
            d.iter().sum::<f64>() / d.len() as f64
        };
        let std = if d.len() < 2 {
            0.0
        } else {
            (d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (d.len() - 1) as f64).sqrt()
        };
        Self {
            episodes: results.len(),
            success_rate: rate(GoalOutcome::Reached),
            success_rate_ci: ci(GoalOutcome::Reached),
            collision_rate: rate(GoalOutcome::Collision),
            collision_rate_ci: ci(GoalOutcome::Collision),
            timeout_rate: rate(GoalOutcome::Timeout),
            timeout_rate_ci: ci(GoalOutcome::Timeout),
            distance_mean: mean,
            distance_std: std,
            collision_free_distance_mean: results
                .iter()
                .map(|r| r.collision_free_distance)
                .sum::<f64>()
                / n,
        }
    }
}

/// One episode that did not reach the goal, as a line: seed, outcome, what was hit, where
/// it ended, the goal and the distance travelled.
pub fn failure_line(r: &EpisodeResult) -> String {
    format!(
        "seed {}: {:?} {:?} at ({:.2}, {:.2}), goal ({:.2}, {:.2}), {:.1} m travelled",
        r.seed, r.outcome, r.collider, r.end[0], r.end[1], r.end[2], r.end[3], r.distance
    )
}

/// Runs `episodes` episodes of `controller` on `map` from seed `first` (episode k on
/// [`socnav_goal::episode_seed`]`(first, k)`); `before_each` is called before each one.
pub fn evaluate(
    map: &Arc<GoalMap>,
    first: u64,
    episodes: u64,
    controller: &mut dyn GoalController,
    before_each: impl FnMut(u64),
) -> (Vec<EpisodeResult>, Summary) {
    let results = run_episodes(map, first, episodes, controller, before_each);
    let summary = Summary::of(&results);
    (results, summary)
}

/// [`evaluate`], also writing every episode's log (one JSON line each,
/// [`socnav_goal::GoalEpisodeLog`]) to `log`, atomically once the run is over; `policy`
/// names the controller in the log. The episodes are [`evaluate`]'s.
pub fn evaluate_logged(
    map: &Arc<GoalMap>,
    first: u64,
    episodes: u64,
    controller: &mut dyn GoalController,
    policy: &str,
    log: &Path,
    before_each: impl FnMut(u64),
) -> Result<(Vec<EpisodeResult>, Summary), GoalLogError> {
    let mut out = GoalLogWriter::create(log)?;
    let results = run_logged_episodes(
        map,
        first,
        episodes,
        controller,
        policy,
        &mut out,
        before_each,
    )?;
    out.commit()?;
    let summary = Summary::of(&results);
    Ok((results, summary))
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_goal::{Expert, ExpertParams};

    #[test]
    fn rates_carry_wilson_intervals_and_distances_count_successes_only() {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml");
        let map = Arc::new(GoalMap::load(&p).unwrap());
        let mut expert = Expert::new(&map, ExpertParams::default());
        let (results, s) = evaluate(&map, u64::MAX, 4, &mut expert, |_| {});
        assert_eq!(results[1].seed, 0);
        assert_eq!(s.episodes, 4);
        let reached = results
            .iter()
            .filter(|r| r.outcome == GoalOutcome::Reached)
            .count();
        assert_eq!(s.success_rate, reached as f64 / 4.0);
        assert_eq!(s.success_rate_ci, socnav_eval::wilson(reached, 4));
        assert!(s.success_rate_ci[0] <= s.success_rate && s.success_rate <= s.success_rate_ci[1]);
    }

    #[test]
    fn the_lines_give_rates_intervals_and_where_a_failure_ended() {
        let r = EpisodeResult {
            seed: 7,
            outcome: GoalOutcome::Collision,
            distance: 2.5,
            collision_free_distance: 2.5,
            steps: 10,
            straight_line: 4.0,
            end: [1.0, 2.0, 3.0, 4.0],
            collider: None,
        };
        assert_eq!(
            failure_line(&r),
            "seed 7: Collision None at (1.00, 2.00), goal (3.00, 4.00), 2.5 m travelled"
        );
        let reached = EpisodeResult {
            outcome: GoalOutcome::Reached,
            distance: 4.25,
            ..r.clone()
        };
        let s = Summary::of(&[r, reached]);
        assert_eq!(
            s.line(),
            format!(
                "success 50.0% [{:.1}, {:.1}], collision 50.0% [{:.1}, {:.1}], timeout 0.0% \
                 [0.0, {:.1}] (95 % Wilson intervals), distance 4.25 +/- 0.00 m",
                100.0 * s.success_rate_ci[0],
                100.0 * s.success_rate_ci[1],
                100.0 * s.collision_rate_ci[0],
                100.0 * s.collision_rate_ci[1],
                100.0 * s.timeout_rate_ci[1]
            )
        );
    }

    #[test]
    fn a_logged_evaluation_is_the_same_evaluation_with_one_log_line_per_episode() {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml");
        let map = Arc::new(GoalMap::load(&p).unwrap());
        let mut expert = Expert::new(&map, ExpertParams::default());
        let plain = evaluate(&map, 40, 3, &mut expert, |_| {});
        let dir = std::env::temp_dir().join(format!("socnav-goal-eval-log-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("goal-episodes.jsonl");
        let logged = evaluate_logged(&map, 40, 3, &mut expert, "expert", &path, |_| {}).unwrap();
        assert_eq!(logged, plain);
        let logs = socnav_goal::read_goal_log(&path).unwrap();
        let seeds: Vec<u64> = logs.iter().map(|l| l.seed).collect();
        assert_eq!(seeds, [40, 41, 42]);
        assert!(logs.iter().all(|l| l.policy == "expert"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
