//! An ensemble of supervised regressors ([`SlEnsemble`]): several [`SlController`]s trained
//! with different seeds (or sensors) drive as one, each frame's command decoded from the
//! mean of their network outputs (for classified v and omega the mean of the logits, i.e.
//! the normalised product of the members' class probabilities). Averaging removes the part
//! of each member's error that is its own initialisation and batch order.
//!
//! Members must decode the same way (output head, v_max, omega_max): a mismatch is an
//! error at construction. Their inputs may differ — sensor layout, reading changes,
//! odometry, goal-distance scale — each member builds its own from its own sensors and
//! keeps its own frame history. Members that sense differently also err differently:
//! the shipped model mixes six regressors on six 40-degree sensors (`fan6`) with four on
//! twelve 20-degree ones (`fan12`), which the six alone do not match (docs/goal-seeking.md).
//! The ensemble senses through each distinct layout once ([`SensingController::layouts`]).
//!
//! [`SlEnsemble::save`] writes the members into one model file (`socnav goal ensemble`),
//! which [`SlEnsemble::load`] reads back; it also loads a single model as a one-member
//! ensemble, so a caller can load either kind of file the same way.

use crate::controller::{GoalController, SensingController, observe_all};
use crate::error::LearnError;
use crate::net::Net;
use crate::sl_controller::SlController;
use socnav_goal::{Command, DriveLimits, GoalWorld, Observation, SensorLayout};
use std::path::Path;

/// Several regressors driving as one (module docs).
#[derive(Clone, Debug)]
pub struct SlEnsemble {
    members: Vec<SlController>,
    /// The distinct sensor layouts, in the order members first use them.
    layouts: Vec<SensorLayout>,
    /// Member k senses through `layouts[sensor_of[k]]`.
    sensor_of: Vec<usize>,
}

impl SlEnsemble {
    /// The ensemble of `members` (at least one; all with the first one's output head and
    /// speed scales).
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
                ("v_max", m.v_max != first.v_max),
                ("omega_max", m.omega_max != first.omega_max),
                ("head", m.head != first.head),
            ];
            if let Some((field, _)) = differs.iter().find(|(_, d)| *d) {
                return Err(LearnError::Config {
                    field: "members",
                    value: format!("model {} differs from model 1 in its {field}", k + 1),
                    allowed: "models with the same output head and speed scales",
                });
            }
        }
        let mut layouts: Vec<SensorLayout> = Vec::new();
        let sensor_of = members
            .iter()
            .map(|m| match layouts.iter().position(|l| *l == m.layout) {
                Some(i) => i,
                None => {
                    layouts.push(m.layout.clone());
                    layouts.len() - 1
                }
            })
            .collect();
        Ok(Self {
            members,
            layouts,
            sensor_of,
        })
    }

    /// Saves the ensemble as one model file: the members' networks under `m0.`, `m1.`, ...
    /// with their settings (shared keys when all members share them). A one-member
    /// ensemble writes the file [`SlController::save`] would.
    pub fn save(&self, path: &Path) -> Result<(), LearnError> {
        let members: Vec<_> = self
            .members
            .iter()
            .map(|m| (&m.net, m.metadata()))
            .collect();
        Net::save_members(path, &members)
    }

    /// Loads an ensemble file written by [`SlEnsemble::save`], or a single model file
    /// as a one-member ensemble (which drives exactly as the model alone).
    pub fn load(path: &Path) -> Result<Self, LearnError> {
        let members = Net::load_members(path)?
            .into_iter()
            .map(|(net, meta)| SlController::from_parts(net, meta, path))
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

    /// (v, omega) for one input vector per member (`inputs[k]` member k's): the first
    /// member's head on the mean output.
    pub fn predict(&self, inputs: &[Vec<f32>]) -> (f64, f64) {
        let mut mean = self.members[0].net.forward(&inputs[0], 1);
        for (m, f) in self.members[1..].iter().zip(&inputs[1..]) {
            for (a, b) in mean.iter_mut().zip(m.net.forward(f, 1)) {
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
    fn layouts(&self) -> &[SensorLayout] {
        &self.layouts
    }

    fn start(&mut self) {
        self.members.iter_mut().for_each(SensingController::start);
    }

    fn act_observed(&mut self, obs: &[Observation], limits: DriveLimits) -> Command {
        let inputs: Vec<Vec<f32>> = self
            .members
            .iter_mut()
            .zip(&self.sensor_of)
            .map(|(m, &s)| m.step_inputs(obs[s].clone()))
            .collect();
        let (v, omega) = self.predict(&inputs);
        let cmd = limits.clamp(Command { v, omega });
        for m in &mut self.members {
            m.executed(cmd);
        }
        cmd
    }
}

impl GoalController for SlEnsemble {
    fn reset(&mut self, _world: &GoalWorld) {
        self.start();
    }

    fn act(&mut self, world: &GoalWorld) -> Command {
        let obs = observe_all(world, &self.layouts);
        self.act_observed(&obs, world.map().robot.limits())
    }

    fn sensors(&self) -> Option<&SensorLayout> {
        self.layouts.first()
    }
}
