//! The benchmark suite from Python (`rdw.suite`, its Ray runner): the plan's jobs, walking
//! a share of them, and results.json from the records, all by `rdw-suite`'s own rules.

use crate::errors::err;
use pyo3::prelude::*;
use rayon::prelude::*;
use rdw::suite::{Plan, RunRecord, Suite};
use rdw_core::Error;
use std::path::{Path, PathBuf};

fn load_suite(reg: &rdw_core::Registry, path: &Path) -> Result<Suite, Error> {
    Suite::load(path, reg)
}

/// The jobs of a suite run (`rdw suite run [--controllers] [--quick]`): (row, cell,
/// replicate) indices in the suite's order.
#[pyfunction]
#[pyo3(signature = (suite, controllers=None, quick=false, cells=None))]
pub fn suite_jobs(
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
pub fn suite_walk(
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
pub fn suite_results(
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
