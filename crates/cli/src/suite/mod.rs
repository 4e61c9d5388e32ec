//! `rdw suite`, the benchmark's shell: `run` walks rows x cells x replicates over the cores
//! with a journal to resume from, `compare` tests two results against each other, `verify`
//! re-walks a results.json, `report` renders one again. This file dispatches; the commands
//! share `leaderboard` (LEADERBOARD.md and the charts) and `files` (results.json, the suite
//! file it names, this binary's hash), which import no command.
//!
//! The suite's rules themselves are `rdw-suite`'s, re-exported here (`rdw::suite::Suite`,
//! `Plan`, `RunRecord`, ...) for the Python package.

pub use rdw_suite::*;

mod compare;
mod files;
mod leaderboard;
mod report;
// Shadows `rdw_suite::run` (the run's rules) in this module: here `run` is the command.
#[allow(hidden_glob_reexports)]
mod run;
mod verify;

use clap::{Args, Subcommand};
use rdw_core::{Error, Registry};

/// The subcommands of `rdw suite`.
#[derive(Subcommand)]
pub(crate) enum SuiteCommand {
    /// Run every row of the suite over every cell (or the quick subset); resumable.
    Run(run::RunArgs),
    /// Which differences between two results.json are significant (paired by replicate).
    Compare(compare::CompareArgs),
    /// Re-walk the runs of a results.json with this build: does every number reproduce?
    Verify(verify::VerifyArgs),
    /// Write LEADERBOARD.md, the charts and leaderboard.json again from a results.json.
    Report(report::ReportArgs),
}

/// The flags of `rdw suite`.
#[derive(Args)]
pub(crate) struct SuiteArgs {
    #[command(subcommand)]
    command: SuiteCommand,
}

/// `rdw suite ...`: runs the subcommand.
pub(crate) fn run(reg: &Registry, a: &SuiteArgs) -> Result<(), Error> {
    match &a.command {
        SuiteCommand::Run(r) => run::run(reg, r),
        SuiteCommand::Compare(c) => compare::compare(reg, c),
        SuiteCommand::Verify(v) => verify::verify(reg, v),
        SuiteCommand::Report(r) => report::report(reg, r),
    }
}
