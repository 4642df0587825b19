//! `_aprr.AsyncCore`: `n` environments stepped by worker threads without a batch barrier, as
//! EnvPool's asynchronous mode does. `send` hands actions to some environments and returns at
//! once; `recv` waits, with the GIL released, for the first `batch_size` environments to finish
//! and returns their observations as one batch with their ids. A slow environment holds back
//! only itself, where a synchronous batch waits for its slowest environment on every step.
//!
//! Each environment's observations depend only on its own actions (its episode stream and
//! simulator are its own), never on the timing; which environments make up a batch does.
//! Finished episodes reset on the environment's next `send` (its action ignored), as the
//! synchronous vector env's next-step autoreset does.

use crate::env_spec::{build_envs, check_count, parse_actions, thread_count};
use crate::error::{AprrPyError, AprrPyResult, guarded};
use crate::obs_arrays::ObsArrays;
use crate::sim_env::{SimEnv, StepOutcome};
use crate::step_return::{StepReturn, step_return};
use aprr_types::Action;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;

/// One environment with the buffer its next observation goes to and the last job's outcome.
struct Cell {
    env: SimEnv,
    obs: ObsArrays,
    outcome: AprrPyResult<StepOutcome>,
}

/// What a worker does to an environment.
#[derive(Clone, Copy)]
enum Job {
    Reset,
    Step(Action),
}

/// Where an environment is: with Python (waiting for an action), queued or being stepped by a
/// worker, or finished and waiting for `recv`.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Phase {
    Idle,
    Running,
    Ready,
}

/// The jobs, the finished environments in the order they finished, every phase and how many
/// are running.
struct Queue {
    jobs: VecDeque<(usize, Job)>,
    ready: VecDeque<usize>,
    phase: Vec<Phase>,
    running: usize,
    shutdown: bool,
}

/// What the workers and the Python side share. A worker wakes the Python side only when a
/// batch is complete or nothing runs any more, not at every step.
struct Shared {
    cells: Vec<Mutex<Cell>>,
    queue: Mutex<Queue>,
    job_posted: Condvar,
    batch_done: Condvar,
    batch_size: usize,
}

/// `n` environments and their workers (see the module docs).
#[pyclass(module = "aprr._aprr")]
pub struct AsyncCore {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
    resolution: (usize, usize),
    masks: bool,
    privileged: bool,
}

#[pymethods]
impl AsyncCore {
    #[new]
    #[pyo3(signature = (num_envs, batch_size, split, resolution, perception, seed, episodes_file=None, threads=None, privileged=false, rgb=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        batch_size: usize,
        split: &str,
        resolution: (usize, usize),
        perception: Option<&str>,
        seed: u64,
        episodes_file: Option<PathBuf>,
        threads: Option<usize>,
        privileged: bool,
        rgb: bool,
    ) -> PyResult<Self> {
        let (shared, masks, workers) = guarded(|| {
            let (envs, masks) = build_envs(
                num_envs,
                split,
                resolution,
                perception,
                seed,
                episodes_file,
                rgb,
            )?;
            check_count("batch_size", batch_size, num_envs)?;
            let threads = thread_count(threads, num_envs)?;
            let (h, w) = resolution;
            let shared = Arc::new(Shared {
                cells: envs
                    .into_iter()
                    .map(|env| {
                        Mutex::new(Cell {
                            env,
                            obs: ObsArrays::new(1, h, w, masks),
                            outcome: Ok(StepOutcome::default()),
                        })
                    })
                    .collect(),
                queue: Mutex::new(Queue {
                    jobs: VecDeque::new(),
                    ready: VecDeque::new(),
                    phase: vec![Phase::Idle; num_envs],
                    running: 0,
                    shutdown: false,
                }),
                job_posted: Condvar::new(),
                batch_done: Condvar::new(),
                batch_size,
            });
            let workers = spawn_workers(&shared, threads)?;
            Ok((shared, masks, workers))
        })?;
        Ok(Self {
            shared,
            workers,
            resolution,
            masks,
            privileged,
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.shared.cells.len()
    }

    /// Environments per `recv`.
    #[getter]
    fn batch_size(&self) -> usize {
        self.shared.batch_size
    }

    /// Waits for every environment's running step, drops the results nobody received, and
    /// starts a new episode in every environment (with `seed`, each stream starts over; with
    /// `episode`, environment `i` plays position `episode + i` first). `recv` returns the
    /// first observations.
    #[pyo3(signature = (seed=None, episode=None))]
    fn async_reset(&self, py: Python<'_>, seed: Option<u64>, episode: Option<u64>) -> PyResult<()> {
        let shared = &self.shared;
        py.detach(|| -> AprrPyResult<()> {
            let mut q = lock(&shared.queue);
            while q.running > 0 {
                q = wait(&shared.batch_done, q);
            }
            for (i, cell) in shared.cells.iter().enumerate() {
                let mut cell = lock(cell);
                if let Some(s) = seed {
                    cell.env.stream().restart(s);
                }
                if let Some(k) = episode {
                    let first = k + i as u64;
                    cell.env
                        .stream()
                        .seek(first)
                        .map_err(AprrPyError::Invalid)?;
                }
            }
            q.ready.clear();
            q.phase.fill(Phase::Running);
            q.running = shared.cells.len();
            q.jobs = (0..shared.cells.len()).map(|i| (i, Job::Reset)).collect();
            drop(q);
            shared.job_posted.notify_all();
            Ok(())
        })?;
        Ok(())
    }

    /// Hands `actions[k]` to environment `env_ids[k]` (habitat's order: 0 STOP,
    /// 1 MOVE_FORWARD, 2 TURN_LEFT, 3 TURN_RIGHT) and returns at once. Every id must be one
    /// that the last `recv` (or an earlier one) returned and that was not sent since.
    fn send(
        &self,
        actions: PyReadonlyArray1<'_, i64>,
        env_ids: PyReadonlyArray1<'_, i64>,
    ) -> PyResult<()> {
        let ids = env_ids.as_slice()?;
        let actions = parse_actions(actions.as_slice()?, ids.len())?;
        let mut q = lock(&self.shared.queue);
        let ids = checked_ids(ids, &q.phase)?;
        for (&i, &a) in ids.iter().zip(&actions) {
            q.phase[i] = Phase::Running;
            q.jobs.push_back((i, Job::Step(a)));
        }
        q.running += ids.len();
        drop(q);
        for _ in &ids {
            self.shared.job_posted.notify_one();
        }
        Ok(())
    }

    /// Waits for `batch_size` environments to finish their step (or reset) and returns
    /// `(observations, rewards, terminated, truncated, infos, env_ids)`, in the order they
    /// finished; the reward is 1 on a successful STOP, else 0.
    fn recv<'py>(&self, py: Python<'py>) -> PyResult<(StepReturn<'py>, Bound<'py, PyArray1<i64>>)> {
        let (arrays, outcomes, ids) = py.detach(|| self.gather())?;
        let ret = step_return(py, arrays, &outcomes, true, self.privileged)?;
        let ids = ids.into_iter().map(|i| i as i64).collect();
        Ok((ret, PyArray1::from_vec(py, ids)))
    }
}

impl AsyncCore {
    /// The first `batch_size` finished environments, their observations copied into one
    /// batch, their outcomes and ids.
    fn gather(&self) -> AprrPyResult<(ObsArrays, Vec<StepOutcome>, Vec<usize>)> {
        let shared = &self.shared;
        let ids: Vec<usize> = {
            let mut q = lock(&shared.queue);
            loop {
                if q.ready.len() >= self.shared.batch_size {
                    break;
                }
                if q.ready.len() + q.running < self.shared.batch_size {
                    return Err(AprrPyError::Invalid(format!(
                        "recv: {} environment(s) are stepping or done, fewer than batch_size \
                         {}: send actions to the environments the last recv returned first",
                        q.ready.len() + q.running,
                        self.shared.batch_size
                    )));
                }
                q = wait(&shared.batch_done, q);
            }
            let ids: Vec<usize> = q.ready.drain(..self.shared.batch_size).collect();
            ids.iter().for_each(|&i| q.phase[i] = Phase::Idle);
            ids
        };
        let (h, w) = self.resolution;
        let mut arrays = ObsArrays::new(ids.len(), h, w, self.masks);
        let mut outcomes = Vec::with_capacity(ids.len());
        for (j, &i) in ids.iter().enumerate() {
            let mut cell = lock(&shared.cells[i]);
            arrays.copy_row(j, &cell.obs);
            outcomes.push(std::mem::replace(
                &mut cell.outcome,
                Ok(StepOutcome::default()),
            )?);
        }
        Ok((arrays, outcomes, ids))
    }
}

impl Drop for AsyncCore {
    fn drop(&mut self) {
        lock(&self.shared.queue).shutdown = true;
        self.shared.job_posted.notify_all();
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

/// Checks that `ids` are distinct environments waiting for an action.
fn checked_ids(ids: &[i64], phase: &[Phase]) -> AprrPyResult<Vec<usize>> {
    let mut seen = vec![false; phase.len()];
    ids.iter()
        .map(|&id| {
            let i = usize::try_from(id)
                .ok()
                .filter(|&i| i < phase.len())
                .ok_or_else(|| {
                    AprrPyError::Invalid(format!(
                        "env_id {id} is out of range; expected 0..{}",
                        phase.len()
                    ))
                })?;
            if phase[i] != Phase::Idle || std::mem::replace(&mut seen[i], true) {
                return Err(AprrPyError::Invalid(format!(
                    "env_id {i}: environment {i} is still stepping (or was sent twice): send \
                     only to the environments a recv returned"
                )));
            }
            Ok(i)
        })
        .collect()
}

/// Starts `threads` workers on `shared`.
fn spawn_workers(shared: &Arc<Shared>, threads: usize) -> AprrPyResult<Vec<JoinHandle<()>>> {
    (0..threads)
        .map(|k| {
            let shared = shared.clone();
            std::thread::Builder::new()
                .name(format!("aprr-env-{k}"))
                .spawn(move || work(&shared))
                .map_err(|e| AprrPyError::Invalid(format!("threads: cannot start one: {e}")))
        })
        .collect()
}

/// A worker: takes jobs until shut down, each result marked ready for `recv`.
fn work(shared: &Shared) {
    while let Some((i, job)) = next_job(shared) {
        {
            let mut guard = lock(&shared.cells[i]);
            let cell = &mut *guard;
            let mut slots = cell.obs.slots();
            let slot = &mut slots[0];
            let env = &mut cell.env;
            let outcome = guarded(|| match job {
                Job::Step(a) if !env.needs_reset() => env.step(a, slot),
                _ => env.reset(slot),
            });
            drop(slots);
            cell.outcome = outcome;
        }
        let mut q = lock(&shared.queue);
        q.phase[i] = Phase::Ready;
        q.ready.push_back(i);
        q.running -= 1;
        let wake = q.ready.len() >= shared.batch_size || q.running == 0;
        drop(q);
        if wake {
            shared.batch_done.notify_all();
        }
    }
}

/// The next job, or `None` once shut down.
fn next_job(shared: &Shared) -> Option<(usize, Job)> {
    let mut q = lock(&shared.queue);
    loop {
        if q.shutdown {
            return None;
        }
        if let Some(job) = q.jobs.pop_front() {
            return Some(job);
        }
        q = wait(&shared.job_posted, q);
    }
}

/// Locks `m`, past a poisoning (every panic is caught before it could poison one).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Waits on `c`, past a poisoning.
fn wait<'a, T>(c: &Condvar, g: MutexGuard<'a, T>) -> MutexGuard<'a, T> {
    c.wait(g).unwrap_or_else(|e| e.into_inner())
}
