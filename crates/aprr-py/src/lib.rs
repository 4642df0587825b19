//! Python bindings of aprr (module `aprr._aprr`; the Python package `aprr` wraps it): the
//! simulator as environments stepping in Rust threads, the built-in agents, the evaluator.
//! Ground truth reaches Python only as the metrics at an episode's end and, when asked for, the
//! privileged values in `info` (for reward shaping).

mod async_core;
mod builtin_agent;
mod env_spec;
mod episode_stream;
mod error;
mod evaluate;
mod info_dict;
mod obs_arrays;
mod percept_of_dict;
mod python_agent;
mod sim_env;
mod step_return;
mod vec_core;

pub use error::{AprrPyError, AprrPyResult};

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _aprr(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<vec_core::VecCore>()?;
    m.add_class::<async_core::AsyncCore>()?;
    m.add_class::<builtin_agent::BuiltinAgent>()?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    let names = |it: &mut dyn Iterator<Item = &'static str>| it.collect::<Vec<_>>();
    m.add(
        "OBJECT_CATEGORIES",
        names(&mut aprr_types::ObjectCategory::all().map(|c| c.name())),
    )?;
    m.add(
        "RECEPTACLE_CATEGORIES",
        names(&mut aprr_types::ReceptacleCategory::all().map(|c| c.name())),
    )?;
    m.add(
        "MAX_DEPTH_M",
        aprr_sim::SimConfig::default().camera.max_depth_m,
    )?;
    Ok(())
}
