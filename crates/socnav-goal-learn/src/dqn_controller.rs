//! The trained Q-network as a controller ([`DqnController`]): the greedy command for an
//! observation, the per-episode input history, and its safetensors file (weights with the
//! sensor layout, scale and command set in the metadata).

use crate::controller::GoalController;
use crate::error::LearnError;
use crate::features::sl_width;
use crate::model_meta::ModelMeta;
use crate::net::Net;
use socnav_goal::{Command, GoalWorld, Observation, SensorLayout};
use std::collections::BTreeMap;
use std::path::Path;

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

/// Index of the largest value (the first of equals).
pub(crate) fn argmax(q: &[f32]) -> usize {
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
        let layout = m.layout()?;
        let actions: Vec<Command> = m.json("actions")?;
        if actions.is_empty()
            || actions
                .iter()
                .any(|a| !(a.v.is_finite() && a.omega.is_finite()))
        {
            return Err(m.error(
                "actions",
                "allowed a non-empty list of finite (v, omega) commands",
            ));
        }
        let distance_scale = m.positive("distance_scale", crate::model_meta::MAX_DISTANCE_SCALE)?;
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
    fn layouts(&self) -> &[SensorLayout] {
        std::slice::from_ref(&self.layout)
    }

    fn start(&mut self) {
        self.past.clear();
    }

    fn act_observed(&mut self, obs: &[Observation], limits: socnav_goal::DriveLimits) -> Command {
        let f = crate::features::step_features(
            obs[0].clone(),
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
        let limits = world.map().robot.limits();
        crate::controller::SensingController::act_observed(self, std::slice::from_ref(&obs), limits)
    }

    fn sensors(&self) -> Option<&SensorLayout> {
        Some(&self.layout)
    }
}
