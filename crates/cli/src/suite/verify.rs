//! `rdw suite verify results.json`: checks a submitted result with this build, so a
//! leaderboard entry can be trusted. The file must be whole and true to its runs
//! (`files::checked_results`: its suite file by SHA-256, its runs exactly its plan's, every
//! statistic recomputed bit for bit), its model files and recorded walks the ones it records
//! (by SHA-256, naming the row or path), and every checked run must walk again to the same
//! record. A user's own controller comes in through the registry (a crate calling `rdw::run`
//! with its registry) or as the `rl:FILE` it was run with.

use super::files::{binary_sha256, checked_results, short};
use crate::progress::bar;
use clap::Args;
use rayon::prelude::*;
use rdw_core::{Error, Registry};
use rdw_suite::{METRICS_V4_CROWD, RunRecord, walk};
use std::path::PathBuf;

/// The flags of `rdw suite verify`.
#[derive(Args)]
pub struct VerifyArgs {
    /// The results.json to check.
    results: PathBuf,
    /// The suite file it was run on (default: the path the result names).
    #[arg(long)]
    suite: Option<PathBuf>,
    /// Walk again only this many runs, spread evenly over the result (default: every run);
    /// the plan, the statistics and the input hashes are checked in full either way.
    #[arg(long)]
    sample: Option<usize>,
}

/// The first field where two records of one run differ, with both values in full.
fn difference(here: &RunRecord, there: &RunRecord) -> String {
    let name = format!(
        "{} / {} / {}",
        there.controller, there.cell, there.replicate
    );
    if here.seed != there.seed {
        return format!(
            "{name}: seed {} here, {} in the result",
            here.seed, there.seed
        );
    }
    let fields = ["steps", "virtual_m", "resets"]
        .into_iter()
        .chain(METRICS_V4_CROWD.iter().map(|m| m.0));
    for f in fields {
        let (a, b) = (here.metrics.get(f), there.metrics.get(f));
        // Compared by bits: the shortest text that reads back exactly.
        if format!("{a:?}") != format!("{b:?}") {
            let show = |v: Option<f64>| v.map_or_else(|| "none".to_string(), |x| format!("{x}"));
            return format!("{name}: {f} {} here, {} in the result", show(a), show(b));
        }
    }
    format!("{name}: the records differ")
}

/// Checks the result; an error (exit 2) naming the first thing that differs.
pub fn verify(reg: &Registry, a: &VerifyArgs) -> Result<(), Error> {
    if a.sample == Some(0) {
        return Err(Error::invalid("sample", "must be at least 1"));
    }
    let (r, suite, plan) = checked_results(reg, &a.results, a.suite.as_deref())?;
    // The inputs the numbers depend on besides the suite and the binary.
    let now = suite.input_hashes(reg, &plan.rows, &plan.cells)?;
    if !plan.check_inputs(&r, &now)? {
        rdw_io::errln!(
            "note: the result records no hashes of its model files or walks (written before they were recorded); the re-walk checks them"
        )?;
    }
    let mut jobs: Vec<(usize, rdw_suite::Job)> = plan.jobs.iter().copied().enumerate().collect();
    if let Some(n) = a.sample
        && n < jobs.len()
    {
        let step = jobs.len() as f64 / n as f64;
        jobs = (0..n).map(|i| jobs[(i as f64 * step) as usize]).collect();
    }
    let b = bar(jobs.len() as u64, "verifying");
    let mismatches: Vec<String> = jobs
        .par_iter()
        .map(|&(k, (row, cell, rep))| {
            let got = walk(reg, &suite, row, cell, rep);
            b.inc(1);
            let want = &r.runs[k];
            match got {
                Ok(g) if &g == want => None,
                Ok(g) => Some(difference(&g, want)),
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
            "all {} checked runs reproduce exactly, and every statistic of the {} runs recomputes bit for bit (suite {}, binary {} there, {} here)",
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
