//! One environment or journey, walked from Python: `evaluate` (as `rdw eval --json`) and
//! the fingerprint of a walk of `rdw_core::Env` that the determinism test compares the
//! vector environment's walk with.

use crate::errors::err;
use crate::scenario::PyScenario;
use pyo3::prelude::*;
use rdw_core::hash::Fnv;
use rdw_core::{Component, Env};

/// Action value `k` of the fingerprint walk (decision d's values are d n .. d n + n - 1 for
/// n values a decision): a fixed sequence in [-1, 1] that Python can write exactly (an
/// integer formula, divided in f64 then rounded to f32).
#[pyfunction]
pub fn fingerprint_action(k: u64) -> f32 {
    (((k * 7919) % 2001) as f64 / 1000.0 - 1.0) as f32
}

/// FNV-1a 64 over the bytes of a walk of `rdw_core::Env` directly (not through `VecEnv`):
/// the first observation, then per decision the observation, reward (f32 LE), sim_steps and
/// resets (u64 LE) and done (one byte). The determinism test compares the Python
/// environment's walk with this.
#[pyfunction]
pub fn env_fingerprint(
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
            h.bytes(&[t.truncated as u8]);
            if t.truncated {
                env.reset(seed + 1 + k)?;
            }
        }
        Ok(h.finish())
    })
    .map_err(err)
}

/// `rdw eval --json` for `scenario` with the controller flags (`--controller`, then the
/// parts): the JSON text, by the CLI's own functions (`rdw::set_controller`, `rdw::evaluate`).
#[pyfunction]
#[pyo3(signature = (scenario, controller=None, translation=None, reset=None, curvature=None))]
pub fn evaluate_json(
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
