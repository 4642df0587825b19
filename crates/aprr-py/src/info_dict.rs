//! The `info` of one environment's step: the episode (at its start and end), the metrics at its
//! end, and the privileged values only when the environment was made with `privileged=True`
//! (for reward shaping; agents must not see them). Other steps' infos are empty.

use crate::sim_env::StepOutcome;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The info dict of `o`.
pub fn info_dict<'py>(
    py: Python<'py>,
    o: &StepOutcome,
    privileged: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if o.started || o.metrics.is_some() {
        d.set_item("episode", o.episode.0)?;
        d.set_item("home", o.episode.1)?;
    }
    if let Some(m) = o.metrics {
        d.set_item("success", m.success)?;
        d.set_item("oriented_success", m.oriented_success)?;
        d.set_item("dtg", m.dtg)?;
        d.set_item("dtg_geo", m.dtg_geo)?;
        d.set_item("pic", m.pic)?;
        d.set_item("spl", m.spl)?;
    }
    if let Some(p) = o.privileged.filter(|_| privileged) {
        let q = PyDict::new(py);
        q.set_item("pose", (p.pose.x, p.pose.y, p.pose.yaw))?;
        q.set_item("collided", p.collided)?;
        q.set_item("collisions", p.collisions)?;
        q.set_item("geodesic_to_viewpoint", p.geodesic_to_viewpoint)?;
        q.set_item("euclidean_to_viewpoint", p.euclidean_to_viewpoint)?;
        q.set_item("viewpoint_yaw_error", p.viewpoint_yaw_error)?;
        q.set_item("distance_to_candidate", p.distance_to_candidate)?;
        q.set_item("target_coverage", p.target_coverage)?;
        q.set_item("success_if_stopped", p.success_if_stopped)?;
        q.set_item("steps", p.steps)?;
        d.set_item("privileged", q)?;
    }
    Ok(d)
}
