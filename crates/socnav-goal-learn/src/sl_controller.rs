//! The trained supervised regressor as a controller ([`SlController`]): decoding its output
//! into (v, omega), the per-episode input history, and its safetensors file (weights with
//! the sensor layout, scales and output head in the metadata).

use crate::command_head::CommandHead;
use crate::controller::{GoalController, SensingController};
use crate::error::LearnError;
use crate::net::Net;
use socnav_goal::{Command, DriveLimits, GoalWorld, Observation, SensorLayout};
use std::collections::BTreeMap;
use std::path::Path;

use crate::features::{odometry_features, sl_input_width, step_features};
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
