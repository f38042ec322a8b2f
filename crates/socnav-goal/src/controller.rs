//! The controller interfaces every goal-seeking driver implements — the scripted
//! [`Expert`] here, the learned regressor and DQN in `socnav-goal-learn` — so one episode
//! loop ([`crate::episode`]) and one bridge runtime ([`crate::bridge_driver`]) serve them
//! all.

use crate::diff_drive::{Command, DriveLimits};
use crate::expert::Expert;
use crate::sensors::SensorLayout;
use crate::world::{GoalWorld, Observation};

/// Anything that drives the robot from the current world state.
pub trait GoalController {
    /// Called once at the start of each episode.
    fn reset(&mut self, _world: &GoalWorld) {}
    /// The command for the current state.
    fn act(&mut self, world: &GoalWorld) -> Command;
    /// The sensors it drives from, if it drives from sensors (the learned controllers;
    /// an ensemble gives its first member's): what an episode log records
    /// ([`crate::GoalEpisodeLog`]). `None` (the default) for controllers that plan on the map.
    fn sensors(&self) -> Option<&SensorLayout> {
        None
    }
}

/// A controller that needs only what the robot senses — goal distance, heading error and
/// its sensors' readings — so it can drive a real robot through
/// [`crate::Bridge`] as well as the simulator (the learned ones; the expert needs the
/// map).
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
