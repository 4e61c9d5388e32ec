//! `rdw suite verify results.json`: re-walks the runs of a submitted result with this build
//! and says whether every number reproduces, so a leaderboard entry can be trusted. The suite
//! file must be the one the result names (its SHA-256 is checked); a user's own controller
//! comes in through the registry (a crate calling `rdw::run` with its registry) or as the
//! `rl:FILE` it was run with.

use super::files::{binary_sha256, read_results, short, suite_of};
use crate::progress::bar;
use clap::Args;
use rayon::prelude::*;
use rdw_core::{Error, Registry};
use rdw_suite::walk;
use std::path::PathBuf;

/// The flags of `rdw suite verify`.
#[derive(Args)]
pub struct VerifyArgs {
    /// The results.json to check.
    results: PathBuf,
    /// The suite file it was run on (default: the path the result names).
    #[arg(long)]
    suite: Option<PathBuf>,
    /// Check only this many runs, spread evenly over the result (default: every run).
    #[arg(long)]
    sample: Option<usize>,
}

/// Re-walks the runs; an error (exit 2) naming the first differing run if any differs.
pub fn verify(reg: &Registry, a: &VerifyArgs) -> Result<(), Error> {
    let r = read_results(&a.results)?;
    let suite = suite_of(reg, &r, a.suite.as_deref())?;
    if a.sample == Some(0) {
        return Err(Error::invalid("sample", "must be at least 1"));
    }
    // Each run's (row, cell, replicate) indices, found by name.
    let mut jobs = Vec::new();
    for (k, run) in r.runs.iter().enumerate() {
        let row = suite
            .rows
            .iter()
            .position(|(row, _)| row.name == run.controller);
        let cell = suite.cells.iter().position(|c| c.id == run.cell);
        let (Some(row), Some(cell)) = (row, cell) else {
            return Err(Error::invalid(
                "results",
                format!(
                    "run {k} ({}, {}) names a row or cell the suite file does not have",
                    run.controller, run.cell
                ),
            ));
        };
        let Some(rep) = suite.cells[cell]
            .replicates
            .iter()
            .position(|x| x.id == run.replicate)
        else {
            return Err(Error::invalid(
                "results",
                format!(
                    "run {k}: replicate '{}' is not in cell {}",
                    run.replicate, run.cell
                ),
            ));
        };
        jobs.push((k, row, cell, rep));
    }
    if let Some(n) = a.sample
        && n < jobs.len()
    {
        let step = jobs.len() as f64 / n as f64;
        jobs = (0..n).map(|i| jobs[(i as f64 * step) as usize]).collect();
    }
    let b = bar(jobs.len() as u64, "verifying");
    let mismatches: Vec<String> = jobs
        .par_iter()
        .map(|&(k, row, cell, rep)| {
            let got = walk(reg, &suite, row, cell, rep);
            b.inc(1);
            let want = &r.runs[k];
            match got {
                Ok(g) if &g == want => None,
                Ok(g) => Some(format!(
                    "{} / {} / {}: {}",
                    want.controller,
                    want.cell,
                    want.replicate,
                    first_difference(&g, want)
                )),
                Err(e) => Some(format!(
                    "{} / {} / {}: {e}",
                    want.controller, want.cell, want.replicate
                )),
            }
        })
        .flatten()
        .collect();
    b.finish_and_clear();
    if mismatches.is_empty() {
        rdw_io::outln!(
            "all {} checked runs reproduce exactly ({} runs in the result; suite {}, binary {} there, {} here)",
            jobs.len(),
            r.runs.len(),
            r.provenance.suite_version,
            short(&r.provenance.binary_sha256, 12),
            short(&binary_sha256(), 12)
        )?;
        Ok(())
    } else {
        for m in &mismatches {
            rdw_io::errln!("differs: {m}")?;
        }
        Err(Error::invalid(
            "results",
            format!(
                "{} of {} checked runs do not reproduce (first: {})",
                mismatches.len(),
                jobs.len(),
                mismatches[0]
            ),
        ))
    }
}

/// The first field where two records of one run differ, as `FIELD HERE here, THERE in the
/// result`, each number as JSON writes it (the shortest text that reads back to the same
/// f64), so two values that print alike in a table still show their difference.
fn first_difference(here: &rdw_suite::RunRecord, there: &rdw_suite::RunRecord) -> String {
    let flat = |r: &rdw_suite::RunRecord| {
        let v = serde_json::to_value(r).unwrap_or_default();
        let mut fields = vec![("seed".to_string(), v["seed"].clone())];
        if let Some(m) = v["metrics"].as_object() {
            fields.extend(m.iter().map(|(k, x)| (k.clone(), x.clone())));
        }
        fields
    };
    let (a, b) = (flat(here), flat(there));
    a.iter()
        .zip(&b)
        .find(|(x, y)| x != y)
        .map(|((k, x), (_, y))| format!("{k} {x} here, {y} in the result"))
        .unwrap_or_else(|| "the records differ".into())
}
