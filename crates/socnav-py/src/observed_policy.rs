//! `ObservedPolicyCore`: a crowd robot policy acting on observations alone, with no env:
//! `act(robot, humans, mask)` and `act_batch(...)` over the `Dict` observation's arrays.
//! The policy is built by the same library call as `socnav eval` (every check of
//! [`RobotPolicySpec::policies`]) and decides through [`socnav_policy::ObservedActor`]:
//! the look-ahead lets each human keep its observed velocity for the step (CrowdNav's
//! `propagate`), where a policy acting in an env looks ahead on the simulator's plan.

use crate::errors::{env_error, value_error};
use crate::policy::{policies_for, policy_spec};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use socnav_env::{ActionKind, CrowdActions, HUMAN_DIM, ROBOT_DIM, scene_of_dict};
use socnav_policy::ObservedActor;
use socnav_sim::Action;
use std::path::PathBuf;

/// A crowd robot policy acting on observations.
#[pyclass(module = "socnav._socnav", unsendable)]
pub struct ObservedPolicyCore {
    actor: ObservedActor,
    gamma: f64,
    action: ActionKind,
    discrete: Vec<Action>,
    model: Option<PathBuf>,
}

impl ObservedPolicyCore {
    /// The command for one observation's arrays.
    fn decide(&mut self, robot: &[f64], humans: &[f64], mask: Option<&[f64]>) -> PyResult<Action> {
        let scene = scene_of_dict(robot, humans, mask).map_err(env_error)?;
        Ok(self.actor.act(&scene).action)
    }

    /// The index of `command` in CrowdNav's discrete action set.
    fn index_of(&self, command: Action) -> PyResult<usize> {
        self.discrete.iter().position(|a| *a == command).ok_or_else(|| {
            value_error(format!(
                "action: policy {}'s command {:?} is not one of CrowdNav's discrete actions for \
                 this configuration's robot (v_pref and kinematics as configured); use \
                 action=\"continuous\" to get the command's two numbers",
                self.actor.name(),
                command.components()
            ))
        })
    }
}

#[pymethods]
impl ObservedPolicyCore {
    /// `policy` (with its model files) for worlds of `env`'s configuration, or of `config`
    /// with the keyword `overrides` (the env's keywords); `action` is `discrete` (indices into CrowdNav's
    /// 81 actions) or `continuous` (the command's two numbers).
    #[new]
    #[pyo3(signature = (policy, model=None, reward_model=None, gamma=None, safety_space=0.0,
                        lookahead_order=None, action="discrete", env=None, config=None,
                        overrides=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        policy: &str,
        model: Option<PathBuf>,
        reward_model: Option<PathBuf>,
        gamma: Option<f64>,
        safety_space: f64,
        lookahead_order: Option<&str>,
        action: &str,
        env: Option<PyRef<'_, crate::crowd::CrowdNavCore>>,
        config: Option<PathBuf>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let config = match env {
            Some(env) if config.is_none() && overrides.is_none() => env.env().config().clone(),
            Some(_) => {
                return Err(value_error(
                    "env: gives the configuration; config and configuration keywords are for a \
                     policy without an env",
                ));
            }
            None => crate::kwargs::env_config(config, overrides)?,
        };
        let action = crate::kwargs::named::<ActionKind>("action", action)?;
        let spec = policy_spec(
            policy,
            model,
            reward_model,
            gamma,
            safety_space,
            lookahead_order,
        )?;
        let policies = policies_for(&spec, &config)?;
        let actor = ObservedActor::new(policies.make(), &config, 0).map_err(value_error)?;
        Ok(Self {
            actor,
            gamma: policies.gamma(),
            action,
            discrete: CrowdActions::new(ActionKind::Discrete, &config)
                .discrete_set()
                .to_vec(),
            model: spec.model,
        })
    }

    /// The policy's name (`orca`, `sarl`, ...).
    #[getter]
    fn name(&self) -> String {
        self.actor.name().to_string()
    }

    /// The discount of its look-ahead.
    #[getter]
    fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The model file, if any.
    #[getter]
    fn model(&self) -> Option<PathBuf> {
        self.model.clone()
    }

    /// `discrete` or `continuous`: what `act` returns.
    #[getter]
    fn action(&self) -> &'static str {
        self.action.name()
    }

    /// The action for one observation: `robot` (9), `humans` (rows of 5) and `mask` (one
    /// per row, or `None`): an index, or the command's two numbers.
    #[pyo3(signature = (robot, humans, mask=None))]
    fn act(
        &mut self,
        py: Python<'_>,
        robot: PyReadonlyArray1<'_, f64>,
        humans: PyReadonlyArray2<'_, f64>,
        mask: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<Py<PyAny>> {
        let humans = humans.as_array();
        if humans.ncols() != HUMAN_DIM && humans.nrows() > 0 {
            return Err(value_error(format!(
                "humans: {} columns, expected {HUMAN_DIM} (px, py, vx, vy, radius)",
                humans.ncols()
            )));
        }
        let flat: Vec<f64> = humans.iter().copied().collect();
        let mask_values = mask.as_ref().map(|m| m.as_array().to_vec());
        let command = self.decide(
            robot.as_slice().map_err(value_error)?,
            &flat,
            mask_values.as_deref(),
        )?;
        Ok(match self.action {
            ActionKind::Discrete => self
                .index_of(command)?
                .into_pyobject(py)?
                .into_any()
                .unbind(),
            ActionKind::Continuous => {
                let [a, b] = command.components();
                (a, b).into_pyobject(py)?.into_any().unbind()
            }
        })
    }

    /// The actions for a batch of observations: `robot` (B, 9), `humans` (B, M, 5), `mask`
    /// (B, M) or `None`; decided with the GIL released. Returns int64 indices (B,) or the
    /// commands (B, 2).
    #[pyo3(signature = (robot, humans, mask=None))]
    fn act_batch<'py>(
        &mut self,
        py: Python<'py>,
        robot: PyReadonlyArray2<'py, f64>,
        humans: PyReadonlyArray3<'py, f64>,
        mask: Option<PyReadonlyArray2<'py, f64>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (robot, humans) = (robot.as_array(), humans.as_array());
        let (b, m) = (robot.nrows(), humans.shape()[1]);
        if robot.ncols() != ROBOT_DIM {
            return Err(value_error(format!(
                "robot: {} columns, expected {ROBOT_DIM}",
                robot.ncols()
            )));
        }
        if humans.shape()[0] != b || (m > 0 && humans.shape()[2] != HUMAN_DIM) {
            return Err(value_error(format!(
                "humans: shape {:?}, expected ({b}, max_humans, {HUMAN_DIM})",
                humans.shape()
            )));
        }
        let mask = mask.map(|m| m.as_array().to_owned());
        if let Some(mk) = &mask
            && mk.shape() != [b, m]
        {
            return Err(value_error(format!(
                "mask: shape {:?}, expected ({b}, {m})",
                mk.shape()
            )));
        }
        let robot: Vec<f64> = robot.iter().copied().collect();
        let humans: Vec<f64> = humans.iter().copied().collect();
        let mask: Option<Vec<f64>> = mask.map(|mk| mk.iter().copied().collect());
        let commands = py.detach(|| {
            (0..b)
                .map(|i| {
                    let scene = scene_of_dict(
                        &robot[i * ROBOT_DIM..(i + 1) * ROBOT_DIM],
                        &humans[i * m * HUMAN_DIM..(i + 1) * m * HUMAN_DIM],
                        mask.as_ref().map(|mk| &mk[i * m..(i + 1) * m]),
                    )
                    .map_err(|e| (i, e))?;
                    Ok(self.actor.act(&scene).action)
                })
                .collect::<Result<Vec<Action>, (usize, socnav_env::EnvError)>>()
        });
        let commands = commands.map_err(|(i, e)| value_error(format!("observation {i}: {e}")))?;
        Ok(match self.action {
            ActionKind::Discrete => {
                let idx = commands
                    .iter()
                    .map(|c| self.index_of(*c).map(|i| i as i64))
                    .collect::<PyResult<Vec<i64>>>()?;
                PyArray1::from_vec(py, idx).into_any()
            }
            ActionKind::Continuous => {
                let rows: Vec<Vec<f64>> =
                    commands.iter().map(|c| c.components().to_vec()).collect();
                PyArray2::from_vec2(py, &rows)
                    .map_err(value_error)?
                    .into_any()
            }
        })
    }
}
