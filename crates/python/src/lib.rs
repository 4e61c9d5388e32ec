//! `rdw._rdw`: the Python module's native part. Thin by rule: every definition (gains,
//! observation, reward, metrics, scenario rules, eval output, suite statistics) lives in
//! `rdw-core` or the `rdw` CLI library; this file converts arguments and results, releases
//! the GIL around the walking, and maps the core's errors to Python exceptions (never a panic
//! across the FFI).

use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;
use rdw::ScenarioArgs;
use rdw::suite::{Plan, RunRecord, Suite};
use rdw_core::{Component, Env, Error, OBS_SIZE};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The most environments one `VecEnv` holds (a bound checked up front).
const MAX_ENVS: i64 = 65_536;

fn err(e: Error) -> PyErr {
    match e {
        Error::Invalid { .. } | Error::Placement { .. } => PyValueError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

fn invalid(field: &str, msg: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{field}: {msg}"))
}

/// A non-negative integer argument, or a ValueError naming the field.
fn count(field: &str, v: Option<i128>) -> PyResult<Option<u64>> {
    v.map(|x| {
        u64::try_from(x).map_err(|_| invalid(field, format!("must be in 0..=2^64-1, got {x}")))
    })
    .transpose()
}

/// A scenario: the CLI's `--scenario` file and flags, resolved by the CLI's own rules
/// (`rdw::ScenarioArgs::resolve`: a keyword overrides the file, which overrides the paper's
/// defaults).
#[pyclass(name = "Scenario", module = "rdw", frozen, from_py_object)]
#[derive(Clone)]
struct PyScenario {
    inner: rdw_core::Scenario,
}

#[pymethods]
impl PyScenario {
    #[new]
    #[pyo3(signature = (scenario_file=None, *, room=None, room_file=None, obstacles=None,
        obstacle_size=None, reset_buffer=None, path=None, steps=None, distance=None, seed=None,
        start=None, r#virtual=None, turn_speed=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario_file: Option<PathBuf>,
        room: Option<String>,
        room_file: Option<PathBuf>,
        obstacles: Option<i128>,
        obstacle_size: Option<f32>,
        reset_buffer: Option<f32>,
        path: Option<String>,
        steps: Option<i128>,
        distance: Option<f64>,
        seed: Option<i128>,
        start: Option<(f32, f32, f32)>,
        r#virtual: Option<String>,
        turn_speed: Option<f32>,
    ) -> PyResult<Self> {
        if room.is_some() && room_file.is_some() {
            return Err(invalid("room_file", "give room or room_file, not both"));
        }
        let args = ScenarioArgs {
            scenario: scenario_file,
            room,
            room_file,
            obstacles: count("obstacles", obstacles)?.map(|n| n as usize),
            obstacle_size,
            reset_buffer,
            path,
            steps: count("steps", steps)?,
            distance,
            seed: count("seed", seed)?,
            // The CLI's X,Z,HEADING_DEG form; `{}` prints an f32 that parses back exactly.
            start: start.map(|(x, z, h)| format!("{x},{z},{h}")),
            virtual_world: r#virtual,
            turn_speed,
        };
        let inner = args.resolve().map_err(err)?;
        // Checked now (room, obstacles, path, buffer), not at the first step.
        rdw::default_registry().sim(&inner).map_err(err)?;
        Ok(PyScenario { inner })
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }
    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps
    }
    #[getter]
    fn path(&self) -> String {
        self.inner.path.clone()
    }

    /// The resolved scenario as JSON text (the fields of a `--scenario` file).
    fn to_json(&self) -> String {
        serde_json::to_string(&self.inner).expect("a scenario serialises")
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(path={:?}, obstacles={}, reset_buffer={}, seed={}, steps={})",
            self.inner.path,
            self.inner.obstacles.random,
            self.inner.reset_buffer,
            self.inner.seed,
            self.inner.steps
        )
    }
}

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
    let sim = env.sim();
    let m = sim.metrics();
    let u = sim.user();
    let (gt, gc) = sim.last_gains();
    counts[2] = m.resets;
    state.copy_from_slice(&[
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
    ]);
}

impl Slot {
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
        self.ended = t.done;
        self.obs = t.obs;
        row.obs.copy_from_slice(&t.obs);
        *row.reward = t.reward;
        *row.done = t.done;
        row.counts[0] = t.sim_steps;
        row.counts[1] = t.resets;
        fill_state(&self.env, row.counts, row.state);
        Ok(())
    }
}

/// Below this many environments a call steps them on the calling thread: rayon's hand-off
/// to its pool costs more than it saves.
const PARALLEL_FROM: usize = 8;

/// The rows in order, on this thread.
fn rows_seq(b: &mut Batch) -> impl Iterator<Item = Row<'_>> {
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

/// Runs `f` for every (index, row, slot), in parallel from `PARALLEL_FROM` environments.
fn each<F>(b: &mut Batch, slots: &mut [Slot], f: F) -> Result<(), Error>
where
    F: Fn(usize, Row, &mut Slot) -> Result<(), Error> + Sync,
{
    if slots.len() < PARALLEL_FROM {
        rows_seq(b)
            .zip(slots.iter_mut())
            .enumerate()
            .try_for_each(|(i, (row, slot))| f(i, row, slot))
    } else {
        rows(b)
            .zip(slots.par_iter_mut())
            .enumerate()
            .try_for_each(|(i, (row, slot))| f(i, row, slot))
    }
}

fn rows(b: &mut Batch) -> impl IndexedParallelIterator<Item = Row<'_>> {
    b.obs
        .par_chunks_mut(OBS_SIZE)
        .zip(b.reward.par_iter_mut())
        .zip(b.done.par_iter_mut())
        .zip(b.autoreset.par_iter_mut())
        .zip(b.counts.par_chunks_mut(COUNTS))
        .zip(b.state.par_chunks_mut(STATE))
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

/// N environments of one RL part (`rdw_core::Env`: the paper's observation and reward,
/// Chang et al. 2021 SPEC section 6), stepped in one call with the GIL released, in parallel
/// over the environments (rayon). Returns numpy arrays moved from Rust (no copy).
#[pyclass(name = "VecEnv", module = "rdw")]
struct PyVecEnv {
    slots: Mutex<Vec<Slot>>,
    n: usize,
    component: Component,
}

#[pymethods]
impl PyVecEnv {
    #[new]
    #[pyo3(signature = (scenario, component, episode_steps, num_envs, delta_penalty=rdw_core::rl::DELTA_PENALTY))]
    fn new(
        scenario: PyScenario,
        component: &str,
        episode_steps: i128,
        num_envs: i64,
        delta_penalty: f32,
    ) -> PyResult<Self> {
        let component = Component::from_name(component).map_err(err)?;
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
            n: num_envs as usize,
            component,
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
        let n = self.n;
        let mut guard = self.lock()?;
        let slots: &mut Vec<Slot> = &mut guard;
        let b = py
            .detach(|| {
                let mut b = Batch::new(n);
                each(&mut b, slots, |i, row, slot| {
                    if mask.as_ref().is_none_or(|m| m[i]) {
                        slot.reset(seeds[i], row)
                    } else {
                        // Not reset: its last observation and current state.
                        row.obs.copy_from_slice(&slot.obs);
                        fill_state(&slot.env, row.counts, row.state);
                        Ok(())
                    }
                })
                .map(|_| b)
            })
            .map_err(err)?;
        drop(guard);
        b.into_py(py, n)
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
        if let Some(i) = actions.iter().position(|a| !a.is_finite()) {
            return Err(invalid("actions", format!("entry {i} is {}", actions[i])));
        }
        let n = self.n;
        let mut guard = self.lock()?;
        let slots: &mut Vec<Slot> = &mut guard;
        let b = py
            .detach(|| {
                let mut b = Batch::new(n);
                each(&mut b, slots, |i, row, slot| {
                    slot.step(&actions[i * k..(i + 1) * k], seeds[i], autoreset, row)
                })
                .map(|_| b)
            })
            .map_err(err)?;
        drop(guard);
        b.into_py(py, n)
    }
}

impl PyVecEnv {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, Vec<Slot>>> {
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
            let each = if per == 1 {
                String::new()
            } else {
                format!(" ({per} per environment)")
            };
            return Err(invalid(
                field,
                format!("expected {} values{each}, got {}", self.n * per, v.len()),
            ));
        }
        Ok(v.iter().copied().collect())
    }
}

/// Action value `k` of the fingerprint walk (decision d's values are d n .. d n + n - 1 for
/// n values a decision): a fixed sequence in [-1, 1] that Python can write exactly (an
/// integer formula, divided in f64 then rounded to f32).
#[pyfunction]
fn fingerprint_action(k: u64) -> f32 {
    (((k * 7919) % 2001) as f64 / 1000.0 - 1.0) as f32
}

/// FNV-1a 64 over the bytes of a walk of `rdw_core::Env` directly (not through `VecEnv`):
/// the first observation, then per decision the observation, reward (f32 LE), sim_steps and
/// resets (u64 LE) and done (one byte). The determinism test compares the Python
/// environment's walk with this.
#[pyfunction]
fn env_fingerprint(
    py: Python<'_>,
    scenario: PyScenario,
    component: &str,
    episode_steps: u64,
    seed: u64,
    decisions: u64,
) -> PyResult<u64> {
    let component = Component::from_name(component).map_err(err)?;
    py.detach(|| {
        let mut env = Env::with_registry(
            scenario.inner,
            component,
            episode_steps,
            rdw::default_registry(),
        )?;
        let mut h = Fnv::default();
        env.reset(seed)?
            .iter()
            .for_each(|x| h.bytes(&x.to_le_bytes()));
        let n = component.actions() as u64;
        for k in 0..decisions {
            let a: Vec<f32> = (0..n).map(|j| fingerprint_action(k * n + j)).collect();
            let t = env.step_actions(&a)?;
            t.obs.iter().for_each(|x| h.bytes(&x.to_le_bytes()));
            h.bytes(&t.reward.to_le_bytes());
            h.bytes(&t.sim_steps.to_le_bytes());
            h.bytes(&t.resets.to_le_bytes());
            h.bytes(&[t.done as u8]);
            if t.done {
                env.reset(seed + 1 + k)?;
            }
        }
        Ok(h.0)
    })
    .map_err(err)
}

struct Fnv(u64);
impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}
impl Fnv {
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 = (self.0 ^ x as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// `rdw eval --json` for `scenario` with the controller flags (`--controller`, then the
/// parts): the JSON text, by the CLI's own functions (`rdw::set_controller`, `rdw::evaluate`).
#[pyfunction]
#[pyo3(signature = (scenario, controller=None, translation=None, reset=None, curvature=None))]
fn evaluate_json(
    py: Python<'_>,
    scenario: PyScenario,
    controller: Option<String>,
    translation: Option<String>,
    reset: Option<String>,
    curvature: Option<String>,
) -> PyResult<String> {
    py.detach(|| {
        let reg = rdw::default_registry();
        let mut s = scenario.inner;
        rdw::set_controller(
            &reg,
            &mut s,
            controller.as_deref(),
            [
                translation.as_deref(),
                reset.as_deref(),
                curvature.as_deref(),
            ],
        )?;
        rdw::evaluate(&reg, &s).map(|v| v.to_string())
    })
    .map_err(err)
}

fn load_suite(reg: &rdw_core::Registry, path: &Path) -> Result<Suite, Error> {
    Suite::load(path, reg)
}

/// The jobs of a suite run (`rdw suite run [--controllers] [--quick]`): (row, cell,
/// replicate) indices in the suite's order.
#[pyfunction]
#[pyo3(signature = (suite, controllers=None, quick=false, cells=None))]
fn suite_jobs(
    suite: PathBuf,
    controllers: Option<String>,
    quick: bool,
    cells: Option<String>,
) -> PyResult<Vec<(usize, usize, usize)>> {
    let reg = rdw::default_registry();
    let s = load_suite(&reg, &suite).map_err(err)?;
    Ok(
        Plan::new(&reg, &s, controllers.as_deref(), quick, cells.as_deref())
            .map_err(err)?
            .jobs,
    )
}

/// Walks the given jobs (in parallel, GIL released); one results.json run record (JSON text)
/// each. A Ray task calls this with its share of the jobs.
#[pyfunction]
fn suite_walk(
    py: Python<'_>,
    suite: PathBuf,
    jobs: Vec<(usize, usize, usize)>,
) -> PyResult<Vec<String>> {
    py.detach(|| {
        let reg = rdw::default_registry();
        let s = load_suite(&reg, &suite)?;
        for &(r, c, k) in &jobs {
            if r >= s.rows.len() || c >= s.cells.len() || k >= s.cells[c].replicates.len() {
                return Err(Error::invalid(
                    "jobs",
                    format!("({r}, {c}, {k}) is not a run of this suite"),
                ));
            }
        }
        jobs.par_iter()
            .map(|&j| {
                Plan::walk(&reg, &s, j).map(|rec| serde_json::to_string(&rec).expect("serialises"))
            })
            .collect()
    })
    .map_err(err)
}

/// results.json (JSON text) from run records in any order, by `Plan::results` (the suite's
/// statistics); `binary_sha256`, `command` and `wall_seconds` go to its provenance.
#[pyfunction]
#[pyo3(signature = (suite, runs, controllers=None, quick=false, binary_sha256=String::from("unknown"), command=String::new(), wall_seconds=0.0, cells=None))]
#[allow(clippy::too_many_arguments)]
fn suite_results(
    py: Python<'_>,
    suite: PathBuf,
    runs: Vec<String>,
    controllers: Option<String>,
    quick: bool,
    binary_sha256: String,
    command: String,
    wall_seconds: f64,
    cells: Option<String>,
) -> PyResult<String> {
    py.detach(|| {
        let reg = rdw::default_registry();
        let s = load_suite(&reg, &suite)?;
        let plan = Plan::new(&reg, &s, controllers.as_deref(), quick, cells.as_deref())?;
        let runs = runs
            .iter()
            .enumerate()
            .map(|(i, r)| {
                serde_json::from_str::<RunRecord>(r)
                    .map_err(|e| Error::invalid(format!("runs[{i}]"), e.to_string()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let got = runs.len();
        if got != plan.jobs.len() {
            return Err(Error::invalid(
                "runs",
                format!("{got} run(s) for a plan of {}", plan.jobs.len()),
            ));
        }
        let results = plan.results(&s, runs, binary_sha256, command, wall_seconds);
        if results.runs.len() != plan.jobs.len() {
            return Err(Error::invalid(
                "runs",
                "some runs are not this plan's (or repeat one)",
            ));
        }
        Ok(serde_json::to_string(&results).expect("serialises"))
    })
    .map_err(err)
}

/// A trained policy (ONNX in the ML-Agents layout, as `rl:FILE` loads it: `rdw_policy`),
/// for acting on observations from Python: our models and the ones trained elsewhere.
#[pyclass(name = "Policy", module = "rdw", frozen)]
struct PyPolicy {
    inner: rdw_policy::Policy,
}

#[pymethods]
impl PyPolicy {
    /// Loads `path`; `actions` is 1 for a part, 3 for a joint model.
    #[new]
    #[pyo3(signature = (path, actions=1))]
    fn new(path: PathBuf, actions: usize) -> PyResult<Self> {
        if !(1..=3).contains(&actions) {
            return Err(invalid(
                "actions",
                format!("must be 1 (a part) or 3 (joint), got {actions}"),
            ));
        }
        rdw_policy::Policy::load_file(&path, actions)
            .map(|p| PyPolicy { inner: p })
            .map_err(|e| invalid("path", format!("{}: {e}", path.display())))
    }

    /// The part the model was trained for (`rdw.component` metadata), if it names one.
    #[getter]
    fn component(&self) -> Option<String> {
        self.inner.component().map(str::to_string)
    }
    #[getter]
    fn actions(&self) -> usize {
        self.inner.actions()
    }

    /// Deterministic actions for observations of shape (64,) or (n, 64): (k,) or (n, k).
    fn act<'py>(
        &self,
        py: Python<'py>,
        obs: numpy::PyReadonlyArrayDyn<'py, f32>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let v = obs.as_array();
        let (rows, single) = match v.shape() {
            [n] if *n == OBS_SIZE => (1, true),
            [r, n] if *n == OBS_SIZE => (*r, false),
            s => {
                return Err(invalid(
                    "obs",
                    format!("shape {s:?}, (64,) or (n, 64) expected"),
                ));
            }
        };
        let flat: Vec<f32> = v.iter().copied().collect();
        let k = self.inner.actions();
        let out = py
            .detach(|| {
                let mut out = Vec::with_capacity(rows * k);
                for r in flat.chunks(OBS_SIZE) {
                    let o: &[f32; OBS_SIZE] = r.try_into().expect("chunk of OBS_SIZE");
                    out.extend(self.inner.act(o)?);
                }
                Ok::<_, rdw_policy::Error>(out)
            })
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let a = out.into_pyarray(py);
        Ok(if single {
            a.into_any()
        } else {
            a.reshape([rows, k])?.into_any()
        })
    }
}

#[pymodule]
fn _rdw(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_class::<PyVecEnv>()?;
    m.add_class::<PyPolicy>()?;
    m.add_function(wrap_pyfunction!(evaluate_json, m)?)?;
    m.add_function(wrap_pyfunction!(env_fingerprint, m)?)?;
    m.add_function(wrap_pyfunction!(fingerprint_action, m)?)?;
    m.add_function(wrap_pyfunction!(suite_jobs, m)?)?;
    m.add_function(wrap_pyfunction!(suite_walk, m)?)?;
    m.add_function(wrap_pyfunction!(suite_results, m)?)?;
    m.add("OBS_SIZE", OBS_SIZE)?;
    m.add("COUNTS", ["sim_steps", "resets", "episode_resets"])?;
    m.add(
        "STATE",
        [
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
        ],
    )?;
    Ok(())
}
