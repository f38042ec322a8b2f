//! `GoalSeekingCore`: the goal-seeking task on one map ([`socnav_env::GoalSeekingEnv`],
//! Khare et al. 2018) for the Python `socnav/GoalSeeking-v0` env. The observation is the
//! goal controllers' feature vector as a flat `float32` array, the reward the paper's
//! frame reward (`socnav_goal::RewardParams::frame`), and the step's info carries the
//! outcome, the path length, what was hit, the smallest reading and the clamped command.
//! `observe` gives the raw readings through any sensor layouts (a goal policy's own);
//! `render_rgb` draws the frame with socnav-render's goal-seeking frame drawer.

use crate::crowd::env_action;
use crate::errors::{env_error, value_error};
use crate::kwargs::{named, toml_value};
use crate::spaces::space_spec;
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::exceptions::PyOSError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use socnav_env::{ActionKind, EnvError, GoalEnvOptions, GoalInfo, GoalSeekingEnv};
use socnav_goal::{Collider, GoalError, GoalMap, RewardParams, SensorLayout};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What a goal-seeking map is, for errors about the `map` keyword.
const MAP_KINDS: &str = "a goal-seeking map is a TOML file with the walls ([bounds]), \
    [start] and [goal] regions and obstacles (maps/*.toml), which may merge a ROS \
    map_server map (YAML + PGM) through `static_map = \"room.yaml\"`, as maps/lab.toml does";

/// The goal-seeking task on one map.
#[pyclass(module = "socnav._socnav")]
pub struct GoalSeekingCore {
    env: GoalSeekingEnv,
    obs: Vec<f32>,
    map_name: String,
    /// The robot's positions since the reset, kept when rendering is asked for.
    trail: Option<Vec<[f64; 2]>>,
}

/// The map at `path`: an unreadable file is `OSError`, a bad one `ValueError`; both name
/// the file, and those that are no map at all say what a map is. A bare map_server YAML
/// is refused with how to use it.
fn load_map(path: &Path) -> PyResult<GoalMap> {
    GoalMap::load(path).map_err(|e| {
        let yaml = path
            .extension()
            .and_then(|x| x.to_str())
            .is_some_and(|x| matches!(x.to_ascii_lowercase().as_str(), "yaml" | "yml"));
        match e {
            // The file named: the map, or the map_server YAML or image it merges.
            GoalError::Io { path, source } if source.kind() != std::io::ErrorKind::InvalidData => {
                PyOSError::new_err(format!("map: {path}: {source}; {MAP_KINDS}"))
            }
            GoalError::Parse { .. } if yaml => value_error(format!(
                "map: {} is a ROS map_server YAML, which holds an occupancy image only: \
                 write a TOML map with [start] and [goal] regions and `static_map = \"{}\"`; \
                 {MAP_KINDS}",
                path.display(),
                path.file_name().unwrap_or_default().to_string_lossy()
            )),
            e @ (GoalError::Parse { .. } | GoalError::Io { .. }) => {
                value_error(format!("map: {}; {MAP_KINDS}", flat(&e)))
            }
            other => value_error(format!("map: {}", flat(&other))),
        }
    })
}

/// An error's message on one line (TOML's parser reports over several).
fn flat(e: &dyn std::fmt::Display) -> String {
    e.to_string()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// A sensor layout from its preset name; the error lists the names.
fn sensor_layout(name: &str) -> PyResult<SensorLayout> {
    SensorLayout::preset(name).ok_or_else(|| {
        value_error(format!(
            "layout: unknown sensor layout `{name}`: allowed {}",
            SensorLayout::PRESET_NAMES.join(", ")
        ))
    })
}

/// Reward weights: the defaults with the dict's keys (`RewardParams`' field names) set.
fn reward_params(reward: Option<&Bound<'_, PyDict>>) -> PyResult<RewardParams> {
    let Some(reward) = reward else {
        return Ok(RewardParams::default());
    };
    let mut table = toml::Table::new();
    for (k, v) in reward.iter() {
        let key: String = k
            .extract()
            .map_err(|_| value_error(format!("reward: key {k} is not a string")))?;
        let value = toml_value(&format!("reward.{key}"), &v)?;
        table.insert(key, value);
    }
    toml::Value::Table(table)
        .try_into::<RewardParams>()
        .map_err(|e| value_error(format!("reward: {}", flat(&e))))
}

/// The options from keyword values (validated by `GoalSeekingEnv::new`).
pub fn goal_options(
    action: &str,
    layout: &str,
    reward: Option<&Bound<'_, PyDict>>,
    v_actions: Option<Vec<f64>>,
    omega_actions: Option<Vec<f64>>,
    distance_scale: Option<f64>,
) -> PyResult<GoalEnvOptions> {
    let defaults = GoalEnvOptions::default();
    Ok(GoalEnvOptions {
        layout: sensor_layout(layout)?,
        reward: reward_params(reward)?,
        v_actions: v_actions.unwrap_or(defaults.v_actions),
        omega_actions: omega_actions.unwrap_or(defaults.omega_actions),
        action: named::<ActionKind>("action", action)?,
        distance_scale,
    })
}

/// What was hit, as `(kind, index)`: `("wall", None)`, `("obstacle", i)` (static polygon
/// `i`) or `("dynamic", i)` (dynamic obstacle `i`).
fn collider_parts(c: Collider) -> (&'static str, Option<usize>) {
    match c {
        Collider::Wall => ("wall", None),
        Collider::Obstacle(i) => ("obstacle", Some(i)),
        Collider::Dynamic(i) => ("dynamic", Some(i)),
    }
}

/// The info dict of a step.
fn step_info<'py>(py: Python<'py>, info: &GoalInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(intern!(py, "outcome"), info.outcome.name())?;
    d.set_item(intern!(py, "travelled"), info.travelled)?;
    let (kind, index) = match info.collider.map(collider_parts) {
        Some((kind, index)) => (Some(kind), index),
        None => (None, None),
    };
    d.set_item(intern!(py, "collider"), kind)?;
    d.set_item(intern!(py, "collider_index"), index)?;
    d.set_item(intern!(py, "min_reading"), info.min_reading)?;
    d.set_item(intern!(py, "command"), (info.command.v, info.command.omega))?;
    Ok(d)
}

impl GoalSeekingCore {
    fn record_pose(&mut self) {
        if let (Some(trail), Some(w)) = (&mut self.trail, self.env.world()) {
            trail.push([w.pose.position.x, w.pose.position.y]);
        }
    }
}

#[pymethods]
impl GoalSeekingCore {
    #[new]
    #[pyo3(signature = (map=None, action="discrete", layout="front3", reward=None, v_actions=None,
                        omega_actions=None, distance_scale=None, record=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        map: Option<PathBuf>,
        action: &str,
        layout: &str,
        reward: Option<&Bound<'_, PyDict>>,
        v_actions: Option<Vec<f64>>,
        omega_actions: Option<Vec<f64>>,
        distance_scale: Option<f64>,
        record: bool,
    ) -> PyResult<Self> {
        let options = goal_options(
            action,
            layout,
            reward,
            v_actions,
            omega_actions,
            distance_scale,
        )?;
        let Some(map) = map else {
            return Err(value_error(format!("map: required ({MAP_KINDS})")));
        };
        let map = load_map(&map)?;
        let map_name = map.name.clone();
        let env = GoalSeekingEnv::new(Arc::new(map), options).map_err(env_error)?;
        let obs = vec![0.0; socnav_env::Env::obs_len(&env)];
        Ok(Self {
            env,
            obs,
            map_name,
            trail: record.then(Vec::new),
        })
    }

    /// The sensor layout presets `layout` accepts.
    #[staticmethod]
    fn layout_names() -> Vec<&'static str> {
        SensorLayout::PRESET_NAMES.to_vec()
    }

    /// The default reward weights by name (the keys `reward` accepts), from
    /// `RewardParams`' own serialisation.
    #[staticmethod]
    fn reward_defaults() -> PyResult<Vec<(String, f64)>> {
        let table = toml::Table::try_from(RewardParams::default()).map_err(value_error)?;
        Ok(table
            .into_iter()
            .filter_map(|(k, v)| v.as_float().map(|f| (k, f)))
            .collect())
    }

    /// The observation space spec (see `socnav._spaces`).
    fn observation_space<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        space_spec(py, socnav_env::Env::observation_space(&self.env))
    }

    /// The action space spec.
    fn action_space<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        space_spec(py, socnav_env::Env::action_space(&self.env))
    }

    /// The discrete action set as `(v, omega)` pairs, v-major.
    fn commands(&self) -> Vec<(f64, f64)> {
        self.env.commands().iter().map(|c| (c.v, c.omega)).collect()
    }

    /// The goal-distance normalisation in use, metres.
    fn distance_scale(&self) -> f64 {
        self.env.distance_scale()
    }

    /// The map's name.
    fn map_name(&self) -> String {
        self.map_name.clone()
    }

    /// Starts episode `seed` (`GoalWorld::new(map, seed)`), or the one after the last
    /// (episode 0 first): (observation, `{"episode": seed}`).
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let info = socnav_env::Env::reset_seeded_into(&mut self.env, seed, &mut self.obs)
            .map_err(env_error)?;
        let d = PyDict::new(py);
        d.set_item("episode", info.episode)?;
        if let Some(trail) = &mut self.trail {
            trail.clear();
        }
        self.record_pose();
        Ok((PyArray1::from_slice(py, &self.obs), d))
    }

    /// One step: (observation, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let a = env_action(self.env.options().action, action)?;
        let step =
            socnav_env::Env::step_into(&mut self.env, a, &mut self.obs).map_err(env_error)?;
        self.record_pose();
        Ok((
            PyArray1::from_slice(py, &self.obs),
            step.reward,
            step.terminated,
            step.truncated,
            step_info(py, &step.info)?,
        ))
    }

    /// The current frame as `(height, width, 3)` RGB bytes, drawn by socnav-render: walls,
    /// obstacles, moving discs, the goal, the trail since the reset (when made with
    /// `record=True`, which `render_mode="rgb_array"` sets) and the sensors' rays.
    #[pyo3(signature = (width=480))]
    fn render_rgb<'py>(&self, py: Python<'py>, width: u32) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let Some(w) = self.env.world() else {
            return Err(env_error(EnvError::NeedsReset));
        };
        if !(64..=4096).contains(&width) {
            return Err(value_error(format!("width: {width} (allowed: 64..=4096)")));
        }
        let map = w.map();
        let layout = &self.env.options().layout;
        let seen = w.observe(layout);
        let frame = socnav_render::GoalFrame {
            bounds: [
                map.bounds.min.x,
                map.bounds.min.y,
                map.bounds.max.x,
                map.bounds.max.y,
            ],
            polygons: map
                .polygons
                .iter()
                .map(|p| p.iter().map(|v| [v.x, v.y]).collect())
                .collect(),
            discs: w
                .dynamic()
                .discs()
                .iter()
                .map(|d| [d.position.x, d.position.y, d.radius])
                .collect(),
            goal: [w.goal.x, w.goal.y],
            goal_tolerance: map.goal_spec.tolerance,
            robot: [w.pose.position.x, w.pose.position.y, w.pose.heading],
            robot_radius: map.robot.radius,
            trail: self.trail.clone().unwrap_or_default(),
            sensors: layout
                .angles
                .iter()
                .zip(&seen.readings)
                .map(|(a, r)| [*a, *r, layout.range])
                .collect(),
            caption: format!(
                "{}  t = {:.1} s  {}",
                self.map_name,
                w.time,
                w.outcome.name()
            ),
        };
        let canvas = socnav_render::draw_goal_frame(&frame, width);
        let (wd, ht) = (canvas.width() as usize, canvas.height() as usize);
        let rgb: Vec<u8> = canvas
            .pixmap
            .pixels()
            .iter()
            .flat_map(|p| {
                let c = p.demultiply();
                [c.red(), c.green(), c.blue()]
            })
            .collect();
        PyArray1::from_vec(py, rgb).reshape([ht, wd, 3])
    }

    /// What the robot senses now through each layout of `layouts_json` (a JSON list of
    /// sensor layouts, as a goal policy's `layouts_json()` gives): `(goal_distance,
    /// heading_error, readings)` per layout, what a goal policy's `act_observations` takes.
    fn observe(&self, layouts_json: &str) -> PyResult<Vec<(f64, f64, Vec<f64>)>> {
        let Some(w) = self.env.world() else {
            return Err(env_error(EnvError::NeedsReset));
        };
        let layouts: Vec<SensorLayout> = serde_json::from_str(layouts_json)
            .map_err(|e| value_error(format!("layouts: not a JSON list of sensor layouts: {e}")))?;
        Ok(layouts
            .iter()
            .map(|l| {
                let o = w.observe(l);
                (o.goal_distance, o.heading_error, o.readings)
            })
            .collect())
    }

    /// The world as a dict (for inspection and tests): robot `pose` `[x, y, heading]`,
    /// `goal` `[x, y]`, `time`, `steps`, `distance`, `outcome` and the dynamic obstacles'
    /// `[x, y, vx, vy, radius]`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let Some(w) = self.env.world() else {
            return Err(env_error(EnvError::NeedsReset));
        };
        let d = PyDict::new(py);
        let p = w.pose;
        d.set_item("pose", vec![p.position.x, p.position.y, p.heading])?;
        d.set_item("goal", vec![w.goal.x, w.goal.y])?;
        d.set_item("time", w.time)?;
        d.set_item("steps", w.steps)?;
        d.set_item("distance", w.distance)?;
        d.set_item(intern!(py, "outcome"), w.outcome.name())?;
        let dynamic: Vec<Vec<f64>> = w
            .dynamic()
            .discs()
            .iter()
            .map(|o| {
                vec![
                    o.position.x,
                    o.position.y,
                    o.velocity.x,
                    o.velocity.y,
                    o.radius,
                ]
            })
            .collect();
        d.set_item("dynamic", dynamic)?;
        Ok(d)
    }
}
