//! How a step's results become Python objects: the observation (a dict of NumPy arrays
//! or one array, in the space's shape), the step's info dict with the named reward
//! vector, and the reset's info dict.
//!
//! These objects are most of a Python step's cost at 5 humans (three arrays and three
//! dicts against about a microsecond of simulation), so they are built the cheap way:
//! every key is an interned string made once ([`DictKeys`]), and each array is created
//! uninitialised in its final shape and filled once. The results are plain `dict`s and
//! `ndarray`s, new on every call (a learner may keep them).
//!
//! Measured and rejected (cachegrind, instructions per step at 5 humans): copying a
//! template dict with the keys in place and setting the values costs 3 % more than
//! inserting into a new dict, in CPython 3.11 (the copy's key-table clone is not repaid:
//! replacing a value is as dear as inserting one).

use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyString};
use socnav_env::{CrowdInfo, OBJECTIVE_NAMES, RewardComponents};
use socnav_sim::{CaseId, RewardVector};

/// The keys of a dict with fixed keys in a fixed order, as interned strings.
pub struct DictKeys {
    keys: Vec<Py<PyString>>,
}

impl DictKeys {
    /// The keys `names`, in that order.
    pub fn new(py: Python<'_>, names: &[&str]) -> Self {
        let keys = names
            .iter()
            .map(|name| PyString::intern(py, name).unbind())
            .collect();
        Self { keys }
    }

    /// A new dict with `values[k]` under key `k` (one value per key).
    pub fn fill<'py>(
        &self,
        py: Python<'py>,
        values: &[Bound<'py, PyAny>],
    ) -> PyResult<Bound<'py, PyDict>> {
        debug_assert_eq!(values.len(), self.keys.len(), "one value per key");
        self.fill_with(py, |k| Ok(values[k].clone()))
    }

    /// A new dict with `value(k)` under key `k`.
    pub fn fill_with<'py>(
        &self,
        py: Python<'py>,
        mut value: impl FnMut(usize) -> PyResult<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, key) in self.keys.iter().enumerate() {
            d.set_item(key.bind(py), value(k)?)?;
        }
        Ok(d)
    }
}

/// The info dict of a CrowdNav step: `event`, `dmin`, `reward_vector` (a dict by
/// objective name), `outcome` and `crowdnav_reward`.
pub struct StepInfoValue {
    info: DictKeys,
    reward_vector: DictKeys,
}

impl StepInfoValue {
    /// The builder, its keys interned once.
    pub fn new(py: Python<'_>) -> Self {
        Self {
            info: DictKeys::new(
                py,
                &[
                    "event",
                    "dmin",
                    "reward_vector",
                    "outcome",
                    "crowdnav_reward",
                ],
            ),
            reward_vector: DictKeys::new(py, &OBJECTIVE_NAMES),
        }
    }

    /// The info dict of a step with `info`, `reward_vector` and CrowdNav's scalar reward.
    pub fn build<'py>(
        &self,
        py: Python<'py>,
        info: &CrowdInfo,
        reward_vector: &RewardVector,
        crowdnav_reward: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut components = [0.0; OBJECTIVE_NAMES.len()];
        reward_vector.write(&mut components);
        let float = |v: f64| PyFloat::new(py, v).into_any();
        let rewards = self.reward_vector.fill(py, &components.map(float))?;
        self.info.fill(
            py,
            &[
                event_str(py, info.event.name()).into_any(),
                float(info.dmin),
                rewards.into_any(),
                event_str(py, info.outcome.name()).into_any(),
                float(crowdnav_reward),
            ],
        )
    }
}

/// An event's (or outcome's) name as an interned Python string (the five names of
/// [`socnav_env::Event::name`] and [`socnav_sim::Outcome::name`]).
fn event_str<'py>(py: Python<'py>, name: &str) -> Bound<'py, PyString> {
    match name {
        "reach_goal" => intern!(py, "reach_goal").clone(),
        "collision" => intern!(py, "collision").clone(),
        "timeout" => intern!(py, "timeout").clone(),
        "danger" => intern!(py, "danger").clone(),
        "nothing" => intern!(py, "nothing").clone(),
        other => PyString::new(py, other),
    }
}

/// The info dict of a reset.
pub fn reset_info<'py>(py: Python<'py>, case: &CaseId) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("phase", case.phase.name())?;
    d.set_item("case", case.case)?;
    d.set_item("case_seed", case.seed)?;
    d.set_item("scenario", case.scenario.name())?;
    Ok(d)
}

/// How a flat observation becomes the space's value: for a `Dict` space a dict of one
/// array per field (shaped as the field's box), else the flat array shaped as the box.
/// Built here rather than cut in Python (a dict of three reshaped NumPy views costs more
/// than the simulation step at 5 humans).
pub struct ObservationValue {
    /// `(start, length, shape)` per field in the flat observation; one field for a box.
    fields: Vec<(usize, usize, Vec<usize>)>,
    /// The dict's keys (the space's field names); `None` for a box.
    dict: Option<DictKeys>,
}

impl ObservationValue {
    /// The builder of `space`'s values.
    pub fn new(py: Python<'_>, space: &socnav_env::Space) -> Self {
        match space {
            socnav_env::Space::Dict(fields) => {
                let names: Vec<&str> = fields.iter().map(|(name, _)| name.as_str()).collect();
                let mut start = 0;
                let mut field = |len: usize, shape: &[usize]| {
                    start += len;
                    (start - len, len, shape.to_vec())
                };
                Self {
                    fields: fields
                        .iter()
                        .map(|(_, b)| field(b.len(), &b.shape))
                        .collect(),
                    dict: Some(DictKeys::new(py, &names)),
                }
            }
            socnav_env::Space::Box(b) => Self {
                fields: vec![(0, b.len(), b.shape.clone())],
                dict: None,
            },
            other => Self {
                fields: vec![(0, other.flat_len(), vec![other.flat_len()])],
                dict: None,
            },
        }
    }

    /// The value of the observation `flat`.
    pub fn build<'py>(&self, py: Python<'py>, flat: &[f32]) -> PyResult<Bound<'py, PyAny>> {
        let Some(dict) = &self.dict else {
            return Ok(shaped_array(py, flat, &self.fields[0].2));
        };
        let d = dict.fill_with(py, |k| {
            let (start, len, shape) = &self.fields[k];
            Ok(shaped_array(py, &flat[*start..start + len], shape))
        })?;
        Ok(d.into_any())
    }

    /// The value of `n` observations, `flat` holding them row after row: each field as
    /// an array with a leading dimension `n` (what Gymnasium's batched space holds).
    pub fn build_batch<'py>(
        &self,
        py: Python<'py>,
        flat: &[f32],
        n: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        let width = flat.len() / n.max(1);
        let batched = |shape: &[usize]| -> Vec<usize> {
            std::iter::once(n).chain(shape.iter().copied()).collect()
        };
        let Some(dict) = &self.dict else {
            return Ok(shaped_array(py, flat, &batched(&self.fields[0].2)));
        };
        let d = dict.fill_with(py, |k| {
            let (start, len, shape) = &self.fields[k];
            // Each world's slice of the field, copied straight into the new array.
            Ok(shaped_array_with(py, &batched(shape), |out| {
                let rows = flat.chunks_exact(width);
                for (dst, row) in out.chunks_exact_mut(*len).zip(rows) {
                    dst.copy_from_slice(&row[*start..start + len]);
                }
            }))
        })?;
        Ok(d.into_any())
    }
}

/// `values` as a new float32 array of `shape` (whose elements number `values.len()`).
fn shaped_array<'py>(py: Python<'py>, values: &[f32], shape: &[usize]) -> Bound<'py, PyAny> {
    shaped_array_with(py, shape, |out| out.copy_from_slice(values))
}

/// A new array of `shape` whose elements `write` sets (every one of them), with
/// fixed-rank arrays for one and two dimensions (no dimension vector).
pub fn shaped_array_with<'py, T: numpy::Element>(
    py: Python<'py>,
    shape: &[usize],
    write: impl FnOnce(&mut [T]),
) -> Bound<'py, PyAny> {
    // SAFETY: each array is created uninitialised, C-ordered and contiguous, and `write`
    // sets every element before it is handed to Python.
    unsafe {
        match *shape {
            [n] => fill(PyArray1::<T>::new(py, [n], false), write).into_any(),
            [r, c] => fill(PyArray2::<T>::new(py, [r, c], false), write).into_any(),
            _ => fill(PyArrayDyn::<T>::new(py, shape, false), write).into_any(),
        }
    }
}

/// `a` with its elements set by `write`.
fn fill<'py, T: numpy::Element, D: numpy::ndarray::Dimension>(
    a: Bound<'py, numpy::PyArray<T, D>>,
    write: impl FnOnce(&mut [T]),
) -> Bound<'py, numpy::PyArray<T, D>> {
    // SAFETY: `a` is a new array no other reference has seen.
    write(unsafe { a.as_slice_mut() }.expect("a new C-ordered array is contiguous"));
    a
}
