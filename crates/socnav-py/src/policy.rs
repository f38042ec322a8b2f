//! `PolicyCore`: a robot policy for Python, built through the same library call as
//! `socnav eval` ([`RobotPolicySpec::policies`], with every check it makes: the model's
//! family, kinematics, training gamma and reward-model pairing), acting in a `CrowdNavCore`
//! on the humans' plan of the coming step, exactly as the evaluation loop does.

use crate::crowd::CrowdNavCore;
use crate::errors::{env_error, value_error};
use crate::kwargs::named;
use pyo3::prelude::*;
use socnav_learn::LookaheadOrder;
use socnav_learn::{RobotPolicyError, RobotPolicyKind, RobotPolicySpec};
use socnav_policy::RobotPolicy;
use socnav_sim::NumpyRandom;
use std::path::PathBuf;

/// A robot policy.
#[pyclass(module = "socnav._socnav", unsendable)]
pub struct PolicyCore {
    policy: Box<dyn RobotPolicy>,
    gamma: f64,
    rng: NumpyRandom,
    spec: RobotPolicySpec,
}

/// The library's policy error as a Python exception naming the keyword.
fn policy_error(e: RobotPolicyError) -> PyErr {
    match e {
        RobotPolicyError::Field { field, message } => value_error(format!("{field}: {message}")),
        other => value_error(other),
    }
}

/// Builds the spec from keywords.
pub fn policy_spec(
    policy: &str,
    model: Option<PathBuf>,
    reward_model: Option<PathBuf>,
    gamma: Option<f64>,
    safety_space: f64,
    lookahead_order: Option<&str>,
) -> PyResult<RobotPolicySpec> {
    Ok(RobotPolicySpec {
        kind: named::<RobotPolicyKind>("policy", policy)?,
        model,
        reward_model,
        gamma,
        safety_space,
        lookahead_order: lookahead_order
            .map(|o| named::<LookaheadOrder>("lookahead_order", o))
            .transpose()?,
    })
}

/// The spec's policies for `env`'s configuration.
pub fn policies_for(
    spec: &RobotPolicySpec,
    config: &socnav_sim::EnvConfig,
) -> PyResult<socnav_eval::Policies<'static>> {
    spec.policies(config).map_err(policy_error)
}

/// The network family (`cadrl`, `lstm_rl`, `sarl`, `lm_sarl`) of a model file, read with
/// the library's model-file reader.
#[pyfunction]
pub fn model_family(path: PathBuf) -> PyResult<&'static str> {
    socnav_learn::load_saved_model(&path, None)
        .map(|saved| saved.net.kind().name())
        .map_err(|e| value_error(format!("model: {}: {e}", path.display())))
}

/// A crowd model file's network family and kinematics (`holonomic`, `unicycle`), read with
/// the library's model-file reader.
#[pyfunction]
pub fn model_info(path: PathBuf) -> PyResult<(&'static str, &'static str)> {
    socnav_learn::load_saved_model(&path, None)
        .map(|saved| {
            (
                saved.net.kind().name(),
                saved.net.encoding().kinematics.name(),
            )
        })
        .map_err(|e| value_error(format!("model: {}: {e}", path.display())))
}

#[pymethods]
impl PolicyCore {
    /// `policy` for worlds of `env`'s configuration (a learned one's model is checked
    /// against it).
    #[new]
    #[pyo3(signature = (env, policy, model=None, reward_model=None, gamma=None,
                        safety_space=0.0, lookahead_order=None))]
    fn new(
        env: &CrowdNavCore,
        policy: &str,
        model: Option<PathBuf>,
        reward_model: Option<PathBuf>,
        gamma: Option<f64>,
        safety_space: f64,
        lookahead_order: Option<&str>,
    ) -> PyResult<Self> {
        let spec = policy_spec(
            policy,
            model,
            reward_model,
            gamma,
            safety_space,
            lookahead_order,
        )?;
        let policies = policies_for(&spec, env.env().config())?;
        Ok(Self {
            policy: policies.make(),
            gamma: policies.gamma(),
            rng: NumpyRandom::new(0),
            spec,
        })
    }

    /// The policy's name (`orca`, `sarl`, ...).
    #[getter]
    fn name(&self) -> String {
        self.policy.name().to_string()
    }

    /// The discount of its look-ahead and of the discounted-reward metric.
    #[getter]
    fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Whether it is trained against the whole crowd (CrowdNav's `multiagent`).
    #[getter]
    fn multiagent(&self) -> bool {
        self.policy.multiagent()
    }

    /// The model file, if any.
    #[getter]
    fn model(&self) -> Option<PathBuf> {
        self.spec.model.clone()
    }

    /// The action for `env`'s coming step: an index when the env's action space is
    /// discrete and the command is one of its actions, else the command's two numbers
    /// (`(vx, vy)` or `(v, rotation)`), which `env.step` accepts as well.
    fn act(&mut self, env: &mut CrowdNavCore, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let decision = env
            .env_mut()
            .decide(self.policy.as_mut(), &mut self.rng)
            .map_err(env_error)?;
        let command = decision.action;
        Ok(match env.env().env_action_of(command) {
            Some(socnav_env::EnvAction::Discrete(i)) => i.into_pyobject(py)?.into_any().unbind(),
            _ => {
                let [a, b] = command.components();
                (a, b).into_pyobject(py)?.into_any().unbind()
            }
        })
    }
}
