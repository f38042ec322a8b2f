//! `GoalPolicyCore`: a trained goal-seeking controller (the supervised regressor or its
//! ensemble, or the DQN) acting on observations alone, as it would on a robot: built by
//! `socnav_goal_learn::sensing_controller` (the bridge's loader, with its checks), fed
//! either the `socnav/GoalSeeking-v0` feature vector (decoded with
//! [`Observation::from_features`]) or the raw readings, one observation per sensor layout
//! the model senses through. A controller may remember the previous frame, so each lane
//! of `act_batch` keeps its own; `reset` forgets them (a new episode).

use crate::errors::value_error;
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use socnav_goal::{DriveLimits, Observation, SensingController, SensorLayout};
use socnav_goal_learn::{PolicyKind, sensing_controller};
use std::path::{Path, PathBuf};

/// A goal-seeking controller acting on observations.
#[pyclass(module = "socnav._socnav", unsendable)]
pub struct GoalPolicyCore {
    path: PathBuf,
    kind: PolicyKind,
    limits: DriveLimits,
    lanes: Vec<Box<dyn SensingController>>,
}

/// The controller in `path`: a DQN file, else a supervised (ensemble) file; the error
/// says why it is neither.
fn load(path: &Path) -> PyResult<(PolicyKind, Box<dyn SensingController>)> {
    let dqn = match sensing_controller(PolicyKind::Dqn, path) {
        Ok(c) => return Ok((PolicyKind::Dqn, c)),
        Err(e) => e,
    };
    match sensing_controller(PolicyKind::Sl, path) {
        Ok(c) => Ok((PolicyKind::Sl, c)),
        Err(sl) => Err(value_error(format!(
            "model: {} is not a goal-seeking controller: as a DQN: {dqn}; as a supervised \
             model: {sl}",
            path.display()
        ))),
    }
}

/// The preset name of `layout`, if it is one.
fn preset_name(layout: &SensorLayout) -> Option<&'static str> {
    SensorLayout::PRESET_NAMES
        .into_iter()
        .find(|n| SensorLayout::preset(n).as_ref() == Some(layout))
}

impl GoalPolicyCore {
    fn lane(&mut self, i: usize) -> PyResult<&mut Box<dyn SensingController>> {
        while self.lanes.len() <= i {
            let (_, mut c) = load(&self.path)?;
            c.start();
            self.lanes.push(c);
        }
        Ok(&mut self.lanes[i])
    }

    /// The observation a feature vector encodes, for a model sensing through one layout.
    fn decode(&self, features: &[f64]) -> PyResult<Observation> {
        let layouts = self.lanes[0].layouts();
        let [layout] = layouts else {
            return Err(value_error(format!(
                "observation: {} senses through {} sensor layouts, and one feature vector \
                 holds one: give the readings of each with act_observations",
                self.path.display(),
                layouts.len()
            )));
        };
        let width = Observation::feature_width(layout.angles.len());
        if features.len() != width {
            return Err(value_error(format!(
                "observation: {} features, expected {width} (4 + 2 x {} sensors of the \
                 model's layout{}): make the env with the model's layout",
                features.len(),
                layout.angles.len(),
                preset_name(layout)
                    .map(|n| format!(", layout=\"{n}\""))
                    .unwrap_or_default()
            )));
        }
        Observation::from_features(features, layout.range).ok_or_else(|| {
            value_error(
                "observation: not a goal-seeking feature vector (non-finite values, a \
                 squashed goal distance outside [0, 1) or a reading outside [0, 1] of the range)",
            )
        })
    }
}

#[pymethods]
impl GoalPolicyCore {
    /// The controller in `model`; commands are clamped to `limits` (`v_min, v_max,
    /// omega_max`; default the maps' robot: 0..1 m/s, 2 rad/s).
    #[new]
    #[pyo3(signature = (model, limits=None))]
    fn new(model: PathBuf, limits: Option<(f64, f64, f64)>) -> PyResult<Self> {
        let limits = match limits {
            None => DriveLimits::default(),
            Some((v_min, v_max, omega_max)) => {
                let ok = [v_min, v_max, omega_max].iter().all(|v| v.is_finite())
                    && v_min <= v_max
                    && omega_max > 0.0;
                if !ok {
                    return Err(value_error(format!(
                        "limits: ({v_min}, {v_max}, {omega_max}): allowed finite v_min <= v_max \
                         and omega_max > 0"
                    )));
                }
                DriveLimits {
                    v_min,
                    v_max,
                    omega_max,
                }
            }
        };
        let (kind, mut first) = load(&model)?;
        first.start();
        Ok(Self {
            path: model,
            kind,
            limits,
            lanes: vec![first],
        })
    }

    /// `sl` or `dqn`.
    #[getter]
    fn name(&self) -> &'static str {
        self.kind.name()
    }

    /// The model file.
    #[getter]
    fn model(&self) -> PathBuf {
        self.path.clone()
    }

    /// The sensor layouts it senses through, as JSON (angles, range, sweep, ...), in the
    /// order `act_observations` takes them.
    fn layouts_json(&self) -> PyResult<String> {
        serde_json::to_string(self.lanes[0].layouts()).map_err(value_error)
    }

    /// Each layout's preset name (`front3`, `fan6`, ...), or `None` for a custom one.
    fn layout_names(&self) -> Vec<Option<&'static str>> {
        self.lanes[0].layouts().iter().map(preset_name).collect()
    }

    /// Forgets the previous frames of every lane (call at a new episode).
    fn reset(&mut self) {
        for lane in &mut self.lanes {
            lane.start();
        }
    }

    /// The command `(v, omega)` for one GoalSeeking-v0 feature vector.
    fn act(&mut self, features: Vec<f64>) -> PyResult<(f64, f64)> {
        let obs = self.decode(&features)?;
        let limits = self.limits;
        let c = self.lane(0)?.act_observed(&[obs], limits);
        Ok((c.v, c.omega))
    }

    /// The command for raw observations, one per layout: `(goal_distance m,
    /// heading_error rad, readings m)`.
    fn act_observations(
        &mut self,
        observations: Vec<(f64, f64, Vec<f64>)>,
    ) -> PyResult<(f64, f64)> {
        let layouts = self.lanes[0].layouts().to_vec();
        if observations.len() != layouts.len() {
            return Err(value_error(format!(
                "observations: {} given, the model senses through {} layouts",
                observations.len(),
                layouts.len()
            )));
        }
        let mut obs = Vec::with_capacity(observations.len());
        for (i, ((d, h, readings), layout)) in observations.into_iter().zip(&layouts).enumerate() {
            if readings.len() != layout.angles.len() {
                return Err(value_error(format!(
                    "observations[{i}].readings: {} values, the layout has {} sensors",
                    readings.len(),
                    layout.angles.len()
                )));
            }
            let finite = d.is_finite() && d >= 0.0 && h.is_finite();
            if !finite || readings.iter().any(|r| !(r.is_finite() && *r >= 0.0)) {
                return Err(value_error(format!(
                    "observations[{i}]: goal distance and readings must be finite and >= 0 \
                     metres, the heading error finite"
                )));
            }
            obs.push(Observation {
                goal_distance: d,
                heading_error: h,
                readings: readings.iter().map(|r| r.min(layout.range)).collect(),
            });
        }
        let limits = self.limits;
        let c = self.lane(0)?.act_observed(&obs, limits);
        Ok((c.v, c.omega))
    }

    /// The commands (B, 2) for a batch of feature vectors (B, F): row i is lane i, with
    /// its own previous frame.
    fn act_batch<'py>(
        &mut self,
        py: Python<'py>,
        features: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let features = features.as_array();
        let mut rows = Vec::with_capacity(features.nrows());
        for (i, row) in features.rows().into_iter().enumerate() {
            let row: Vec<f64> = row.to_vec();
            let obs = self
                .decode(&row)
                .map_err(|e| value_error(format!("observation {i}: {e}")))?;
            let limits = self.limits;
            let c = self.lane(i)?.act_observed(&[obs], limits);
            rows.push(vec![c.v, c.omega]);
        }
        PyArray2::from_vec2(py, &rows).map_err(value_error)
    }
}
