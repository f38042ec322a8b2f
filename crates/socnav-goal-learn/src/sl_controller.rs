//! The trained supervised regressor as a controller ([`SlController`]): decoding its output
//! into (v, omega), the per-episode input history, and its safetensors file (weights with
//! the sensor layout, scales and output head in the metadata).

use crate::command_head::CommandHead;
use crate::controller::{GoalController, SensingController};
use crate::error::LearnError;
use crate::features::{odometry_features, sl_input_width, step_features};
use crate::model_meta::{MAX_DISTANCE_SCALE, MAX_OMEGA, MAX_V, ModelMeta};
use crate::net::Net;
use socnav_goal::{Command, DriveLimits, GoalWorld, Observation, SensorLayout};
use std::collections::{BTreeMap, VecDeque};
use std::path::Path;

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
    /// Frames of reading changes among the inputs (0: none).
    pub history_frames: usize,
    /// Whether the previous executed command is an input.
    pub odometry: bool,
    /// The episode's previous observations, newest first (`history_frames` of them).
    pub past: VecDeque<Observation>,
    /// The command executed in the previous frame (with `odometry`).
    pub last_command: Option<Command>,
}

impl SlController {
    /// The network input of one step: `obs`'s features with the reading changes over
    /// the frames of `past` (which `obs` joins) and, with odometry, the `last` executed
    /// command.
    pub fn inputs(
        &self,
        obs: Observation,
        past: &mut VecDeque<Observation>,
        last: Option<Command>,
    ) -> Vec<f32> {
        let mut f = step_features(
            obs,
            past,
            self.distance_scale,
            self.layout.range,
            self.history_frames,
        );
        if self.odometry {
            f.extend(odometry_features(last, self.v_max, self.omega_max));
        }
        f
    }

    /// This frame's network input from `obs`, which joins the episode's past frames.
    pub fn step_inputs(&mut self, obs: Observation) -> Vec<f32> {
        let mut past = std::mem::take(&mut self.past);
        let f = self.inputs(obs, &mut past, self.last_command);
        self.past = past;
        f
    }

    /// Records `cmd` (clamped as the drive will execute it; the simulator clamps the same
    /// way) as this frame's command, the next frame's odometry input; returns it.
    pub fn executed(&mut self, cmd: Command) -> Command {
        self.last_command = Some(cmd);
        cmd
    }

    /// (v, omega) for a feature vector.
    pub fn predict(&self, features: &[f32]) -> (f64, f64) {
        let out = self.net.forward(features, 1);
        let (v, w) = self.head.decode(&out);
        (v as f64 * self.v_max, w as f64 * self.omega_max)
    }

    /// Saves to safetensors (weights + layout and scales as metadata).
    pub fn save(&self, path: &Path) -> Result<(), LearnError> {
        self.net.save(path, self.metadata())
    }

    /// The settings a model file records next to the weights.
    pub(crate) fn metadata(&self) -> BTreeMap<String, String> {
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
        m.insert("history".into(), (self.history_frames > 0).to_string());
        m.insert("history_frames".into(), self.history_frames.to_string());
        m.insert("odometry".into(), self.odometry.to_string());
        m
    }

    /// Loads a model saved by [`SlController::save`].
    pub fn load(path: &Path) -> Result<Self, LearnError> {
        let (net, m) = Net::load(path)?;
        Self::from_parts(net, m, path)
    }

    /// The controller of `net` with the settings of a model file's metadata `m` (read
    /// from `path`, which errors name).
    pub(crate) fn from_parts(
        net: Net,
        m: BTreeMap<String, String>,
        path: &Path,
    ) -> Result<Self, LearnError> {
        let m = ModelMeta::new(path, m);
        m.expect_kind("sl", "a supervised model")?;
        let layout = m.layout()?;
        let bins = |k: &'static str| -> Result<usize, LearnError> {
            m.get(k)?
                .parse()
                .ok()
                .filter(|&b: &usize| b == 0 || (3..=255).contains(&b))
                .ok_or_else(|| m.error(k, "not 0 (regression) or a class count in 3..=255"))
        };
        // Models written before `v_bins` existed regress v.
        let head = CommandHead {
            v_bins: match m.optional("v_bins") {
                Some(_) => bins("v_bins")?,
                None => 0,
            },
            omega_bins: bins("omega_bins")?,
            // Models written before `joint` existed classify v and omega apart.
            joint: m.flag("joint"),
            v_quantile: match m.optional("v_quantile") {
                None => 0.0,
                Some(q) => q
                    .parse::<f32>()
                    .ok()
                    .filter(|q| (0.0..1.0).contains(q))
                    .ok_or_else(|| {
                        m.error("v_quantile", format!("`{q}`, allowed a number in [0, 1)"))
                    })?,
            },
        };
        if head.joint && (head.v_bins == 0 || head.omega_bins == 0) {
            return Err(m.error("joint", "joint classes need v_bins and omega_bins > 0"));
        }
        // Models written before `history` / `odometry` existed have neither, and those
        // written before `history_frames` one frame of changes.
        let history_frames = match (m.flag("history"), m.optional("history_frames")) {
            (false, _) => 0,
            (true, None) => 1,
            (true, Some(k)) => k
                .parse::<usize>()
                .ok()
                .filter(|k| (1..=8).contains(k))
                .ok_or_else(|| m.error("history_frames", format!("`{k}`, allowed 1..=8")))?,
        };
        let odometry = m.flag("odometry");
        if net.input != sl_input_width(layout.angles.len(), history_frames, odometry)
            || net.output != head.outputs()
        {
            return Err(m.error(
                "layout",
                format!(
                    "{} rays do not fit a network of {} inputs and {} outputs",
                    layout.angles.len(),
                    net.input,
                    net.output
                ),
            ));
        }
        Ok(Self {
            net,
            layout,
            distance_scale: m.positive("distance_scale", MAX_DISTANCE_SCALE)?,
            v_max: m.positive("v_max", MAX_V)?,
            omega_max: m.positive("omega_max", MAX_OMEGA)?,
            head,
            history_frames,
            odometry,
            past: VecDeque::new(),
            last_command: None,
        })
    }
}

impl SensingController for SlController {
    fn layouts(&self) -> &[SensorLayout] {
        std::slice::from_ref(&self.layout)
    }

    fn start(&mut self) {
        self.past.clear();
        self.last_command = None;
    }

    fn act_observed(&mut self, obs: &[Observation], limits: DriveLimits) -> Command {
        let f = self.step_inputs(obs[0].clone());
        let (v, omega) = self.predict(&f);
        self.executed(limits.clamp(Command { v, omega }))
    }
}

impl GoalController for SlController {
    fn reset(&mut self, _world: &GoalWorld) {
        self.start();
    }

    fn act(&mut self, world: &GoalWorld) -> Command {
        let obs = world.observe(&self.layout);
        self.act_observed(std::slice::from_ref(&obs), world.map().robot.limits())
    }

    fn sensors(&self) -> Option<&SensorLayout> {
        Some(&self.layout)
    }
}
