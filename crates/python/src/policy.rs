//! `rdw.Policy`: a trained ONNX policy acting on observations from Python.

use crate::errors::invalid;
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use rdw_core::OBS_SIZE;
use std::path::PathBuf;

/// A trained policy (ONNX in the ML-Agents layout, as `rl:FILE` loads it: `rdw_policy`),
/// for acting on observations from Python: our models and the ones trained elsewhere.
#[pyclass(name = "Policy", module = "rdw", frozen)]
pub struct PyPolicy {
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
