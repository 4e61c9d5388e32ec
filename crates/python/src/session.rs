//! `rdw.Session`: the driven core fed head poses from Python (a lab's own pipeline replaying
//! head tracks), built by the C ABI's rule (`rdw_ffi::session::build`: a room file's text, a
//! controller name or `translation,reset,curvature` parts, ONNX bytes, the options), so a
//! track gives here what it gives in C, C# and `rdw replay-session`.

use crate::errors::{err, invalid};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rdw_core::sim::driven::{DecisionKind, HeadPose, ResetPhase};
use rdw_ffi::session::{Build, BuildError, build};

/// A driven session. `update(t, x, z, yaw)` returns the frame as a dict.
#[pyclass(name = "Session", module = "rdw")]
pub struct PySession {
    // A Python object may be shared between threads; the session is one caller's at a time.
    inner: std::sync::Mutex<rdw_core::sim::session::Session>,
}

fn kebab<T: std::fmt::Debug>(v: T) -> String {
    format!("{v:?}").to_lowercase()
}

impl PySession {
    fn session(&self) -> PyResult<std::sync::MutexGuard<'_, rdw_core::sim::session::Session>> {
        self.inner.lock().map_err(|_| {
            pyo3::exceptions::PyRuntimeError::new_err("session: a call on it failed earlier")
        })
    }
}

#[pymethods]
impl PySession {
    /// `room`: a room file's text ("" for the paper's room); `controller`: a name or three
    /// parts; `policy`: ONNX bytes, named `rl:` + `policy_name` in the controller and the log.
    #[new]
    #[pyo3(signature = (room="", controller="heuristic", policy=None, policy_name="policy.onnx", reset_buffer=None, thresholds=None, seed=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        room: &str,
        controller: &str,
        policy: Option<Vec<u8>>,
        policy_name: &str,
        reset_buffer: Option<f32>,
        thresholds: Option<&str>,
        seed: Option<u64>,
    ) -> PyResult<Self> {
        if reset_buffer.is_some_and(|b| b < 0.0) {
            return Err(invalid("reset_buffer", "must be at least 0"));
        }
        let b = Build {
            room,
            controller,
            policy,
            policy_name,
            reset_buffer,
            thresholds,
            seed,
        };
        build(&b)
            .map(|s| PySession {
                inner: std::sync::Mutex::new(s),
            })
            .map_err(|e| match e {
                BuildError::Room(e)
                | BuildError::Controller(e)
                | BuildError::Policy(e)
                | BuildError::Invalid(e) => PyValueError::new_err(e.to_string()),
            })
    }

    /// One head pose (s, m, m, radians in the room frame): the frame as a dict (`decision`,
    /// `reset` as words; the gains; `reset_target`/`reset_turn` or None; `world_rotation`,
    /// `world_x`, `world_z`; `virt_x`, `virt_z`, `virt_heading`).
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: f32,
        z: f32,
        yaw: f32,
    ) -> PyResult<Bound<'py, PyDict>> {
        let f = self
            .session()?
            .update(HeadPose::new(t, x, z, yaw))
            .map_err(err)?;
        let d = PyDict::new(py);
        d.set_item("t", f.t)?;
        d.set_item("decision", f.decision.map(|k: DecisionKind| kebab(k)))?;
        d.set_item(
            "reset",
            match f.reset {
                ResetPhase::None => "none",
                ResetPhase::Due => "due",
                ResetPhase::Turning => "turning",
                ResetPhase::Done => "done",
            },
        )?;
        d.set_item("translation", f.gains.translation)?;
        d.set_item("curvature", f.gains.curvature)?;
        d.set_item("rotation", f.gains.rotation)?;
        d.set_item("reset_target", f.reset_target)?;
        d.set_item("reset_turn", f.reset_turn)?;
        d.set_item("world_rotation", f.transform.rotation)?;
        d.set_item("world_x", f.transform.translation.x)?;
        d.set_item("world_z", f.transform.translation.y)?;
        d.set_item("virt_x", f.virt_pos.x)?;
        d.set_item("virt_z", f.virt_pos.y)?;
        d.set_item("virt_heading", f.virt_heading)?;
        Ok(d)
    }

    /// Re-anchors after a pause without applying the motion since the last update.
    fn resync(&self, t: f64, x: f32, z: f32, yaw: f32) -> PyResult<()> {
        self.session()?
            .resync(HeadPose::new(t, x, z, yaw))
            .map_err(err)
    }

    /// The app's next waypoint (virtual x, z), or None to clear it.
    #[pyo3(signature = (target=None))]
    fn set_target(&self, target: Option<(f32, f32)>) -> PyResult<()> {
        self.session()?
            .set_target(target.map(|(x, z)| rdw_core::Vec2::new(x, z)))
            .map_err(err)
    }

    /// The counters: resets by cause, decisions, distances.
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.session()?;
        let c = s.driven.counts();
        let d = PyDict::new(py);
        d.set_item("resets", c.resets)?;
        d.set_item("resets_wall", c.resets_wall)?;
        d.set_item("resets_obstacle", c.resets_obstacle)?;
        d.set_item("resets_inside", c.resets_inside)?;
        d.set_item("fallbacks", c.fallbacks)?;
        d.set_item("walks", c.walks)?;
        d.set_item("turn_ticks", c.turn_ticks)?;
        d.set_item("physical_m", c.physical_m)?;
        d.set_item("virtual_m", c.virtual_m)?;
        Ok(d)
    }

    /// The session log (`rdw-session/1`), JSON or CSV: what `rdw replay-session` checks.
    #[pyo3(signature = (json=true))]
    fn log(&self, json: bool) -> PyResult<String> {
        self.session()?.log_text(json).map_err(err)
    }
}
