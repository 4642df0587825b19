//! Observations as habitat-keyed numpy arrays: one flat buffer per key for a batch of `n`
//! environments, filled in place by the environments (in parallel) and handed to numpy without
//! a copy (`PyArray::from_vec` takes the buffer).

use aprr_perception::{Detections, GoalRole, Vocabulary};
use aprr_types::Observation;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The observation buffers of `n` environments at `h x w`.
pub struct ObsArrays {
    n: usize,
    h: usize,
    w: usize,
    masks: bool,
    rgb: Vec<u8>,
    depth: Vec<f32>,
    gps: Vec<f32>,
    compass: Vec<f32>,
    goal: [Vec<i64>; 3],
    mask: [Vec<u8>; 3],
    confidence: Vec<f32>,
}

/// One environment's part of [`ObsArrays`].
pub struct ObsSlot<'a> {
    rgb: &'a mut [u8],
    depth: &'a mut [f32],
    gps: &'a mut [f32],
    compass: &'a mut f32,
    goal: [&'a mut i64; 3],
    mask: Option<[&'a mut [u8]; 3]>,
    confidence: &'a mut f32,
}

/// The keys of the goal ids and of the masks, in role order (object, start, goal receptacle).
pub const GOAL_KEYS: [&str; 3] = ["objectgoal", "start_receptacle", "goal_receptacle"];
/// The mask keys (perception modes `gt` and `sim-detector`).
pub const MASK_KEYS: [&str; 3] = [
    "object_mask",
    "start_receptacle_mask",
    "goal_receptacle_mask",
];

impl ObsArrays {
    /// Zeroed buffers for `n` environments at `h x w`, with the goal masks when `masks`.
    pub fn new(n: usize, h: usize, w: usize, masks: bool) -> Self {
        let plane = if masks { n * h * w } else { 0 };
        Self {
            n,
            h,
            w,
            masks,
            rgb: vec![0; n * h * w * 3],
            depth: vec![0.0; n * h * w],
            gps: vec![0.0; n * 2],
            compass: vec![0.0; n],
            goal: std::array::from_fn(|_| vec![0; n]),
            mask: std::array::from_fn(|_| vec![0; plane]),
            confidence: vec![0.0; n],
        }
    }

    /// The per-environment slots, in environment order.
    pub fn slots(&mut self) -> Vec<ObsSlot<'_>> {
        let (n, plane) = (self.n, self.h * self.w);
        let mut rgb = self.rgb.chunks_mut(plane * 3);
        let mut depth = self.depth.chunks_mut(plane);
        let mut gps = self.gps.chunks_mut(2);
        let mut compass = self.compass.iter_mut();
        let [g0, g1, g2] = &mut self.goal;
        let mut goals = g0.iter_mut().zip(g1.iter_mut()).zip(g2.iter_mut());
        let [m0, m1, m2] = &mut self.mask;
        let mut masks = m0
            .chunks_mut(plane.max(1))
            .zip(m1.chunks_mut(plane.max(1)))
            .zip(m2.chunks_mut(plane.max(1)));
        let mut confidence = self.confidence.iter_mut();
        (0..n)
            .map(|_| {
                let ((a, b), c) = goals.next().expect("n goals");
                ObsSlot {
                    rgb: rgb.next().expect("n frames"),
                    depth: depth.next().expect("n frames"),
                    gps: gps.next().expect("n poses"),
                    compass: compass.next().expect("n poses"),
                    goal: [a, b, c],
                    mask: if self.masks {
                        masks.next().map(|((x, y), z)| [x, y, z])
                    } else {
                        None
                    },
                    confidence: confidence.next().expect("n values"),
                }
            })
            .collect()
    }

    /// Copies the observation of the one-environment `src` (same shape and keys) into row `j`.
    pub fn copy_row(&mut self, j: usize, src: &ObsArrays) {
        fn row<T: Copy>(dst: &mut [T], j: usize, src: &[T]) {
            let n = src.len();
            dst[j * n..(j + 1) * n].copy_from_slice(src);
        }
        row(&mut self.rgb, j, &src.rgb);
        row(&mut self.depth, j, &src.depth);
        row(&mut self.gps, j, &src.gps);
        row(&mut self.compass, j, &src.compass);
        for (d, s) in self.goal.iter_mut().zip(&src.goal) {
            row(d, j, s);
        }
        for (d, s) in self.mask.iter_mut().zip(&src.mask) {
            row(d, j, s);
        }
        row(&mut self.confidence, j, &src.confidence);
    }

    /// The batch as a dict of numpy arrays with a leading batch axis (`batched`) or without it
    /// (a single environment).
    pub fn into_dict(self, py: Python<'_>, batched: bool) -> PyResult<Bound<'_, PyDict>> {
        let (n, h, w) = (self.n, self.h, self.w);
        let shape = |rest: &[usize]| -> Vec<usize> {
            let mut s = if batched { vec![n] } else { vec![] };
            s.extend_from_slice(rest);
            s
        };
        let d = PyDict::new(py);
        d.set_item(
            "rgb",
            PyArray1::from_vec(py, self.rgb).reshape(shape(&[h, w, 3]))?,
        )?;
        d.set_item(
            "depth",
            PyArray1::from_vec(py, self.depth).reshape(shape(&[h, w, 1]))?,
        )?;
        d.set_item(
            "gps",
            PyArray1::from_vec(py, self.gps).reshape(shape(&[2]))?,
        )?;
        d.set_item(
            "compass",
            PyArray1::from_vec(py, self.compass).reshape(shape(&[1]))?,
        )?;
        for (key, v) in GOAL_KEYS.iter().zip(self.goal) {
            d.set_item(*key, PyArray1::from_vec(py, v).reshape(shape(&[1]))?)?;
        }
        if self.masks {
            for (key, v) in MASK_KEYS.iter().zip(self.mask) {
                d.set_item(*key, PyArray1::from_vec(py, v).reshape(shape(&[h, w, 1]))?)?;
            }
            let c = PyArray1::from_vec(py, self.confidence).reshape(shape(&[1]))?;
            d.set_item("object_confidence", c)?;
        }
        Ok(d)
    }
}

impl ObsSlot<'_> {
    /// Writes `obs` and, with masks, the detections of the goal's three roles (union of each
    /// role's masks; the best target confidence).
    pub fn write(&mut self, obs: &Observation, detections: &Detections, vocabulary: &Vocabulary) {
        self.rgb.copy_from_slice(&obs.rgb.data);
        self.depth.copy_from_slice(&obs.depth.data);
        self.gps.copy_from_slice(&obs.gps);
        *self.compass = obs.compass;
        let g = obs.goal;
        let ids = [
            g.object.index(),
            g.start_receptacle.index(),
            g.goal_receptacle.index(),
        ];
        for (slot, id) in self.goal.iter_mut().zip(ids) {
            **slot = id as i64;
        }
        *self.confidence = 0.0;
        let Some(masks) = self.mask.as_mut() else {
            return;
        };
        masks.iter_mut().for_each(|m| m.fill(0));
        for det in &detections.items {
            let k = match vocabulary.role(det.category) {
                Some(GoalRole::Object) => 0,
                Some(GoalRole::StartReceptacle) => 1,
                Some(GoalRole::GoalReceptacle) => 2,
                _ => continue,
            };
            if k == 0 {
                *self.confidence = self.confidence.max(det.confidence);
            }
            for &p in &det.mask {
                if let Some(v) = masks[k].get_mut(p as usize) {
                    *v = 1;
                }
            }
        }
    }
}
