//! `rdw`: evaluate redirected-walking controllers and reproduce the paper's experiments. The
//! command line is a library: `rdw::run(registry)` gives a crate of your own `rdw eval`, the
//! experiments and `rdw list` with its own controllers registered (`default_registry()`
//! first, then `register_*`).
//!
//! This file is the dispatcher only: the commands are `eval`, `experiment/`, `suite/`,
//! `rooms` and `session` (`rdw session`, `rdw replay-session`);
//! what they share (`scenario_args`, `load`, `output`, `plot`, `progress`, `registry`) sits below
//! them and imports no command.

mod eval;
mod experiment;
mod load;
mod output;
mod plot;
mod progress;
mod registry;
mod rooms;
mod scenario_args;
mod session;
/// `rdw suite`, and the suite's rules from `rdw-suite` (shared with the page and Python),
/// re-exported here.
pub mod suite;
pub use rdw_suite::stats;

pub use eval::{crowd_json, eval_json, evaluate, set_controller, set_users};
pub use registry::{default_registry, registry_help};
pub use scenario_args::ScenarioArgs;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use rdw_core::Registry;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "rdw",
    version,
    about = "Redirected-walking controllers: evaluate, compare, reproduce (Chang et al. 2021)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// The arguments are parsed once per process: their size does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// Walk one journey and print its resets, distances and gain statistics.
    Eval(eval::EvalArgs),
    /// Reproduce an experiment of the paper: tables, CSV and plots in --out.
    Experiment(experiment::ExperimentArgs),
    /// The benchmark suite: every controller over the frozen cells, with intervals and a leaderboard.
    Suite(suite::SuiteArgs),
    /// Rooms drawn from a seed (the suite's held-out family), written as room files.
    Rooms(rooms::RoomsArgs),
    /// A head track (or the simulated person) through a driven session, written as its log.
    Session(session::SessionArgs),
    /// A session log's track through a new session: exit 2 naming the first frame that differs.
    ReplaySession(session::ReplayArgs),
    /// List the registered controllers, parts, presets and paths, with their citations.
    List,
}

/// The whole command line with `registry`: parses the arguments, runs, returns the exit code
/// (2 for bad input, with a one-line message naming the field; 0 when the reader of stdout
/// went away, as `rdw list | head -1` does). Everything it prints goes through
/// `rdw_io::console`, so a full or closed stdout is an error, never a panic.
pub fn run(registry: Registry) -> ExitCode {
    let help = registry_help(&registry);
    let cmd = Cli::command().mut_subcommand("eval", |c| c.after_long_help(help.clone()));
    let parsed = rdw_io::console::parse(cmd)
        .and_then(|m| Cli::from_arg_matches(&m).map_err(rdw_io::console::clap_exit));
    let cli = match parsed {
        Ok(c) => c,
        Err(code) => return ExitCode::from(code),
    };
    let r = match &cli.command {
        Command::Eval(a) => eval::eval(&registry, a),
        Command::Experiment(a) => experiment::run(&registry, a),
        Command::Suite(a) => suite::run(&registry, a),
        Command::Rooms(a) => rooms::run(a),
        Command::Session(a) => session::session(&registry, a),
        Command::ReplaySession(a) => session::replay_session(&registry, a),
        Command::List => rdw_io::console::out(&help).map_err(Into::into),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => ExitCode::from(rdw_io::console::fail(&e, 2)),
    }
}
