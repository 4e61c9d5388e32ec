//! `rdw.CrowdEnv`: several users of one crowd, one action each per step
//! (`rdw_core::rl::crowd_env::CrowdEnv`: parameter sharing, the single-user environment's
//! observation and reward per user); the walking runs with the GIL released and returns
//! numpy arrays. `rdw.parallel_env` (PettingZoo) wraps it.

use crate::errors::{count, err, invalid};
use crate::scenario::PyScenario;
use numpy::{IntoPyArray, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use rdw_core::OBS_SIZE;
use rdw_core::rl::crowd_env::CrowdEnv;
use std::sync::Mutex;

/// The crowd environment of the curvature part: one observation, reward and flags per user.
#[pyclass(name = "CrowdEnv", module = "rdw")]
pub struct PyCrowdEnv {
    env: Mutex<CrowdEnv>,
    users: usize,
}

/// `state` columns per user, the Gymnasium environment's (`vec_env::STATE_NAMES`: physical
/// and virtual metres this episode, g_T and g_C of the last step, physical x, z, heading,
/// virtual x, z, heading), then the resets this episode.
pub const CROWD_STATE_NAMES: [&str; 11] = {
    let mut out = ["episode_resets"; 11];
    let mut i = 0;
    while i < crate::vec_env::STATE_NAMES.len() {
        out[i] = crate::vec_env::STATE_NAMES[i];
        i += 1;
    }
    out
};

fn state(env: &CrowdEnv) -> Vec<f64> {
    let mut out = Vec::with_capacity(env.users() * CROWD_STATE_NAMES.len());
    for s in env.crowd().users() {
        out.extend_from_slice(&crate::vec_env::state_of(s));
        out.push(s.metrics().resets as f64);
    }
    out
}

#[pymethods]
impl PyCrowdEnv {
    #[new]
    #[pyo3(signature = (scenario, episode_steps, delta_penalty=rdw_core::rl::DELTA_PENALTY))]
    fn new(scenario: PyScenario, episode_steps: i128, delta_penalty: f32) -> PyResult<Self> {
        let steps = count("episode_steps", Some(episode_steps))?.unwrap_or(0);
        let env = CrowdEnv::with_registry(scenario.inner, steps, rdw::default_registry())
            .and_then(|e| e.with_delta_penalty(delta_penalty))
            .map_err(err)?;
        Ok(PyCrowdEnv {
            users: env.users(),
            env: Mutex::new(env),
        })
    }

    /// The number of users (agents).
    #[getter]
    fn users(&self) -> usize {
        self.users
    }

    /// Starts an episode with `seed`; returns (obs (users, 64), state (users, 11)).
    fn reset<'py>(&self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let mut env = self.lock()?;
        let env: &mut CrowdEnv = &mut env;
        let (obs, st) = py
            .detach(|| env.reset(seed).map(|o| (o, state(env))))
            .map_err(err)?;
        let n = self.users;
        let flat: Vec<f32> = obs.iter().flatten().copied().collect();
        (
            flat.into_pyarray(py).reshape([n, OBS_SIZE])?,
            st.into_pyarray(py).reshape([n, CROWD_STATE_NAMES.len()])?,
        )
            .into_pyobject(py)
    }

    /// One crowd cycle with one action per user (in [-1, 1], clipped); returns (obs (users,
    /// 64), reward, terminated, truncated, resets (each (users,)), state (users, 11)).
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let a = actions
            .as_slice()
            .map_err(|e| invalid("actions", e))?
            .to_vec();
        if a.len() != self.users {
            return Err(invalid(
                "actions",
                format!("expected {} value(s), got {}", self.users, a.len()),
            ));
        }
        if let Some(i) = a.iter().position(|x| !x.is_finite()) {
            return Err(invalid("actions", format!("entry {i} is {}", a[i])));
        }
        let mut env = self.lock()?;
        let env: &mut CrowdEnv = &mut env;
        let (ts, st) = py
            .detach(|| env.step(&a).map(|t| (t, state(env))))
            .map_err(err)?;
        let n = self.users;
        let obs: Vec<f32> = ts.iter().flat_map(|t| t.obs).collect();
        let reward: Vec<f32> = ts.iter().map(|t| t.reward).collect();
        let term: Vec<bool> = ts.iter().map(|t| t.terminated).collect();
        let trunc: Vec<bool> = ts.iter().map(|t| t.truncated).collect();
        let resets: Vec<u64> = ts.iter().map(|t| t.resets).collect();
        (
            obs.into_pyarray(py).reshape([n, OBS_SIZE])?,
            reward.into_pyarray(py),
            term.into_pyarray(py),
            trunc.into_pyarray(py),
            resets.into_pyarray(py),
            st.into_pyarray(py).reshape([n, CROWD_STATE_NAMES.len()])?,
        )
            .into_pyobject(py)
    }

    /// The crowd's figures so far as JSON (`CrowdSummary`: resets by cause, per user per 100
    /// virtual m, fairness).
    fn summary_json(&self) -> PyResult<String> {
        let env = self.lock()?;
        serde_json::to_string(&env.summary()).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }
}

impl PyCrowdEnv {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, CrowdEnv>> {
        self.env.lock().map_err(|_| {
            PyRuntimeError::new_err("CrowdEnv: an earlier call panicked; make a new one")
        })
    }
}
