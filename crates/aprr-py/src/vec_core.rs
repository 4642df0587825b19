//! `_aprr.VecCore`: `n` environments stepped in Rust threads with the GIL released, their
//! observations written straight into one batch of numpy arrays. The Python classes
//! `aprr.ObjectNavEnv` (n = 1, no batch axis) and `aprr.VecObjectNavEnv` wrap it.

use crate::env_spec::{build_envs, parse_actions, thread_count};
use crate::error::{AprrPyError, AprrPyResult, guarded};
use crate::obs_arrays::{ObsArrays, ObsSlot};
use crate::sim_env::{SimEnv, StepOutcome};
use crate::step_return::{StepReturn, step_return};
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::Mutex;

/// The environments and their thread pool.
struct Core {
    envs: Vec<SimEnv>,
    pool: rayon::ThreadPool,
    resolution: (usize, usize),
    masks: bool,
}

/// `n` environments (see the module docs).
#[pyclass(module = "aprr._aprr")]
pub struct VecCore {
    core: Mutex<Core>,
    batched: bool,
    privileged: bool,
    autoreset: bool,
}

#[pymethods]
impl VecCore {
    #[new]
    #[pyo3(signature = (num_envs, split, resolution, perception, seed, episodes_file=None, threads=None, privileged=false, batched=true, autoreset=true, rgb=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        split: &str,
        resolution: (usize, usize),
        perception: Option<&str>,
        seed: u64,
        episodes_file: Option<PathBuf>,
        threads: Option<usize>,
        privileged: bool,
        batched: bool,
        autoreset: bool,
        rgb: bool,
    ) -> PyResult<Self> {
        let core = guarded(|| {
            let (envs, masks) = build_envs(
                num_envs,
                split,
                resolution,
                perception,
                seed,
                episodes_file,
                rgb,
            )?;
            let threads = thread_count(threads, num_envs)?;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| AprrPyError::Invalid(format!("threads: {e}")))?;
            Ok(Core {
                envs,
                pool,
                resolution,
                masks,
            })
        })?;
        Ok(Self {
            core: Mutex::new(core),
            batched,
            privileged,
            autoreset,
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.lock().envs.len()
    }

    /// Episodes in the list each environment cycles through (`None`: endless train episodes).
    #[getter]
    fn episode_count(&self) -> Option<usize> {
        let mut core = self.lock();
        core.envs.first_mut().and_then(|e| e.stream().len())
    }

    /// Resets every environment: with `seed`, each stream starts over (train: seed `seed`);
    /// with `episode`, environment `i` plays position `episode + i` first. Returns
    /// `(observations, infos)`.
    #[pyo3(signature = (seed=None, episode=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
        episode: Option<u64>,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyList>)> {
        let mut guard = self.lock();
        let core = &mut *guard;
        for (i, env) in core.envs.iter_mut().enumerate() {
            if let Some(s) = seed {
                env.stream().restart(s);
            }
            if let Some(k) = episode {
                env.stream()
                    .seek(k + i as u64)
                    .map_err(AprrPyError::Invalid)?;
            }
        }
        let (arrays, outcomes) = py.detach(|| run_all(core, |env, slot| env.env.reset(slot)))?;
        step_return(py, arrays, &outcomes, self.batched, self.privileged)
            .map(|(o, _, _, _, i)| (o, i))
    }

    /// Steps every environment with its action (habitat's order: 0 STOP, 1 MOVE_FORWARD,
    /// 2 TURN_LEFT, 3 TURN_RIGHT); an environment whose episode ended on the previous step is
    /// reset instead and its action ignored (Gymnasium's next-step autoreset; without
    /// `autoreset`, stepping a finished episode is an error). Returns
    /// `(observations, rewards, terminated, truncated, infos)`; the reward is 1 on a successful
    /// STOP, else 0.
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<StepReturn<'py>> {
        let actions = parse_actions(actions.as_slice()?, self.lock().envs.len())?;
        let mut guard = self.lock();
        let core = &mut *guard;
        let autoreset = self.autoreset;
        let (arrays, outcomes) = py.detach(|| {
            run_all(core, |env, slot| {
                let i = env.index;
                if autoreset && env.env.needs_reset() {
                    env.env.reset(slot)
                } else {
                    env.env.step(actions[i], slot)
                }
            })
        })?;
        step_return(py, arrays, &outcomes, self.batched, self.privileged)
    }
}

/// An environment with its position in the batch.
struct Indexed<'a> {
    env: &'a mut SimEnv,
    index: usize,
}

/// Runs `f` on every environment in the pool, each writing into its slot of a fresh batch.
fn run_all(
    core: &mut Core,
    f: impl Fn(&mut Indexed<'_>, &mut ObsSlot<'_>) -> AprrPyResult<StepOutcome> + Sync,
) -> AprrPyResult<(ObsArrays, Vec<StepOutcome>)> {
    let (h, w) = core.resolution;
    let mut arrays = ObsArrays::new(core.envs.len(), h, w, core.masks);
    let mut slots = arrays.slots();
    let envs = &mut core.envs;
    let one = |(index, (env, slot)): (usize, (&mut SimEnv, &mut ObsSlot<'_>))| {
        f(&mut Indexed { env, index }, slot)
    };
    let outcomes = if core.pool.current_num_threads() == 1 {
        // On the calling thread: handing the step to a sleeping pool thread costs a wake-up.
        guarded(|| {
            envs.iter_mut()
                .zip(slots.iter_mut())
                .enumerate()
                .map(one)
                .collect::<AprrPyResult<Vec<_>>>()
        })
    } else {
        core.pool.install(|| {
            guarded(|| {
                envs.par_iter_mut()
                    .zip(slots.par_iter_mut())
                    .enumerate()
                    .map(one)
                    .collect::<AprrPyResult<Vec<_>>>()
            })
        })
    }?;
    drop(slots);
    Ok((arrays, outcomes))
}

impl VecCore {
    fn lock(&self) -> std::sync::MutexGuard<'_, Core> {
        self.core.lock().unwrap_or_else(|e| e.into_inner())
    }
}
