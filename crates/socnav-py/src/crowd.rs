//! `CrowdNavCore`: one CrowdNav world ([`socnav_env::CrowdNavEnv`]) for the Python
//! `socnav/CrowdNav-v0` and `socnav/mo-crowdnav-v0` envs. A step's observation and info
//! come back as the space's values (`step_values`: a dict of NumPy arrays for a dict
//! observation; the info with CrowdNav's event, `dmin` and the named reward vector). When
//! asked to, it keeps the episode's log so `render()` can draw frames with socnav-render.

use crate::errors::{env_error, value_error};
use crate::kwargs::{env_config, named};
use crate::spaces::space_spec;
use crate::step_values::{ObservationValue, StepInfoValue, reset_info};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyInt};
use socnav_env::{
    ActionKind, CrowdNavEnv, CrowdNavOptions, EnvAction, OBJECTIVE_NAMES, ObservationKind,
    ResetRequest,
};
use socnav_learn::LearnedReward;
use socnav_sim::{Action, EpisodeLog, Phase, Transition, Vec2};
use std::path::PathBuf;

/// One CrowdNav world.
#[pyclass(module = "socnav._socnav")]
pub struct CrowdNavCore {
    env: CrowdNavEnv,
    obs: Vec<f32>,
    log: Option<EpisodeLog>,
    record: bool,
    learned: Option<LearnedReward>,
    value: ObservationValue,
    info: StepInfoValue,
}

/// An action from Python: an index for a discrete space, two numbers for a continuous one.
pub fn env_action(kind: ActionKind, action: &Bound<'_, PyAny>) -> PyResult<EnvAction> {
    match kind {
        ActionKind::Discrete => {
            // A Python int directly; NumPy integers and other indexables through `__index__`.
            let i: i64 = match action.extract::<i64>() {
                Ok(i) if action.is_instance_of::<PyInt>() => i,
                _ => action
                    .call_method0("__index__")
                    .and_then(|i| i.extract())
                    .map_err(|_| {
                        value_error(format!("action: {action} is not an integer index"))
                    })?,
            };
            usize::try_from(i).map(EnvAction::Discrete).map_err(|_| {
                value_error(format!("action: {i} is outside the discrete action space"))
            })
        }
        ActionKind::Continuous => {
            let v: Vec<f64> = action
                .call_method0("tolist")
                .unwrap_or_else(|_| action.clone())
                .extract()
                .map_err(|_| value_error(format!("action: {action} is not two numbers")))?;
            match v.as_slice() {
                [a, b] => Ok(EnvAction::Continuous([*a, *b])),
                _ => Err(value_error(format!(
                    "action: {} values given, a continuous action has 2",
                    v.len()
                ))),
            }
        }
    }
}

/// SARL_f's learned reward, when a reward model is given (its order checked against
/// `objective_order`, if given).
fn learned_reward(
    config: &socnav_sim::EnvConfig,
    reward_model: Option<PathBuf>,
    objective_order: Option<&str>,
) -> PyResult<Option<LearnedReward>> {
    let order = objective_order
        .map(|o| {
            socnav_mo::ObjectiveOrder::parse(o)
                .map_err(|e| value_error(format!("objective_order: {e}")))
        })
        .transpose()?;
    let Some(path) = reward_model else {
        if order.is_some() {
            return Err(value_error(
                "objective_order: only used with reward_model (the trained reward model of a \
                 SARL_f run, reward_model.safetensors)",
            ));
        }
        return Ok(None);
    };
    if config.sim.human_num == 0 {
        return Err(value_error(
            "reward_model: the learned reward scores one row per human and the environment has \
             none (humans = 0)",
        ));
    }
    LearnedReward::load(&path, order.as_ref())
        .map(Some)
        .map_err(value_error)
}

/// The options from keyword values.
pub fn crowd_options(
    observation: &str,
    action: &str,
    max_humans: Option<usize>,
    phase: &str,
    multiagent: bool,
) -> PyResult<CrowdNavOptions> {
    Ok(CrowdNavOptions {
        observation: named::<ObservationKind>("observation", observation)?,
        action: named::<ActionKind>("action", action)?,
        max_humans,
        phase: named::<Phase>("phase", phase)?,
        multiagent,
    })
}

impl CrowdNavCore {
    /// The wrapped env.
    pub fn env(&self) -> &CrowdNavEnv {
        &self.env
    }

    /// The wrapped env, mutably (a policy's decision computes the step's plan).
    pub fn env_mut(&mut self) -> &mut CrowdNavEnv {
        &mut self.env
    }
}

/// A scripted robot's command `(a, b)`: `(vx, vy)` for a holonomic robot, `(v, rotation)`
/// for a unicycle.
fn command_of(env: &CrowdNavEnv, action: &Bound<'_, PyAny>) -> Option<Action> {
    let (a, b): (f64, f64) = action.extract().ok()?;
    Some(Action::from_components(
        env.config().robot.kinematics,
        [a, b],
    ))
}

#[pymethods]
impl CrowdNavCore {
    #[new]
    #[pyo3(signature = (config=None, overrides=None, observation="dict", action="discrete",
                        max_humans=None, phase="train", multiagent=true, record=false,
                        reward_model=None, objective_order=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        config: Option<PathBuf>,
        overrides: Option<&Bound<'_, PyDict>>,
        observation: &str,
        action: &str,
        max_humans: Option<usize>,
        phase: &str,
        multiagent: bool,
        record: bool,
        reward_model: Option<PathBuf>,
        objective_order: Option<&str>,
    ) -> PyResult<Self> {
        let config = env_config(config, overrides)?;
        let learned = learned_reward(&config, reward_model, objective_order)?;
        let options = crowd_options(observation, action, max_humans, phase, multiagent)?;
        let env = CrowdNavEnv::new(config, options).map_err(env_error)?;
        let obs = vec![0.0; socnav_env::Env::obs_len(&env)];
        let value = ObservationValue::new(py, env.layout().space());
        Ok(Self {
            env,
            obs,
            value,
            info: StepInfoValue::new(py),
            log: None,
            record,
            learned,
        })
    }

    /// The observation space spec (see `socnav._spaces`).
    fn observation_space<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        space_spec(py, socnav_env::Env::observation_space(&self.env))
    }

    /// The action space spec.
    fn action_space<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        space_spec(py, socnav_env::Env::action_space(&self.env))
    }

    /// The objective names of the reward vector, in order.
    #[staticmethod]
    fn reward_names() -> Vec<&'static str> {
        OBJECTIVE_NAMES.to_vec()
    }

    /// The validated configuration as TOML (every key, defaults included).
    fn config_toml(&self) -> String {
        self.env.config().to_toml_string()
    }

    /// The number of cases of `phase`.
    fn case_count(&self, phase: &str) -> PyResult<u64> {
        Ok(self.env.case_count(named::<Phase>("phase", phase)?))
    }

    /// Starts an episode: case `case` of `phase` exactly, else the case `seed` picks
    /// (`seed mod case_count`, later resets continuing from it), else the next case.
    #[pyo3(signature = (seed=None, phase=None, case=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        phase: Option<&str>,
        case: Option<u64>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
        let phase = match phase {
            Some(p) => named::<Phase>("phase", p)?,
            None => self.env.options().phase,
        };
        let id = self
            .env
            .reset_into(ResetRequest { seed, phase, case }, &mut self.obs)
            .map_err(env_error)?;
        self.log = self
            .record
            .then(|| EpisodeLog::begin(id, "python", self.env.world()));
        Ok((self.value.build(py, &self.obs)?, reset_info(py, &id)?))
    }

    /// One step: (observation, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, f64, bool, bool, Bound<'py, PyDict>)> {
        let discrete = self.env.options().action == ActionKind::Discrete;
        // A plain index skips the command check (a failed tuple extraction builds an
        // exception, which costs as much as the simulation step).
        let index = discrete && action.is_instance_of::<PyInt>();
        let command = if index {
            None
        } else {
            command_of(&self.env, action).filter(|_| discrete)
        };
        let (command, step) = match command {
            // A scripted robot's command (e.g. from an ORCA policy) in a discrete env.
            Some(command) => (
                command,
                self.env
                    .step_command_into(command, &mut self.obs)
                    .map_err(env_error)?,
            ),
            None => {
                let a = env_action(self.env.options().action, action)?;
                let step = socnav_env::Env::step_into(&mut self.env, a, &mut self.obs)
                    .map_err(env_error)?;
                (self.env.actions().resolve(a), step)
            }
        };
        let mut reward = step.reward;
        if let Some(learned) = &self.learned {
            let world = self.env.world();
            let humans: Vec<_> = world.human_observations().collect();
            reward = learned.step_reward(world.robot(), &humans, &step.info.outcome);
        }
        if let Some(log) = &mut self.log {
            let world = self.env.world();
            let robot = world.robot();
            let t = Transition {
                outcome: step.info.outcome,
                reward: step.reward,
                reward_vector: step.reward_vector,
                d_min: step.info.dmin,
                robot_velocity: Vec2::new(robot.vx, robot.vy),
                robot_position: Vec2::new(robot.px, robot.py),
                robot_theta: robot.theta,
            };
            log.record(command, &t, None, world);
        }
        let info = self
            .info
            .build(py, &step.info, &step.reward_vector, step.reward)?;
        Ok((
            self.value.build(py, &self.obs)?,
            reward,
            step.terminated,
            step.truncated,
            info,
        ))
    }

    /// The observation after each of the 81 discrete actions, `(81, obs_len)`, with the
    /// humans' next states from the simulator's plan for this step, and each action's
    /// (reward, terminated, truncated) as three arrays. The world does not change.
    #[allow(clippy::type_complexity)]
    fn lookahead<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let l = self.env.lookahead().map_err(env_error)?;
        let n = l.len();
        let obs = PyArray1::from_vec(py, l.observations).reshape([n, l.obs_len])?;
        let rewards: Vec<f64> = l.steps.iter().map(|s| s.reward).collect();
        let term: Vec<bool> = l.steps.iter().map(|s| s.terminated).collect();
        let trunc: Vec<bool> = l.steps.iter().map(|s| s.truncated).collect();
        Ok((
            obs,
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, term),
            PyArray1::from_vec(py, trunc),
        ))
    }

    /// The current frame as an `(height, width, 3)` `uint8` RGB array (needs
    /// `record=True`, which `render_mode="rgb_array"` sets).
    #[pyo3(signature = (width=480))]
    fn render_rgb<'py>(&self, py: Python<'py>, width: u32) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let Some(log) = &self.log else {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(
                "render needs an episode recorded from its reset: make the env with \
                 render_mode=\"rgb_array\" and call reset first",
            ));
        };
        if !(64..=4096).contains(&width) {
            return Err(value_error(format!("width: {width} (allowed: 64..=4096)")));
        }
        let style = socnav_render::FrameStyle {
            width,
            ..Default::default()
        };
        let scene = socnav_render::Scene::new(log, style).map_err(value_error)?;
        let canvas = scene.draw(scene.frames() - 1);
        let (w, h) = (canvas.width() as usize, canvas.height() as usize);
        let rgb: Vec<u8> = canvas
            .pixmap
            .data()
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        PyArray1::from_vec(py, rgb).reshape([h, w, 3])
    }

    /// The robot's full state and the humans' observable states as a dict of lists (for
    /// inspection and tests).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let world = self.env.world();
        let r = world.robot();
        let d = PyDict::new(py);
        d.set_item(
            "robot",
            vec![
                r.px, r.py, r.vx, r.vy, r.radius, r.gx, r.gy, r.v_pref, r.theta,
            ],
        )?;
        let humans: Vec<Vec<f64>> = world
            .human_observations()
            .map(|h| vec![h.px, h.py, h.vx, h.vy, h.radius])
            .collect();
        d.set_item("humans", humans)?;
        d.set_item("time", world.time())?;
        Ok(d)
    }
}
