//! An observation dict (the keys `ObjectNavEnv` returns) back into the Rust observation and
//! detections, for the built-in agents acting from Python: each goal role's mask becomes one
//! detection of that role's category (the target's with `object_confidence`, the receptacles'
//! with confidence 1).

use crate::error::{AprrPyError, AprrPyResult};
use crate::obs_arrays::{GOAL_KEYS, MASK_KEYS};
use aprr_perception::{Category, Detection, Detections};
use aprr_types::{DepthImage, Goal, ObjectCategory, Observation, ReceptacleCategory, RgbImage};
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The array under `key`, as a flat vector with its shape.
fn array<'py, T: numpy::Element + Copy>(
    obs: &Bound<'py, PyDict>,
    key: &str,
) -> AprrPyResult<(Vec<T>, Vec<usize>)> {
    let value = obs
        .get_item(key)
        .map_err(|e| AprrPyError::Invalid(e.to_string()))?
        .ok_or_else(|| AprrPyError::Invalid(format!("observations: no {key:?} key")))?;
    let a: PyReadonlyArrayDyn<'py, T> = value.extract().map_err(|_| {
        AprrPyError::Invalid(format!(
            "observations[{key:?}]: expected a numpy array of {}",
            std::any::type_name::<T>()
        ))
    })?;
    let shape = a.shape().to_vec();
    Ok((a.as_array().iter().copied().collect(), shape))
}

/// The goal of an observation dict.
pub fn goal_of_dict(obs: &Bound<'_, PyDict>) -> AprrPyResult<Goal> {
    let id = |k: usize| -> AprrPyResult<usize> {
        let (v, _) = array::<i64>(obs, GOAL_KEYS[k])?;
        v.first()
            .and_then(|&i| usize::try_from(i).ok())
            .ok_or_else(|| AprrPyError::Invalid(format!("observations[{:?}]: empty", GOAL_KEYS[k])))
    };
    let bad = |k: usize| {
        AprrPyError::Invalid(format!(
            "observations[{:?}]: no such category",
            GOAL_KEYS[k]
        ))
    };
    Ok(Goal {
        object: ObjectCategory::new(id(0)?).ok_or_else(|| bad(0))?,
        start_receptacle: ReceptacleCategory::new(id(1)?).ok_or_else(|| bad(1))?,
        goal_receptacle: ReceptacleCategory::new(id(2)?).ok_or_else(|| bad(2))?,
    })
}

/// The observation (at episode step `step`) and detections of an observation dict.
pub fn percept_of_dict(
    obs: &Bound<'_, PyDict>,
    step: u32,
) -> AprrPyResult<(Observation, Detections)> {
    let (rgb, shape) = array::<u8>(obs, "rgb")?;
    let [h, w, 3] = shape[..] else {
        return Err(AprrPyError::Invalid(format!(
            "observations[\"rgb\"]: shape {shape:?}, expected [H, W, 3]"
        )));
    };
    let (depth, dshape) = array::<f32>(obs, "depth")?;
    if depth.len() != h * w {
        return Err(AprrPyError::Invalid(format!(
            "observations[\"depth\"]: shape {dshape:?}, expected [{h}, {w}, 1]"
        )));
    }
    let (gps, _) = array::<f32>(obs, "gps")?;
    let (compass, _) = array::<f32>(obs, "compass")?;
    let goal = goal_of_dict(obs)?;
    let (&[x, y], &[yaw]) = (&gps[..], &compass[..]) else {
        return Err(AprrPyError::Invalid(
            "observations: \"gps\" needs 2 values and \"compass\" 1".into(),
        ));
    };
    let observation = Observation {
        rgb: RgbImage {
            height: h,
            width: w,
            data: rgb,
        },
        depth: DepthImage {
            height: h,
            width: w,
            data: depth,
        },
        gps: [x, y],
        compass: yaw,
        goal,
        step,
    };
    let mut detections = Detections {
        height: h,
        width: w,
        items: Vec::new(),
    };
    if obs.contains(MASK_KEYS[0]).unwrap_or(false) {
        let confidence = array::<f32>(obs, "object_confidence")?
            .0
            .first()
            .copied()
            .unwrap_or(1.0);
        let categories = [
            Category::Object(goal.object),
            Category::Receptacle(goal.start_receptacle),
            Category::Receptacle(goal.goal_receptacle),
        ];
        for (k, (key, category)) in MASK_KEYS.iter().zip(categories).enumerate() {
            let (mask, _) = array::<u8>(obs, key)?;
            if mask.len() != h * w {
                return Err(AprrPyError::Invalid(format!(
                    "observations[{key:?}]: {} values, expected {h} x {w}",
                    mask.len()
                )));
            }
            if let Some(d) =
                detection_of_mask(&mask, w, category, if k == 0 { confidence } else { 1.0 })
            {
                detections.items.push(d);
            }
        }
    }
    Ok((observation, detections))
}

/// One detection covering the set pixels of `mask` (`None` when it is empty).
fn detection_of_mask(
    mask: &[u8],
    w: usize,
    category: Category,
    confidence: f32,
) -> Option<Detection> {
    let pixels: Vec<u32> = (0..mask.len() as u32)
        .filter(|&p| mask[p as usize] != 0)
        .collect();
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for &p in &pixels {
        let (r, c) = (p / w as u32, p % w as u32);
        (x0, y0, x1, y1) = (x0.min(c), y0.min(r), x1.max(c), y1.max(r));
    }
    if pixels.is_empty() {
        return None;
    }
    Some(Detection {
        category,
        confidence,
        bbox: [x0, y0, x1, y1],
        mask: pixels,
    })
}
