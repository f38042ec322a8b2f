//! An ensemble of supervised regressors ([`SlEnsemble`]): several [`SlController`]s trained
//! on the same data with different seeds drive as one, each frame's command decoded from
//! the mean of their network outputs (for classified v and omega the mean of the logits,
//! i.e. the normalised product of the members' class probabilities). Averaging removes the
//! part of each member's error that is its own initialisation and batch order.
//!
//! Members must see the same inputs and decode the same way (sensor layout, scales,
//! reading changes, odometry, output head); a mismatch is an error at construction.
//! [`SlEnsemble::save`] writes the members into one model file (`socnav goal ensemble`),
//! which [`SlEnsemble::load`] reads back; it also loads a single model as a one-member
//! ensemble, so a caller can load either kind of file the same way.

use crate::controller::{GoalController, SensingController};
use crate::error::LearnError;
use crate::net::Net;
use crate::sl_controller::SlController;
use socnav_goal::{Command, DriveLimits, GoalWorld, Observation, SensorLayout};
use std::collections::VecDeque;
use std::path::Path;

/// Several regressors driving as one (module docs).
#[derive(Clone, Debug)]
pub struct SlEnsemble {
    members: Vec<SlController>,
    past: VecDeque<Observation>,
    last_command: Option<Command>,
}

impl SlEnsemble {
    /// The ensemble of `members` (at least one; all with the first one's inputs and head).
    pub fn new(members: Vec<SlController>) -> Result<Self, LearnError> {
        let Some(first) = members.first() else {
            return Err(LearnError::Config {
                field: "members",
                value: "0".into(),
                allowed: "at least one model",
            });
        };
        for (k, m) in members.iter().enumerate().skip(1) {
            let differs = [
                ("layout", m.layout != first.layout),
                ("distance_scale", m.distance_scale != first.distance_scale),
                ("v_max", m.v_max != first.v_max),
                ("omega_max", m.omega_max != first.omega_max),
                ("head", m.head != first.head),
                ("history frames", m.history_frames != first.history_frames),
                ("odometry", m.odometry != first.odometry),
                ("input width", m.net.input != first.net.input),
            ];
            if let Some((field, _)) = differs.iter().find(|(_, d)| *d) {
                return Err(LearnError::Config {
                    field: "members",
                    value: format!("model {} differs from model 1 in its {field}", k + 1),
                    allowed: "models with the same inputs and output head",
                });
            }
        }
        Ok(Self {
            members,
            past: VecDeque::new(),
            last_command: None,
        })
    }

    /// Saves the ensemble as one model file: the members' networks under `m0.`, `m1.`, ...
    /// with the first member's settings (which all share). A one-member ensemble writes
    /// the file [`SlController::save`] would.
    pub fn save(&self, path: &Path) -> Result<(), LearnError> {
        let nets: Vec<Net> = self.members.iter().map(|m| m.net.clone()).collect();
        Net::save_many(path, &nets, self.members[0].metadata())
    }

    /// Loads an ensemble file written by [`SlEnsemble::save`], or a single model file
    /// as a one-member ensemble (which drives exactly as the model alone).
    pub fn load(path: &Path) -> Result<Self, LearnError> {
        let (nets, meta) = Net::load_many(path)?;
        let members = nets
            .into_iter()
            .map(|net| SlController::from_parts(net, meta.clone(), path))
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(members)
    }

    /// The members, in order.
    pub fn into_members(self) -> Vec<SlController> {
        self.members
    }

    /// Number of members.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// Always false (an ensemble has at least one member).
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    /// (v, omega) for a feature vector: the first member's head on the mean output.
    pub fn predict(&self, features: &[f32]) -> (f64, f64) {
        let mut mean = self.members[0].net.forward(features, 1);
        for m in &self.members[1..] {
            for (a, b) in mean.iter_mut().zip(m.net.forward(features, 1)) {
                *a += b;
            }
        }
        let n = self.members.len() as f32;
        mean.iter_mut().for_each(|a| *a /= n);
        let first = &self.members[0];
        let (v, w) = first.head.decode(&mean);
        (v as f64 * first.v_max, w as f64 * first.omega_max)
    }
}

impl SensingController for SlEnsemble {
    fn layout(&self) -> &SensorLayout {
        &self.members[0].layout
    }

    fn start(&mut self) {
        self.past.clear();
        self.last_command = None;
    }

    fn act_observed(&mut self, obs: Observation, limits: DriveLimits) -> Command {
        // Members see the same inputs (checked in `new`): the first one builds them.
        let f = self.members[0].inputs(obs, &mut self.past, self.last_command);
        let (v, omega) = self.predict(&f);
        let cmd = limits.clamp(Command { v, omega });
        self.last_command = Some(cmd);
        cmd
    }
}

impl GoalController for SlEnsemble {
    fn reset(&mut self, _world: &GoalWorld) {
        self.start();
    }

    fn act(&mut self, world: &GoalWorld) -> Command {
        let obs = world.observe(self.layout());
        self.act_observed(obs, world.map().robot.limits())
    }
}
