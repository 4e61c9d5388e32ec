//! `rdw suite report results.json`: LEADERBOARD.md, the charts and leaderboard.json again,
//! without walking, from a result that is whole and true to its runs
//! (`files::checked_results`).

use super::files::checked_results;
use super::leaderboard::{OUTPUTS, chart_names, check_stale_charts, remove_stale, stage_report};
use crate::output::{self, io_err};
use clap::Args;
use rdw_core::{Error, Registry};
use std::path::PathBuf;

/// The flags of `rdw suite report`.
#[derive(Args)]
pub struct ReportArgs {
    /// The results.json to report.
    results: PathBuf,
    /// The suite file it was run on (default: the path the result names).
    #[arg(long)]
    suite: Option<PathBuf>,
    /// Output folder for LEADERBOARD.md, the charts and leaderboard.json.
    #[arg(long)]
    out: PathBuf,
    /// Replace those files if they exist.
    #[arg(long)]
    overwrite: bool,
}

/// `rdw suite report`: the report files of a results.json, without walking.
pub fn report(reg: &Registry, a: &ReportArgs) -> Result<(), Error> {
    let (r, suite, plan) = checked_results(reg, &a.results, a.suite.as_deref())?;
    let ids = plan.cells;
    output::create_dir("out", &a.out)?;
    let charts = chart_names(&suite, &ids);
    // The result and its suite file are never replaced, --overwrite or not.
    let mut inputs = rdw_io::Inputs::new();
    inputs.add("(the results file)", &a.results);
    inputs.add("(the suite file)", &suite.path);
    for f in OUTPUTS[1..]
        .iter()
        .map(|s| s.to_string())
        .chain(charts.clone())
    {
        rdw_io::check_output(&a.out.join(f), a.overwrite, &inputs).map_err(io_err("out"))?;
    }
    let stale = check_stale_charts(&a.out, &charts, a.overwrite)?;
    let mut set = rdw_io::OutputSet::new();
    stage_report(&mut set, &a.out, &suite, &r)?;
    set.commit().map_err(io_err("out"))?;
    remove_stale(&stale)?;
    rdw_io::errln!("wrote {}", a.out.join("LEADERBOARD.md").display())?;
    Ok(())
}
