//! `rdw.Scenario`: the CLI's `--scenario` file and flags as keywords.

use crate::errors::{count, err, invalid};
use pyo3::prelude::*;
use rdw::ScenarioArgs;
use std::path::PathBuf;

/// A scenario: the CLI's `--scenario` file and flags, resolved by the CLI's own rules
/// (`rdw::ScenarioArgs::resolve`: a keyword overrides the file, which overrides the paper's
/// defaults).
#[pyclass(name = "Scenario", module = "rdw", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyScenario {
    /// The resolved scenario.
    pub inner: rdw_core::Scenario,
}

#[pymethods]
impl PyScenario {
    #[new]
    #[pyo3(signature = (scenario_file=None, *, room=None, room_file=None, obstacles=None,
        obstacle_size=None, reset_buffer=None, path=None, steps=None, distance=None, seed=None,
        start=None, r#virtual=None, turn_speed=None, users=None))]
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
        users: Option<i128>,
    ) -> PyResult<Self> {
        if room.is_some() && room_file.is_some() {
            return Err(invalid("room_file", "give room or room_file, not both"));
        }
        let args = ScenarioArgs {
            scenario: scenario_file,
            room,
            room_file,
            openrdw2: None,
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
        let mut inner = args.resolve().map_err(err)?;
        if let Some(n) = count("users", users)? {
            // `rdw eval --users N`'s rule.
            rdw::set_users(&mut inner, usize::try_from(n).unwrap_or(usize::MAX)).map_err(err)?;
        }
        // Checked now (room, obstacles, path, buffer; a crowd's users, rooms and moving
        // obstacles), not at the first step.
        let reg = rdw::default_registry();
        if inner.is_crowd() {
            reg.crowd(&inner).map(|_| ()).map_err(err)?;
        } else {
            reg.sim(&inner).map(|_| ()).map_err(err)?;
        }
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
    /// The number of users (1 unless a crowd: `users`, `[crowd] count` or `[[users]]`).
    #[getter]
    fn users(&self) -> usize {
        self.inner.user_count()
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
