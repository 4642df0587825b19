//! What a vector environment's `step` (or `recv`) hands to Python: the batch's observations,
//! rewards, terminated and truncated flags and per-environment infos.

use crate::info_dict::info_dict;
use crate::obs_arrays::ObsArrays;
use crate::sim_env::StepOutcome;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// Observations, rewards, terminated, truncated, infos.
pub type StepReturn<'py> = (
    Bound<'py, PyDict>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyList>,
);

/// The step return of a batch: `arrays` with a batch axis when `batched`; the reward is 1 on a
/// successful STOP, else 0; the infos hold the privileged values when `privileged`.
pub fn step_return<'py>(
    py: Python<'py>,
    arrays: ObsArrays,
    outcomes: &[StepOutcome],
    batched: bool,
    privileged: bool,
) -> PyResult<StepReturn<'py>> {
    let obs = arrays.into_dict(py, batched)?;
    let reward: Vec<f32> = outcomes
        .iter()
        .map(|o| f32::from(u8::from(o.metrics.is_some_and(|m| m.success))))
        .collect();
    let terminated: Vec<bool> = outcomes.iter().map(|o| o.terminated).collect();
    let truncated: Vec<bool> = outcomes.iter().map(|o| o.truncated).collect();
    let infos = PyList::empty(py);
    for o in outcomes {
        infos.append(info_dict(py, o, privileged)?)?;
    }
    Ok((
        obs,
        PyArray1::from_vec(py, reward),
        PyArray1::from_vec(py, terminated),
        PyArray1::from_vec(py, truncated),
        infos,
    ))
}
