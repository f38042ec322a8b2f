//! `CrowdNavVecCore`: N CrowdNav worlds ([`socnav_env::VecEnv`]) stepped in Rust on a
//! persistent thread pool with the GIL released, writing into NumPy arrays the Python side
//! allocated once (no Python object per world per step). World `i` of a reset with seed `s`
//! gets `socnav_env::world_seed(s, i)`, so results do not depend on the thread count.

use crate::crowd::crowd_options;
use crate::errors::{env_error, value_error};
use crate::kwargs::env_config;
use crate::spaces::space_spec;
use crate::step_values::{ObservationValue, shaped_array_with};
use numpy::{PyArray1, PyReadonlyArrayDyn, PyReadwriteArrayDyn};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use socnav_env::{
    ActionBatch, ActionKind, AutoresetMode, CrowdNavEnv, Env, Event, VecBuffers, VecEnv,
    VecEnvOptions, VecSlices,
};
use std::path::PathBuf;

/// The events in the order of the integer codes the vector env reports.
pub const EVENTS: [Event; 5] = [
    Event::Nothing,
    Event::ReachGoal,
    Event::Collision,
    Event::Timeout,
    Event::Danger,
];

fn event_code(e: Event) -> i8 {
    EVENTS.iter().position(|x| *x == e).map_or(-1, |i| i as i8)
}

/// N CrowdNav worlds.
#[pyclass(module = "socnav._socnav")]
pub struct CrowdNavVecCore {
    env: VecEnv<CrowdNavEnv>,
    action: ActionKind,
    /// The outputs of [`CrowdNavVecCore::step_copy`] (the Python buffers are not used there).
    own: VecBuffers,
    /// A batch of observations as the batched space's value.
    value: ObservationValue,
}

/// The caller's output arrays, borrowed mutably for one call.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct Outputs<'py> {
    observations: PyReadwriteArrayDyn<'py, f32>,
    rewards: PyReadwriteArrayDyn<'py, f64>,
    reward_vectors: PyReadwriteArrayDyn<'py, f64>,
    terminated: PyReadwriteArrayDyn<'py, bool>,
    truncated: PyReadwriteArrayDyn<'py, bool>,
    final_observations: PyReadwriteArrayDyn<'py, f32>,
    has_final: PyReadwriteArrayDyn<'py, bool>,
}

fn slice_of<'a, T: numpy::Element>(
    name: &str,
    a: &'a mut PyReadwriteArrayDyn<'_, T>,
) -> PyResult<&'a mut [T]> {
    a.as_slice_mut()
        .map_err(|_| value_error(format!("{name}: the array must be C-contiguous")))
}

/// Runs `f` on the borrowed output slices with the GIL released.
fn with_slices(
    py: Python<'_>,
    out: &mut Outputs<'_>,
    f: impl FnOnce(VecSlices<'_>) -> Result<(), socnav_env::EnvError> + Send,
) -> PyResult<()> {
    let slices = VecSlices {
        observations: slice_of("observations", &mut out.observations)?,
        rewards: slice_of("rewards", &mut out.rewards)?,
        reward_vectors: slice_of("reward_vectors", &mut out.reward_vectors)?,
        terminated: slice_of("terminated", &mut out.terminated)?,
        truncated: slice_of("truncated", &mut out.truncated)?,
        final_observations: slice_of("final_observations", &mut out.final_observations)?,
        has_final: slice_of("has_final", &mut out.has_final)?,
    };
    py.detach(move || f(slices)).map_err(env_error)
}

/// Each world's event code (index into [`EVENTS`], -1 for a world without an info: just
/// reset, or not ended for final infos) and `dmin` (NaN there).
fn codes_and_dmin<'a>(
    infos: impl ExactSizeIterator<Item = Option<&'a socnav_env::CrowdInfo>>,
) -> (Vec<i8>, Vec<f64>) {
    infos
        .map(|info| {
            (
                info.map_or(-1, |i| event_code(i.event)),
                info.map_or(f64::NAN, |i| i.dmin),
            )
        })
        .unzip()
}

/// Runs `f` on `actions` read as the batch of `kind` (int64 `(n,)` or float32 `(n, 2)`,
/// C-contiguous), borrowed for the call.
fn with_actions<R>(
    kind: ActionKind,
    actions: &Bound<'_, PyAny>,
    f: impl FnOnce(ActionBatch<'_>) -> PyResult<R>,
) -> PyResult<R> {
    match kind {
        ActionKind::Discrete => {
            let a: PyReadonlyArrayDyn<'_, i64> = actions.extract().map_err(|_| {
                value_error("actions: an int64 array of one index per world is expected")
            })?;
            let a = a
                .as_slice()
                .map_err(|_| value_error("actions: the array must be C-contiguous"))?;
            f(ActionBatch::Discrete(a))
        }
        ActionKind::Continuous => {
            let a: PyReadonlyArrayDyn<'_, f32> = actions
                .extract()
                .map_err(|_| value_error("actions: a float32 array of shape (n, 2) is expected"))?;
            let a = a
                .as_slice()
                .map_err(|_| value_error("actions: the array must be C-contiguous"))?;
            f(ActionBatch::Continuous(a))
        }
    }
}

#[pymethods]
impl CrowdNavVecCore {
    #[new]
    #[pyo3(signature = (num_envs, config=None, overrides=None, observation="dict",
                        action="discrete", max_humans=None, phase="train", multiagent=true,
                        threads=0, autoreset="next_step"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        num_envs: usize,
        config: Option<PathBuf>,
        overrides: Option<&Bound<'_, PyDict>>,
        observation: &str,
        action: &str,
        max_humans: Option<usize>,
        phase: &str,
        multiagent: bool,
        threads: usize,
        autoreset: &str,
    ) -> PyResult<Self> {
        let config = env_config(config, overrides)?;
        let options = crowd_options(observation, action, max_humans, phase, multiagent)?;
        let action = options.action;
        let autoreset = match autoreset {
            "next_step" => AutoresetMode::NextStep,
            "same_step" => AutoresetMode::SameStep,
            other => {
                return Err(value_error(format!(
                    "autoreset_mode: unknown mode `{other}` (allowed: next_step, same_step)"
                )));
            }
        };
        let env = CrowdNavEnv::new(config, options).map_err(env_error)?;
        let env =
            VecEnv::new(env, num_envs, VecEnvOptions { threads, autoreset }).map_err(env_error)?;
        let value = ObservationValue::new(py, env.env(0).observation_space());
        let own = VecBuffers::for_env(&env);
        Ok(Self {
            env,
            action,
            own,
            value,
        })
    }

    /// Worlds.
    #[getter]
    fn num_envs(&self) -> usize {
        self.env.len()
    }

    /// Threads stepping them (the calling one included).
    #[getter]
    fn threads(&self) -> usize {
        self.env.threads()
    }

    /// Values per observation.
    #[getter]
    fn obs_len(&self) -> usize {
        self.env.obs_len()
    }

    /// The single world's observation space spec.
    fn observation_space<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        space_spec(py, self.env.env(0).observation_space())
    }

    /// The single world's action space spec.
    fn action_space<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        space_spec(py, self.env.env(0).action_space())
    }

    /// Resets every world into the output arrays.
    #[pyo3(signature = (outputs, seed=None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        mut outputs: Outputs<'_>,
        seed: Option<u64>,
    ) -> PyResult<()> {
        let env = &mut self.env;
        with_slices(py, &mut outputs, move |s| env.reset_into(seed, s))
    }

    /// Steps every world with `actions` (int64 `(n,)` or float32 `(n, 2)`) into the
    /// output arrays.
    fn step(
        &mut self,
        py: Python<'_>,
        actions: &Bound<'_, PyAny>,
        mut outputs: Outputs<'_>,
    ) -> PyResult<()> {
        let env = &mut self.env;
        with_actions(self.action, actions, |a| {
            with_slices(py, &mut outputs, move |s| env.step_into(a, s))
        })
    }

    /// Steps every world with `actions` and returns Gymnasium's
    /// `(observations, rewards, terminated, truncated, infos)` in new arrays (the step of
    /// the default `copy=True` with next-step autoreset, built in one call: at 16 worlds
    /// of 5 humans the Python calls, buffer borrows and dict building of the general path
    /// cost half as much as the worlds).
    #[allow(clippy::type_complexity)]
    fn step_copy<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyDict>,
    )> {
        let (env, own) = (&mut self.env, &mut self.own);
        with_actions(self.action, actions, |a| {
            py.detach(|| env.step(a, own)).map_err(env_error)
        })?;
        let n = self.env.len();
        let (codes, dmin) = codes_and_dmin(self.env.infos());
        let stepped = PyArray1::from_iter(py, codes.iter().map(|c| *c >= 0));
        let infos = PyDict::new(py);
        infos.set_item(intern!(py, "event"), PyArray1::from_slice(py, &codes))?;
        infos.set_item(intern!(py, "_event"), &stepped)?;
        infos.set_item(intern!(py, "dmin"), PyArray1::from_slice(py, &dmin))?;
        infos.set_item(intern!(py, "_dmin"), &stepped)?;
        let values = &self.own.reward_vectors;
        let rv = shaped_array_with(py, &[n, values.len() / n.max(1)], |out: &mut [f64]| {
            out.copy_from_slice(values)
        });
        infos.set_item(intern!(py, "reward_vector"), rv)?;
        infos.set_item(intern!(py, "_reward_vector"), &stepped)?;
        Ok((
            self.value.build_batch(py, &self.own.observations, n)?,
            PyArray1::from_slice(py, &self.own.rewards),
            PyArray1::from_slice(py, &self.own.terminated),
            PyArray1::from_slice(py, &self.own.truncated),
            infos,
        ))
    }

    /// The last step's per-world event codes (index into `EVENT_NAMES`, -1 for a world
    /// that was just reset) and `dmin`, and for same-step autoreset the final step's
    /// event codes and `dmin` of the worlds that ended (-1 / NaN elsewhere).
    #[allow(clippy::type_complexity)]
    fn infos<'py>(
        &self,
        py: Python<'py>,
    ) -> (
        Bound<'py, PyArray1<i8>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<i8>>,
        Bound<'py, PyArray1<f64>>,
    ) {
        let arrays = |(codes, dmin): (Vec<i8>, Vec<f64>)| {
            (PyArray1::from_vec(py, codes), PyArray1::from_vec(py, dmin))
        };
        let (c, d) = arrays(codes_and_dmin(self.env.infos()));
        let (fc, fd) = arrays(codes_and_dmin(self.env.final_infos()));
        (c, d, fc, fd)
    }

    /// Each world's current case: (phase names, case indices).
    fn cases(&self) -> (Vec<&'static str>, Vec<u64>) {
        self.env
            .reset_infos()
            .map(|r| r.map_or(("", u64::MAX), |c| (c.phase.name(), c.case)))
            .unzip()
    }
}

/// The event names of the vector env's codes.
#[pyfunction]
pub fn event_names() -> Vec<&'static str> {
    EVENTS.iter().map(|e| e.name()).collect()
}

/// The seed world `i` of a vector env reset with `seed` gets.
#[pyfunction]
pub fn world_seed(seed: u64, i: usize) -> u64 {
    socnav_env::world_seed(seed, i)
}
