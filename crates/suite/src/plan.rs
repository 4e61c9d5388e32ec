//! The runs one invocation selects: rows (`--controllers`), cells (`--quick`, `--cells`) and
//! every (row, cell, replicate) in the suite's order, walked one at a time and gathered into
//! results.json in that order whatever order they finished in. `rdw suite run` (rayon), the
//! page's "rank for my room" (one worker per core) and the Python package (in process or as
//! Ray tasks) all walk a `Plan`.

use crate::run::{RunRecord, walk};
use crate::{Results, Suite};
use rdw_core::{Error, Registry};
use std::collections::HashMap;

/// A job: (row, cell, replicate) indices into the suite.
pub type Job = (usize, usize, usize);

#[derive(Clone, Debug)]
pub struct Plan {
    pub rows: Vec<usize>,
    pub cells: Vec<usize>,
    pub quick: bool,
    pub jobs: Vec<Job>,
}

impl Plan {
    /// Selects rows (`controllers`: names and @groups; the baseline always runs) and cells
    /// (`quick`: the file's subset; `cells`: ids, comma separated). Every row must build here
    /// (an rl: file that is missing fails now, not after an hour).
    pub fn new(
        reg: &Registry,
        suite: &Suite,
        controllers: Option<&str>,
        quick: bool,
        cells: Option<&str>,
    ) -> Result<Plan, Error> {
        let rows = suite.select_rows(controllers)?;
        let mut picked = suite.select_cells(quick);
        if let Some(list) = cells {
            let want: Vec<&str> = list
                .split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .collect();
            for w in &want {
                if !picked.iter().any(|&c| suite.cells[c].id == *w) {
                    return Err(Error::invalid(
                        "cells",
                        format!(
                            "'{w}' is not a cell of the suite{}",
                            if quick { " in --quick" } else { "" }
                        ),
                    ));
                }
            }
            picked.retain(|&c| want.contains(&suite.cells[c].id.as_str()));
        }
        for &r in &rows {
            reg.controller(&suite.rows[r].1).map_err(|e| {
                Error::invalid(
                    format!("controllers.{}", suite.rows[r].0.name),
                    e.to_string(),
                )
            })?;
        }
        let mut plan = Plan {
            rows: Vec::new(),
            cells: picked,
            quick,
            jobs: Vec::new(),
        };
        for r in rows {
            plan.add_row(suite, r);
        }
        Ok(plan)
    }

    /// Adds row `r` with its runs: every replicate of every selected cell, in the suite's
    /// order (the pairing the statistics rely on). The page's "your controller" row is
    /// added so, after the rows the registry builds.
    pub fn add_row(&mut self, suite: &Suite, r: usize) {
        self.rows.push(r);
        for &c in &self.cells {
            for k in suite.replicates(c, self.quick) {
                self.jobs.push((r, c, k));
            }
        }
    }

    /// The journal key of a job: (row name, cell id, replicate id), as `RunRecord::key`.
    pub fn key(suite: &Suite, (r, c, k): Job) -> (String, String, String) {
        (
            suite.rows[r].0.name.clone(),
            suite.cells[c].id.clone(),
            suite.cells[c].replicates[k].id.clone(),
        )
    }

    /// Walks one job; an error names the run.
    pub fn walk(reg: &Registry, suite: &Suite, (r, c, k): Job) -> Result<RunRecord, Error> {
        walk(reg, suite, r, c, k).map_err(|e| {
            Error::invalid(
                format!(
                    "run {} {} {}",
                    suite.rows[r].0.name, suite.cells[c].id, suite.cells[c].replicates[k].id
                ),
                e.to_string(),
            )
        })
    }

    /// results.json from completed runs in any order: only this plan's runs (a quick run
    /// after a full one reports the quick subset), in the suite's order, then the statistics.
    pub fn results(
        &self,
        suite: &Suite,
        done: Vec<RunRecord>,
        binary_sha256: String,
        command: String,
        secs: f64,
    ) -> Results {
        let want: HashMap<(String, String, String), usize> = self
            .jobs
            .iter()
            .enumerate()
            .map(|(i, &j)| (Plan::key(suite, j), i))
            .collect();
        let mut runs: Vec<(usize, RunRecord)> = done
            .into_iter()
            .filter_map(|r| want.get(&r.key()).map(|&i| (i, r)))
            .collect();
        runs.sort_by_key(|(i, _)| *i);
        runs.dedup_by_key(|(i, _)| *i);
        let runs = runs.into_iter().map(|(_, r)| r).collect();
        Results::build(
            suite,
            &self.rows,
            &self.cells,
            runs,
            binary_sha256,
            command,
            secs,
        )
    }
}
