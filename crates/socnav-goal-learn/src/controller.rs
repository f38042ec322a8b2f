//! The controller interface shared by the scripted expert, the supervised regressor and
//! the DQN, and the episode runner that evaluates any of them with the same loop.

use serde::Serialize;
use socnav_goal::{
    Command, DriveLimits, Expert, GoalMap, GoalOutcome, GoalWorld, Observation, SensorLayout,
};
use std::sync::Arc;

/// Anything that drives the robot from the current world state.
pub trait GoalController {
    /// Called once at the start of each episode.
    fn reset(&mut self, _world: &GoalWorld) {}
    /// The command for the current state.
    fn act(&mut self, world: &GoalWorld) -> Command;
}

/// A controller that needs only what the robot senses — goal distance, heading error and
/// its sensors' readings — so it can drive a real robot through
/// [`socnav_goal::Bridge`] as well as the simulator (the learned ones; the expert needs
/// the map).
pub trait SensingController {
    /// The sensor layouts its observations come from, in order: one for a single model,
    /// one per distinct layout for an ensemble whose members sense differently.
    fn layouts(&self) -> &[SensorLayout];
    /// Forgets the previous frame (a new episode or goal).
    fn start(&mut self);
    /// The command for one observation per layout of [`SensingController::layouts`] (in
    /// that order), clamped to `limits`.
    fn act_observed(&mut self, obs: &[Observation], limits: DriveLimits) -> Command;
}

/// What the robot senses through each of `layouts`: the observations
/// [`SensingController::act_observed`] takes.
pub fn observe_all(world: &GoalWorld, layouts: &[SensorLayout]) -> Vec<Observation> {
    layouts.iter().map(|l| world.observe(l)).collect()
}

impl GoalController for Expert {
    fn reset(&mut self, world: &GoalWorld) {
        Expert::reset(self, world);
    }
    fn act(&mut self, world: &GoalWorld) -> Command {
        Expert::act(self, world)
    }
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
    pub collider: Option<socnav_goal::Collider>,
}

/// Runs one episode to its end; `trace` receives every pose (for renders).
pub fn run_episode(
    map: &Arc<GoalMap>,
    seed: u64,
    controller: &mut dyn GoalController,
    mut trace: Option<&mut Vec<(f64, f64, f64)>>,
) -> EpisodeResult {
    let mut world = GoalWorld::new(Arc::clone(map), seed);
    let straight_line = world.goal_distance();
    controller.reset(&world);
    if let Some(t) = trace.as_deref_mut() {
        t.push((
            world.pose.position.x,
            world.pose.position.y,
            world.pose.heading,
        ));
    }
    while !world.outcome.is_terminal() {
        let cmd = controller.act(&world);
        world.step(cmd);
        if let Some(t) = trace.as_deref_mut() {
            t.push((
                world.pose.position.x,
                world.pose.position.y,
                world.pose.heading,
            ));
        }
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
    /// Summarises a set of episodes.
    pub fn of(results: &[EpisodeResult]) -> Self {
        let n = results.len().max(1) as f64;
        let count = |o: GoalOutcome| results.iter().filter(|r| r.outcome == o).count();
        let rate = |o: GoalOutcome| count(o) as f64 / n;
        let ci = |o: GoalOutcome| socnav_eval::stats::wilson(count(o), results.len());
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
