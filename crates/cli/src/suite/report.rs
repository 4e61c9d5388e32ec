//! `rdw suite report results.json`: LEADERBOARD.md, the charts and leaderboard.json again,
//! without walking.

use super::files::{read_results, suite_of};
use super::leaderboard::{OUTPUTS, chart_names, stage_report};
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
    let r = read_results(&a.results)?;
    let suite = suite_of(reg, &r, a.suite.as_deref())?;
    let ids: Vec<usize> = r
        .cells
        .iter()
        .map(|c| {
            suite
                .cells
                .iter()
                .position(|x| x.id == c.id)
                .ok_or_else(|| {
                    Error::invalid("results", format!("cell {} is not in the suite", c.id))
                })
        })
        .collect::<Result<_, _>>()?;
    output::create_dir("out", &a.out)?;
    for f in OUTPUTS[1..]
        .iter()
        .map(|s| s.to_string())
        .chain(chart_names(&suite, &ids))
    {
        rdw_io::check_writable(&a.out.join(f), a.overwrite).map_err(io_err("out"))?;
    }
    let mut set = rdw_io::OutputSet::new();
    stage_report(&mut set, &a.out, &suite, &r)?;
    set.commit().map_err(io_err("out"))?;
    rdw_io::errln!("wrote {}", a.out.join("LEADERBOARD.md").display())?;
    Ok(())
}
