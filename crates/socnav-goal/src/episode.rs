//! The one goal-seeking episode loop: [`run_episode`] drives a [`GoalController`] from
//! a seeded [`GoalWorld`] to its outcome, and [`run_episodes`] runs consecutive seeds
//! (episode `k` of a run starting at `first` uses [`episode_seed`]`(first, k)`, which
//! wraps past `u64::MAX` instead of overflowing). Evaluation, experiments, the scripted
//! demonstrations and the bridge's loopback all count their seeds this way.

use crate::controller::GoalController;
use crate::map::GoalMap;
use crate::world::{Collider, GoalOutcome, GoalWorld, StepInfo};
use serde::Serialize;
use std::sync::Arc;

/// The seed of episode `k` of a run whose first seed is `first`: `first + k`, wrapping
/// past `u64::MAX` (so a run may start at any seed).
pub fn episode_seed(first: u64, k: u64) -> u64 {
    first.wrapping_add(k)
}

/// The result of one episode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EpisodeResult {
    /// Episode seed.
    pub seed: u64,
    /// How it ended.
    pub outcome: GoalOutcome,
    /// Path length, metres.
    pub distance: f64,
    /// Path length before the first collision (the whole path when there was none).
    pub collision_free_distance: f64,
    /// Steps taken.
    pub steps: usize,
    /// Straight-line start-goal distance, metres.
    pub straight_line: f64,
    /// Final position and the goal.
    pub end: [f64; 4],
    /// What was hit, after a collision.
    pub collider: Option<Collider>,
}

/// One pose of a trace: x, y, heading.
pub type TracePose = (f64, f64, f64);

/// Runs one episode to its end; `trace` receives every pose (for renders).
pub fn run_episode(
    map: &Arc<GoalMap>,
    seed: u64,
    controller: &mut dyn GoalController,
    mut trace: Option<&mut Vec<TracePose>>,
) -> EpisodeResult {
    run_episode_observed(map, seed, controller, &mut |w: &GoalWorld, _| {
        if let Some(t) = trace.as_deref_mut() {
            t.push((w.pose.position.x, w.pose.position.y, w.pose.heading));
        }
    })
}

/// [`run_episode`] with an observer: `observe` sees the world at the start (with no step)
/// and after every step (with that step's [`StepInfo`]). It only reads the world, so an
/// observed episode is the same episode (the episode logs, [`crate::GoalEpisodeLog`]).
pub fn run_episode_observed(
    map: &Arc<GoalMap>,
    seed: u64,
    controller: &mut dyn GoalController,
    observe: &mut dyn FnMut(&GoalWorld, Option<&StepInfo>),
) -> EpisodeResult {
    let mut world = GoalWorld::new(Arc::clone(map), seed);
    let straight_line = world.goal_distance();
    controller.reset(&world);
    observe(&world, None);
    while !world.outcome.is_terminal() {
        let cmd = controller.act(&world);
        let info = world.step(cmd);
        observe(&world, Some(&info));
    }
    EpisodeResult {
        seed,
        outcome: world.outcome,
        distance: world.distance,
        collision_free_distance: world.distance,
        steps: world.steps,
        straight_line,
        end: [
            world.pose.position.x,
            world.pose.position.y,
            world.goal.x,
            world.goal.y,
        ],
        collider: world.collider,
    }
}

/// Runs `episodes` episodes with seeds [`episode_seed`]`(first, 0..episodes)`;
/// `before_each` is called before each one (progress bars).
pub fn run_episodes(
    map: &Arc<GoalMap>,
    first: u64,
    episodes: u64,
    controller: &mut dyn GoalController,
    mut before_each: impl FnMut(u64),
) -> Vec<EpisodeResult> {
    (0..episodes)
        .map(|k| {
            before_each(k);
            run_episode(map, episode_seed(first, k), controller, None)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Expert, ExpertParams};

    fn map() -> Arc<GoalMap> {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../maps/open.toml");
        Arc::new(GoalMap::load(&p).unwrap())
    }

    #[test]
    fn seeds_near_the_largest_wrap_instead_of_overflowing() {
        assert_eq!(episode_seed(u64::MAX, 0), u64::MAX);
        assert_eq!(episode_seed(u64::MAX, 1), 0);
        assert_eq!(episode_seed(u64::MAX - 1, 3), 1);
        let map = map();
        let mut expert = Expert::new(&map, ExpertParams::default());
        let mut seen = Vec::new();
        let results = run_episodes(&map, u64::MAX - 1, 3, &mut expert, |k| seen.push(k));
        assert_eq!(seen, [0, 1, 2]);
        let seeds: Vec<u64> = results.iter().map(|r| r.seed).collect();
        assert_eq!(seeds, [u64::MAX - 1, u64::MAX, 0]);
        // The same seed is the same episode, whichever run it belongs to.
        let again = run_episode(&map, 0, &mut expert, None);
        assert_eq!(again, results[2]);
    }

    #[test]
    fn a_trace_holds_the_start_pose_and_one_pose_per_step() {
        let map = map();
        let mut expert = Expert::new(&map, ExpertParams::default());
        let mut trace = Vec::new();
        let r = run_episode(&map, 3, &mut expert, Some(&mut trace));
        assert_eq!(trace.len(), r.steps + 1);
        assert!(r.outcome.is_terminal());
    }
}
