//! `rdw.VecEnv`: N environments of one RL part stepped in one call, the GIL released,
//! in parallel over the environments. Two ways out: `step`/`reset` move fresh arrays into
//! numpy; `step_into`/`reset_into` write into the env's own numpy arrays (`buffers`),
//! allocated once, so a step creates no Python object but the (ended, autoreset) pair it
//! returns.

use crate::errors::{count, err, invalid};
use crate::scenario::PyScenario;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use rdw_core::{Component, Env, Error, OBS_SIZE};
use std::sync::Mutex;

/// The most environments one `VecEnv` holds (a bound checked up front).
const MAX_ENVS: i64 = 65_536;

/// One sub-environment of a `VecEnv`.
struct Slot {
    env: Env,
    /// The episode ended at the last step: the next `step` resets it (next-step autoreset).
    ended: bool,
    /// The last observation returned (a masked `reset` returns it for the others).
    obs: [f32; OBS_SIZE],
}

/// What one `step` or `reset` returns, filled without the GIL.
struct Batch {
    obs: Vec<f32>,
    reward: Vec<f32>,
    done: Vec<bool>,
    autoreset: Vec<bool>,
    counts: Vec<u64>,
    state: Vec<f64>,
}

/// `counts` columns: simulation steps the decision covered, resets in it, resets in the
/// episode so far.
const COUNTS: usize = 3;
/// `state` columns: physical and virtual metres this episode, g_T and g_C of the last step,
/// physical x, z, heading (rad), virtual x, z, heading (rad).
const STATE: usize = 10;
/// The names of the `counts` columns (the module's `COUNTS`).
pub const COUNT_NAMES: [&str; COUNTS] = ["sim_steps", "resets", "episode_resets"];
/// The names of the `state` columns (the module's `STATE`), in `fill_state`'s order.
pub const STATE_NAMES: [&str; STATE] = [
    "physical_m",
    "virtual_m",
    "translation_gain",
    "curvature_gain",
    "phys_x",
    "phys_z",
    "phys_heading",
    "virt_x",
    "virt_z",
    "virt_heading",
];

impl Batch {
    fn new(n: usize) -> Batch {
        Batch {
            obs: vec![0.0; n * OBS_SIZE],
            reward: vec![0.0; n],
            done: vec![false; n],
            autoreset: vec![false; n],
            counts: vec![0; n * COUNTS],
            state: vec![0.0; n * STATE],
        }
    }

    fn out(&mut self) -> Out<'_> {
        Out {
            obs: &mut self.obs,
            reward: &mut self.reward,
            done: &mut self.done,
            autoreset: &mut self.autoreset,
            counts: &mut self.counts,
            state: &mut self.state,
        }
    }

    fn into_py<'py>(self, py: Python<'py>, n: usize) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        // Vec -> numpy moves the buffer (no copy); reshape makes a view.
        let obs = self.obs.into_pyarray(py).reshape([n, OBS_SIZE])?;
        let counts = self.counts.into_pyarray(py).reshape([n, COUNTS])?;
        let state = self.state.into_pyarray(py).reshape([n, STATE])?;
        (
            obs,
            self.reward.into_pyarray(py),
            self.done.into_pyarray(py),
            self.autoreset.into_pyarray(py),
            counts,
            state,
        )
            .into_pyobject(py)
    }
}

/// Where a call's outputs go: a fresh `Batch`, or the env's own numpy arrays (`Buffers`).
/// Every slice holds `n` rows (`OBS_SIZE`, 1, 1, 1, `COUNTS`, `STATE` values each).
struct Out<'a> {
    obs: &'a mut [f32],
    reward: &'a mut [f32],
    done: &'a mut [bool],
    autoreset: &'a mut [bool],
    counts: &'a mut [u64],
    state: &'a mut [f64],
}

/// One row's outputs: the slices of the batch for environment `i`.
struct Row<'a> {
    obs: &'a mut [f32],
    reward: &'a mut f32,
    done: &'a mut bool,
    autoreset: &'a mut bool,
    counts: &'a mut [u64],
    state: &'a mut [f64],
}

fn fill_state(env: &Env, counts: &mut [u64], state: &mut [f64]) {
    counts[2] = env.sim().metrics().resets;
    state.copy_from_slice(&state_of(env.sim()));
}

/// A simulation's `state` columns (`STATE_NAMES`), for the vector env and the crowd env.
pub(crate) fn state_of(sim: &rdw_core::Sim) -> [f64; STATE] {
    let m = sim.metrics();
    let u = sim.user();
    let (gt, gc) = sim.last_gains();
    [
        m.physical_m,
        m.virtual_m,
        gt as f64,
        gc as f64,
        u.phys_pos.x as f64,
        u.phys_pos.y as f64,
        u.phys_heading as f64,
        u.virt_pos.x as f64,
        u.virt_pos.y as f64,
        u.virt_heading as f64,
    ]
}

impl Slot {
    /// A row a masked `reset` leaves alone: its last observation and current state, no
    /// reward, not done, not autoreset (written whole: `reset_into`'s buffers keep the last
    /// call's values).
    fn unreset(&self, row: Row) {
        row.obs.copy_from_slice(&self.obs);
        *row.reward = 0.0;
        *row.done = false;
        *row.autoreset = false;
        row.counts[0] = 0;
        row.counts[1] = 0;
        fill_state(&self.env, row.counts, row.state);
    }

    fn reset(&mut self, seed: u64, row: Row) -> Result<(), Error> {
        self.obs = self.env.reset(seed)?;
        self.ended = false;
        row.obs.copy_from_slice(&self.obs);
        *row.reward = 0.0;
        *row.done = false;
        row.counts[0] = 0;
        row.counts[1] = 0;
        fill_state(&self.env, row.counts, row.state);
        Ok(())
    }

    fn step(
        &mut self,
        action: &[f32],
        next_seed: u64,
        autoreset: bool,
        row: Row,
    ) -> Result<(), Error> {
        if autoreset && self.ended {
            *row.autoreset = true;
            return self.reset(next_seed, row);
        }
        *row.autoreset = false;
        let t = self.env.step_actions(action)?;
        self.ended = t.truncated;
        self.obs = t.obs;
        row.obs.copy_from_slice(&t.obs);
        *row.reward = t.reward;
        *row.done = t.truncated;
        row.counts[0] = t.sim_steps;
        row.counts[1] = t.resets;
        fill_state(&self.env, row.counts, row.state);
        Ok(())
    }
}

/// Below this many environments a call steps them on the calling thread: waking a helper
/// costs more than it saves.
const PARALLEL_FROM: usize = 8;

/// The rows in order.
fn rows<'a>(b: Out<'a>) -> impl Iterator<Item = Row<'a>> {
    b.obs
        .chunks_mut(OBS_SIZE)
        .zip(b.reward.iter_mut())
        .zip(b.done.iter_mut())
        .zip(b.autoreset.iter_mut())
        .zip(b.counts.chunks_mut(COUNTS))
        .zip(b.state.chunks_mut(STATE))
        .map(
            |(((((obs, reward), done), autoreset), counts), state)| Row {
                obs,
                reward,
                done,
                autoreset,
                counts,
                state,
            },
        )
}

/// Runs `f` for every (index, row, slot), from `PARALLEL_FROM` environments shared with the
/// helper threads (`pool`); the error of the lowest index that failed.
fn each<F>(b: Out, slots: &mut [Slot], f: F) -> Result<(), Error>
where
    F: Fn(usize, Row, &mut Slot) -> Result<(), Error> + Sync,
{
    if slots.len() < PARALLEL_FROM {
        return rows(b)
            .zip(slots.iter_mut())
            .enumerate()
            .try_for_each(|(i, (row, slot))| f(i, row, slot));
    }
    // One claim per environment: each is taken out of its cell by whoever claims it.
    let items: Vec<Mutex<Option<(Row, &mut Slot)>>> = rows(b)
        .zip(slots.iter_mut())
        .map(|x| Mutex::new(Some(x)))
        .collect();
    let failed: Mutex<Option<(usize, Error)>> = Mutex::new(None);
    let run = |i: usize| {
        let item = items[i].lock().ok().and_then(|mut cell| cell.take());
        let Some((row, slot)) = item else { return };
        if let Err(e) = f(i, row, slot)
            && let Ok(mut first) = failed.lock()
            && first.as_ref().is_none_or(|(j, _)| i < *j)
        {
            *first = Some((i, e));
        }
    };
    let ran = crate::pool::for_each_index(items.len(), &run);
    let failed = failed.into_inner().ok().flatten();
    match (ran, failed) {
        (_, Some((_, e))) => Err(e),
        (Err(()), None) => Err(panicked()),
        (Ok(()), None) => Ok(()),
    }
}

/// The error of a call in which an environment's step panicked (a bug); the env refuses
/// every later call, as a poisoned lock would.
fn panicked() -> Error {
    Error::Part {
        part: "VecEnv".into(),
        step: 0,
        message: "an environment's step panicked (a bug: please report it)".into(),
    }
}

/// The threads a vector env's call steps on, the caller included: `RDW_VEC_THREADS` (a whole
/// number from 1, read at the first call) or the CPUs, at most 16.
#[pyfunction]
pub fn vec_threads() -> usize {
    crate::pool::threads_used()
}

/// The env's own output arrays, allocated once (`VecEnv.buffers`): `step_into` and
/// `reset_into` write into them with the GIL released.
struct Buffers {
    obs: Py<PyArray2<f32>>,
    reward: Py<PyArray1<f32>>,
    done: Py<PyArray1<bool>>,
    autoreset: Py<PyArray1<bool>>,
    counts: Py<PyArray2<u64>>,
    state: Py<PyArray2<f64>>,
}

impl Buffers {
    fn new(py: Python<'_>, n: usize) -> Buffers {
        Buffers {
            obs: PyArray2::zeros(py, [n, OBS_SIZE], false).unbind(),
            reward: PyArray1::zeros(py, n, false).unbind(),
            done: PyArray1::zeros(py, n, false).unbind(),
            autoreset: PyArray1::zeros(py, n, false).unbind(),
            counts: PyArray2::zeros(py, [n, COUNTS], false).unbind(),
            state: PyArray2::zeros(py, [n, STATE], false).unbind(),
        }
    }
}

/// A writable, contiguous view of one of the env's arrays of `len` values, or an error
/// naming it (Python code can reshape an array in place, never move or shrink its data).
fn slice_mut<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    name: &str,
    a: &'a mut numpy::PyReadwriteArray<'_, T, D>,
    len: usize,
) -> PyResult<&'a mut [T]> {
    let s = a
        .as_slice_mut()
        .map_err(|_| invalid(name, "the buffer is no longer contiguous"))?;
    if s.len() != len {
        return Err(invalid(
            name,
            format!("the buffer holds {} values, not {len}", s.len()),
        ));
    }
    Ok(s)
}

/// N environments of one RL part (`rdw_core::Env`: the paper's observation and reward,
/// Chang et al. 2021 SPEC section 6), stepped in one call with the GIL released, in parallel
/// over the environments (the calling thread and `pool`'s helpers). `step`/`reset` return
/// numpy arrays moved from Rust (no copy); `step_into`/`reset_into` write into `buffers`.
#[pyclass(name = "VecEnv", module = "rdw")]
pub struct PyVecEnv {
    slots: Mutex<Vec<Slot>>,
    /// A step panicked: the environments may be half-stepped, so every later call fails.
    broken: std::sync::atomic::AtomicBool,
    n: usize,
    component: Component,
    buffers: Buffers,
}

#[pymethods]
impl PyVecEnv {
    #[new]
    #[pyo3(signature = (scenario, component, episode_steps, num_envs, delta_penalty=rdw_core::rl::DELTA_PENALTY, observation="paper"))]
    fn new(
        py: Python<'_>,
        scenario: PyScenario,
        component: &str,
        episode_steps: i128,
        num_envs: i64,
        delta_penalty: f32,
        observation: &str,
    ) -> PyResult<Self> {
        let component = Component::from_name(component).map_err(err)?;
        let layout =
            rdw_core::rl::Observation::from_name("observation", observation).map_err(err)?;
        if !(1..=MAX_ENVS).contains(&num_envs) {
            return Err(invalid(
                "num_envs",
                format!("must be in 1..={MAX_ENVS}, got {num_envs}"),
            ));
        }
        let steps = count("episode_steps", Some(episode_steps))?.unwrap_or(0);
        let slots = (0..num_envs)
            .map(|_| {
                // The CLI's registry: `rl:` files and `replay:` recorded walks resolve.
                Env::with_registry(
                    scenario.inner.clone(),
                    component,
                    steps,
                    rdw::default_registry(),
                )
                .and_then(|env| env.with_delta_penalty(delta_penalty))
                .map(|env| env.with_observation(layout))
                .map(|env| Slot {
                    env,
                    ended: false,
                    obs: [0.0; OBS_SIZE],
                })
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        Ok(PyVecEnv {
            slots: Mutex::new(slots),
            broken: Default::default(),
            n: num_envs as usize,
            component,
            buffers: Buffers::new(py, num_envs as usize),
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.n
    }
    #[getter]
    fn component(&self) -> &'static str {
        self.component.name()
    }
    /// Action values per environment: 1, or 3 for `joint` (curvature, translation, reset).
    #[getter]
    fn actions(&self) -> usize {
        self.component.actions()
    }

    /// Resets the environments whose `mask` entry is true (all when `mask` is None) with their
    /// `seeds`; returns (obs, reward, done, autoreset, counts, state) as `step` does.
    #[pyo3(signature = (seeds, mask=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seeds: PyReadonlyArray1<'py, u64>,
        mask: Option<PyReadonlyArray1<'py, bool>>,
    ) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let seeds = self.vector("seeds", &seeds, 1)?;
        let mask = mask
            .as_ref()
            .map(|m| self.vector("mask", m, 1))
            .transpose()?;
        self.batch(py, |i, row, slot| {
            if mask.as_ref().is_none_or(|m| m[i]) {
                slot.reset(seeds[i], row)
            } else {
                slot.unreset(row);
                Ok(())
            }
        })
    }

    /// One decision for every environment. With `autoreset` (Gymnasium 1.x's next-step mode),
    /// an environment whose episode ended at the previous call is reset with its `next_seeds`
    /// entry instead (reward 0, not done, `autoreset` true) and its action is ignored.
    #[pyo3(signature = (actions, next_seeds, autoreset=true))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, f32>,
        next_seeds: PyReadonlyArray1<'py, u64>,
        autoreset: bool,
    ) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let k = self.component.actions();
        let actions = self.vector("actions", &actions, k)?;
        let seeds = self.vector("next_seeds", &next_seeds, 1)?;
        check_finite(&actions)?;
        self.batch(py, |i, row, slot| {
            slot.step(&actions[i * k..(i + 1) * k], seeds[i], autoreset, row)
        })
    }

    /// The env's own arrays (obs (n, 64), reward, done, autoreset, counts (n, 3), state
    /// (n, 10)), the same objects on every call: `step_into` and `reset_into` overwrite them.
    fn buffers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let b = &self.buffers;
        (
            b.obs.bind(py),
            b.reward.bind(py),
            b.done.bind(py),
            b.autoreset.bind(py),
            b.counts.bind(py),
            b.state.bind(py),
        )
            .into_pyobject(py)
    }

    /// `step`, its results written into `buffers` instead of new arrays. Returns (how many
    /// episodes ended at this call, how many environments it autoreset): a caller skips its
    /// per-episode work when both are 0.
    #[pyo3(signature = (actions, next_seeds, autoreset=true))]
    fn step_into<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, f32>,
        next_seeds: PyReadonlyArray1<'py, u64>,
        autoreset: bool,
    ) -> PyResult<(usize, usize)> {
        let k = self.component.actions();
        let actions = self.slice("actions", &actions, k)?;
        let seeds = self.slice("next_seeds", &next_seeds, 1)?;
        check_finite(&actions)?;
        self.fill_buffers(py, |i, row, slot| {
            slot.step(&actions[i * k..(i + 1) * k], seeds[i], autoreset, row)
        })
    }

    /// `reset`, its results written into `buffers`; returns (0, 0) as `step_into` counts.
    #[pyo3(signature = (seeds, mask=None))]
    fn reset_into<'py>(
        &self,
        py: Python<'py>,
        seeds: PyReadonlyArray1<'py, u64>,
        mask: Option<PyReadonlyArray1<'py, bool>>,
    ) -> PyResult<(usize, usize)> {
        let seeds = self.slice("seeds", &seeds, 1)?;
        let mask = mask
            .as_ref()
            .map(|m| self.slice("mask", m, 1))
            .transpose()?;
        self.fill_buffers(py, |i, row, slot| {
            if mask.as_ref().is_none_or(|m| m[i]) {
                slot.reset(seeds[i], row)
            } else {
                slot.unreset(row);
                Ok(())
            }
        })
        .map(|_| (0, 0))
    }
}

/// Every action a finite number (field `actions`, naming the first entry that is not).
fn check_finite(actions: &[f32]) -> PyResult<()> {
    match actions.iter().position(|a| !a.is_finite()) {
        Some(i) => Err(invalid("actions", format!("entry {i} is {}", actions[i]))),
        None => Ok(()),
    }
}

impl PyVecEnv {
    /// Runs `f` for every (index, row, slot) with the GIL released; the filled batch as
    /// numpy arrays.
    fn batch<'py, F>(&self, py: Python<'py>, f: F) -> PyResult<Bound<'py, pyo3::types::PyTuple>>
    where
        F: Fn(usize, Row, &mut Slot) -> Result<(), Error> + Sync + Send,
    {
        let n = self.n;
        let mut guard = self.lock()?;
        let slots: &mut Vec<Slot> = &mut guard;
        let b = py
            .detach(|| {
                let mut b = Batch::new(n);
                each(b.out(), slots, f).map(|_| b)
            })
            .map_err(|e| self.fail(e))?;
        drop(guard);
        b.into_py(py, n)
    }

    /// Runs `f` for every (index, row, slot) with the GIL released, the rows being the
    /// env's own arrays; the number of rows done and autoreset.
    fn fill_buffers<'py, F>(&self, py: Python<'py>, f: F) -> PyResult<(usize, usize)>
    where
        F: Fn(usize, Row, &mut Slot) -> Result<(), Error> + Sync + Send,
    {
        let n = self.n;
        let b = &self.buffers;
        let busy = |_| PyRuntimeError::new_err("VecEnv: its buffers are borrowed elsewhere");
        let mut obs = b.obs.bind(py).try_readwrite().map_err(busy)?;
        let mut reward = b.reward.bind(py).try_readwrite().map_err(busy)?;
        let mut done = b.done.bind(py).try_readwrite().map_err(busy)?;
        let mut autoreset = b.autoreset.bind(py).try_readwrite().map_err(busy)?;
        let mut counts = b.counts.bind(py).try_readwrite().map_err(busy)?;
        let mut state = b.state.bind(py).try_readwrite().map_err(busy)?;
        let out = Out {
            obs: slice_mut("obs", &mut obs, n * OBS_SIZE)?,
            reward: slice_mut("reward", &mut reward, n)?,
            done: slice_mut("done", &mut done, n)?,
            autoreset: slice_mut("autoreset", &mut autoreset, n)?,
            counts: slice_mut("counts", &mut counts, n * COUNTS)?,
            state: slice_mut("state", &mut state, n * STATE)?,
        };
        let mut guard = self.lock()?;
        let slots: &mut Vec<Slot> = &mut guard;
        py.detach(|| each(out, slots, f))
            .map_err(|e| self.fail(e))?;
        drop(guard);
        let trues = |a: &numpy::PyReadwriteArray1<bool>| {
            a.as_slice().map_or(0, |s| s.iter().filter(|x| **x).count())
        };
        Ok((trues(&done), trues(&autoreset)))
    }

    /// `a` as a slice of `per` values per environment (borrowed when contiguous), its
    /// length checked.
    fn slice<'a, T: numpy::Element + Copy>(
        &self,
        field: &str,
        a: &'a PyReadonlyArray1<T>,
        per: usize,
    ) -> PyResult<std::borrow::Cow<'a, [T]>> {
        let v = match a.as_slice() {
            Ok(s) => std::borrow::Cow::Borrowed(s),
            Err(_) => std::borrow::Cow::Owned(a.as_array().iter().copied().collect()),
        };
        if v.len() != self.n * per {
            return Err(self.wrong_length(field, per, v.len()));
        }
        Ok(v)
    }

    fn wrong_length(&self, field: &str, per: usize, got: usize) -> PyErr {
        let each = if per == 1 {
            String::new()
        } else {
            format!(" ({per} per environment)")
        };
        invalid(
            field,
            format!("expected {} values{each}, got {got}", self.n * per),
        )
    }

    /// `e` as a Python exception; after a panic the env refuses later calls (`lock`).
    fn fail(&self, e: Error) -> PyErr {
        if e == panicked() {
            self.broken
                .store(true, std::sync::atomic::Ordering::Relaxed);
        }
        err(e)
    }

    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, Vec<Slot>>> {
        if self.broken.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(PyRuntimeError::new_err(
                "VecEnv: an earlier call failed mid-step",
            ));
        }
        self.slots
            .lock()
            .map_err(|_| PyRuntimeError::new_err("VecEnv: an earlier call failed mid-step"))
    }
    /// `a` as a vector of `per` values per environment, its length checked.
    fn vector<T: numpy::Element + Copy>(
        &self,
        field: &str,
        a: &PyReadonlyArray1<T>,
        per: usize,
    ) -> PyResult<Vec<T>> {
        let v = a.as_array();
        if v.len() != self.n * per {
            return Err(self.wrong_length(field, per, v.len()));
        }
        Ok(v.iter().copied().collect())
    }
}
