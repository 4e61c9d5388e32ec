//! `rdw suite verify results.json`: re-walks the runs of a submitted result with this build
//! and says whether every number reproduces, so a leaderboard entry can be trusted. The suite
//! file must be the one the result names (its SHA-256 is checked); a user's own controller
//! comes in through the registry (a crate calling `rdw::run` with its registry) or as the
//! `rl:FILE` it was run with.

use crate::experiment::bar;
use crate::suite::Suite;
use crate::suite_run::{Results, walk};
use clap::Args;
use rayon::prelude::*;
use rdw_core::{Error, Registry};
use std::path::{Path, PathBuf};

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
    let text = std::fs::read_to_string(&a.results).map_err(|e| {
        Error::invalid(
            "results",
            format!("cannot read {}: {e}", a.results.display()),
        )
    })?;
    let r: Results = serde_json::from_str(&text)
        .map_err(|e| Error::invalid("results", format!("{}: {e}", a.results.display())))?;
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
                    "{} / {} / {}: resets {} here, {} in the result",
                    want.controller,
                    want.cell,
                    want.replicate,
                    g.metrics.resets,
                    want.metrics.resets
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
        println!(
            "all {} checked runs reproduce exactly ({} runs in the result; suite {}, binary {} there, {} here)",
            jobs.len(),
            r.runs.len(),
            r.provenance.suite_version,
            &r.provenance.binary_sha256[..12.min(r.provenance.binary_sha256.len())],
            &crate::suite_run::binary_sha256()[..12]
        );
        Ok(())
    } else {
        for m in &mismatches {
            eprintln!("differs: {m}");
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

/// The suite file a result was run on (`over`, or the path it names), refused unless its
/// SHA-256 is the one the result records.
pub(crate) fn suite_of(reg: &Registry, r: &Results, over: Option<&Path>) -> Result<Suite, Error> {
    let path = over.map_or_else(
        || PathBuf::from(&r.provenance.suite_file),
        Path::to_path_buf,
    );
    let suite = Suite::load(&path, reg)?;
    if suite.sha256 != r.provenance.suite_sha256 {
        return Err(Error::invalid(
            "suite",
            format!(
                "{} (SHA-256 {}) is not the suite file the result was run on ({}, version {})",
                path.display(),
                &suite.sha256[..16],
                &r.provenance.suite_sha256[..16.min(r.provenance.suite_sha256.len())],
                r.provenance.suite_version
            ),
        ));
    }
    Ok(suite)
}
