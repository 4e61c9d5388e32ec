//! `rdw`: evaluate redirected-walking controllers and reproduce the paper's experiments. The
//! command line is a library: `rdw::run(registry)` gives a crate of your own `rdw eval`, the
//! experiments and `rdw list` with its own controllers registered (`default_registry()`
//! first, then `register_*`).

mod experiment;
mod field;
mod load;
mod plot;
mod sims;
/// The suite's rules live in `rdw-suite` (shared with the page and Python).
pub use rdw_suite as suite;
pub use rdw_suite::stats;
mod suite_report;
pub mod suite_run;
mod suite_verify;

use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand};
use rdw_core::{Error, Registry, Scenario, Slot, Summary, TraceRecorder, TraceRow};
use std::path::PathBuf;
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
    Eval(EvalArgs),
    /// Reproduce an experiment of the paper: tables, CSV and plots in --out.
    Experiment(experiment::ExperimentArgs),
    /// The benchmark suite: every controller over the frozen cells, with intervals and a leaderboard.
    Suite(suite_run::SuiteArgs),
    /// List the registered controllers, parts, presets and paths, with their citations.
    List,
}

/// The scenario flags shared by `eval` and the experiments. Every flag overrides the
/// `--scenario` file, which overrides the paper's defaults.
#[derive(Args, Clone, Default)]
pub struct ScenarioArgs {
    /// A TOML scenario file (room, obstacles, path, steps, seed, start, controller).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Room: WxH in metres (e.g. 15x15), or a preset: square, L, T, cross, user-study.
    #[arg(long)]
    pub room: Option<String>,
    /// A room file: TOML with a [room] table (shape/width/depth/size/polygon) and optional [[obstacles.fixed]].
    #[arg(long, conflicts_with = "room")]
    pub room_file: Option<PathBuf>,
    /// Number of random square obstacles, re-placed every 1,000 steps.
    #[arg(long, allow_negative_numbers = true)]
    pub obstacles: Option<usize>,
    /// Side of the random obstacles, metres.
    #[arg(long, allow_negative_numbers = true)]
    pub obstacle_size: Option<f32>,
    /// Reset when the next step would come closer than this to a wall or obstacle, metres.
    #[arg(long, allow_negative_numbers = true)]
    pub reset_buffer: Option<f32>,
    /// Virtual path: office, exploration-small, exploration-large, long-walk, random, straight, or replay:FILE_OR_DIR.
    #[arg(long)]
    pub path: Option<String>,
    /// Steps of 0.1 m (1,000,000 = 99.25 km on the paper's preset, where the last bit of
    /// each leg is shorter).
    #[arg(long, allow_negative_numbers = true)]
    pub steps: Option<u64>,
    /// Stop after this many physical kilometres instead of a number of steps (the page's rule).
    #[arg(long, conflicts_with = "steps", allow_negative_numbers = true)]
    pub distance: Option<f64>,
    /// Random seed (path and obstacles).
    #[arg(long, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// Start pose X,Z,HEADING_DEG (heading counter-clockwise from +x).
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Virtual world: open (the paper's plane), furnished, offices, maze, or a room file
    /// (the --room-file schema) drawn as the virtual layout. In a layout the path follows its
    /// navigation graph.
    #[arg(long = "virtual")]
    pub virtual_world: Option<String>,
    /// Turn in place toward each new target at this many degrees per second (OpenRDW's walker:
    /// 90) instead of instantly, with the controller's rotation gain; resets take time too.
    #[arg(long, allow_negative_numbers = true)]
    pub turn_speed: Option<f32>,
}

#[derive(Args)]
struct EvalArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Controller: a preset (heuristic = (ACTG, T2F, S2C); none = no gains with 2:1 resets), a registered redirector, or rl:FILE (a joint model setting all three parts); see `rdw list`.
    #[arg(long)]
    controller: Option<String>,
    /// Translation gain: a registered part (none, ctg, actg, apf; see `rdw list`), or rl:FILE (an ONNX policy).
    #[arg(long)]
    translation: Option<String>,
    /// Reset policy: a registered part (2to1, t2c, corner, t2f, r2c, mr2c, r2g, sfr2g, apf, arc, freeze-turn; see `rdw list`), or rl:FILE.
    #[arg(long)]
    reset: Option<String>,
    /// Curvature gain: a registered part (none, s2c, s2o, apf, apf-messinger, apf-bachmann; see `rdw list`), or rl:FILE.
    #[arg(long)]
    curvature: Option<String>,
    /// Write a CSV trace (positions, gains, resets) to this file.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Steps between trace rows (resets are always traced).
    #[arg(long, default_value_t = 10)]
    trace_stride: u64,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Replace an existing --trace file.
    #[arg(long)]
    overwrite: bool,
}

impl ScenarioArgs {
    /// The scenario these flags describe.
    pub fn resolve(&self) -> Result<Scenario, Error> {
        let mut s = match &self.scenario {
            Some(p) => load::scenario_file(p)?,
            None => Scenario::default(),
        };
        let from_file = self.scenario.is_some() || self.room_file.is_some();
        if let Some(r) = &self.room {
            let before = s.clone();
            s.set_room(r)?;
            if self.scenario.is_some() && s != before {
                eprintln!(
                    "note: --room {r} replaces the scenario file's room{}",
                    if r == "user-study" {
                        ", obstacles, reset buffer and steps"
                    } else {
                        ""
                    }
                );
            }
        }
        if let Some(f) = &self.room_file {
            s = load::room_file(f, s)?;
        }
        // A flag wins over a file; it says so when it changes the file's value.
        fn set<T: PartialEq + std::fmt::Debug>(file: bool, flag: &str, slot: &mut T, v: T) {
            if file && *slot != v {
                eprintln!("note: --{flag} {v:?} overrides the file's {slot:?}");
            }
            *slot = v;
        }
        if let Some(n) = self.obstacles {
            set(from_file, "obstacles", &mut s.obstacles.random, n);
        }
        if let Some(v) = self.obstacle_size {
            set(from_file, "obstacle-size", &mut s.obstacles.size, v);
        }
        if let Some(v) = self.reset_buffer {
            set(from_file, "reset-buffer", &mut s.reset_buffer, v);
        }
        if let Some(v) = &self.path {
            set(from_file, "path", &mut s.path, v.clone());
        }
        if let Some(v) = self.steps {
            set(from_file, "steps", &mut s.steps, v);
            s.distance_km = None;
        }
        if let Some(v) = self.distance {
            set(from_file, "distance", &mut s.distance_km, Some(v));
        }
        if let Some(v) = self.seed {
            set(from_file, "seed", &mut s.seed, v);
        }
        if let Some(v) = &self.virtual_world {
            let spec = if std::path::Path::new(v).is_file() {
                load::virtual_file(std::path::Path::new(v))?
            } else {
                rdw_core::scenario::VirtualSpec::Preset(v.clone())
            };
            set(from_file, "virtual", &mut s.virtual_world, spec);
        }
        if let Some(v) = self.turn_speed {
            set(from_file, "turn-speed", &mut s.turn_speed, Some(v));
        }
        if let Some(v) = &self.start {
            let parts: Vec<Result<f32, _>> =
                v.split(',').map(|x| x.trim().parse::<f32>()).collect();
            match parts.as_slice() {
                [Ok(x), Ok(z), Ok(h)] => set(from_file, "start", &mut s.start, Some([*x, *z, *h])),
                _ => {
                    return Err(Error::invalid(
                        "start",
                        format!("expected X,Z,HEADING_DEG (three numbers), got '{v}'"),
                    ));
                }
            }
        }
        Ok(s)
    }
}

fn io_err(field: &str) -> impl Fn(rdw_io::IoError) -> Error + '_ {
    move |e| Error::invalid(field, e.to_string())
}

fn eval(reg: &Registry, a: &EvalArgs) -> Result<(), Error> {
    let mut s = a.scenario.resolve()?;
    set_controller(
        reg,
        &mut s,
        a.controller.as_deref(),
        [&a.translation, &a.reset, &a.curvature].map(|v| v.as_deref()),
    )?;
    if let Some(p) = &a.trace {
        // Checked before the walk: the trace must not replace an input or an existing file.
        let inputs = [a.scenario.scenario.clone(), a.scenario.room_file.clone()];
        let replay = s.path.strip_prefix("replay:").map(PathBuf::from);
        if let Some(i) = inputs
            .iter()
            .flatten()
            .chain(replay.iter())
            .find(|i| rdw_io::same_path(i, p) || (i.is_dir() && p.starts_with(i)))
        {
            return Err(Error::invalid(
                "trace",
                format!("{} would overwrite the input {}", p.display(), i.display()),
            ));
        }
        rdw_io::create_parent(p).map_err(io_err("trace"))?;
        rdw_io::check_writable(p, a.overwrite).map_err(io_err("trace"))?;
    }
    let mut journey = reg.journey(&s)?;
    let label = journey.label();
    // Rows collected while walking; the file is written (atomically) when the journey ends.
    let mut trace = a.trace.as_ref().map(|_| TraceRecorder::new(a.trace_stride));
    let bar = experiment::bar(1000, "walking");
    let t0 = std::time::Instant::now();
    while !journey.done() {
        journey.advance(100_000, &mut trace)?;
        bar.set_position((journey.progress() * 1000.0) as u64);
    }
    if let (Some(mut rec), Some(p)) = (trace, &a.trace) {
        let mut csv = format!("{}\n", TraceRow::CSV_HEADER);
        for row in rec.take() {
            csv.push_str(&row.csv());
            csv.push('\n');
        }
        rdw_io::write_atomic(p, csv.as_bytes()).map_err(io_err("trace"))?;
    }
    let seconds = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let summary = journey.summary();
    if a.json {
        println!("{}", eval_json(&label, &s, &summary, seconds));
    } else {
        print_summary(&label, &s, &summary, seconds);
    }
    Ok(())
}

/// `--controller NAME` then `--translation`, `--reset`, `--curvature` (in that order) applied
/// to `s`: the rule `rdw eval` and the Python package's `rdw.evaluate` share.
pub fn set_controller(
    reg: &Registry,
    s: &mut Scenario,
    controller: Option<&str>,
    [translation, reset, curvature]: [Option<&str>; 3],
) -> Result<(), Error> {
    if let Some(name) = controller {
        s.controller = reg.controller_spec(name)?;
    }
    for (slot, v) in [
        (&mut s.controller.translation, translation),
        (&mut s.controller.reset, reset),
        (&mut s.controller.curvature, curvature),
    ] {
        if let Some(v) = v {
            *slot = v.to_string();
        }
    }
    Ok(())
}

/// The object `rdw eval --json` prints: the summary, the wall time, the controller's label,
/// seed, path and random obstacle count.
pub fn eval_json(label: &str, s: &Scenario, summary: &Summary, seconds: f64) -> serde_json::Value {
    let mut v = serde_json::to_value(summary).expect("summary serialises");
    v["seconds"] = seconds.into();
    v["controller"] = label.into();
    v["seed"] = s.seed.into();
    v["path"] = s.path.clone().into();
    v["obstacles"] = s.obstacles.random.into();
    v
}

/// Walks `s` to its stop rule and returns what `rdw eval --json` prints (without a trace).
pub fn evaluate(reg: &Registry, s: &Scenario) -> Result<serde_json::Value, Error> {
    let mut journey = reg.journey(s)?;
    let t0 = std::time::Instant::now();
    journey.run_to_stop(&mut ())?;
    let seconds = t0.elapsed().as_secs_f64();
    Ok(eval_json(&journey.label(), s, &journey.summary(), seconds))
}

/// The registry as the help shows it: one line per entry with its citation.
pub fn registry_help(reg: &Registry) -> String {
    let mut out = String::new();
    let line = |out: &mut String, i: &rdw_core::Info| {
        out.push_str(&format!(
            "  {:<12} {} [{}]\n",
            i.name, i.description, i.citation
        ));
    };
    for slot in Slot::ALL {
        out.push_str(&format!("{slot} parts:\n"));
        reg.parts(slot).for_each(|i| line(&mut out, i));
    }
    out.push_str("controllers (--controller NAME):\n");
    for (i, spec) in reg.presets() {
        out.push_str(&format!(
            "  {:<12} {} = {} [{}]\n",
            i.name,
            i.description,
            spec.label(),
            i.citation
        ));
    }
    reg.redirectors().for_each(|i| line(&mut out, i));
    out.push_str("prefixes (any part, or all three for a whole controller):\n");
    reg.prefixes().for_each(|i| line(&mut out, i));
    out.push_str("paths:\n");
    out.push_str(&format!("  {}\n", rdw_core::PathModel::names().join(", ")));
    reg.path_prefixes().for_each(|i| line(&mut out, i));
    out.push_str(
        "virtual worlds (--virtual NAME or a room file; a layout walks its navigation graph):\n",
    );
    out.push_str(&format!(
        "  {}\n",
        rdw_core::scenario::presets::virtual_presets().join(", ")
    ));
    out
}

/// The built-in heuristics, the `rl:` prefix (ONNX files) and `replay:` paths (recorded
/// walks: a CSV file or a folder of them): what `rdw` itself runs with.
pub fn default_registry() -> Registry {
    let mut reg = Registry::builtin();
    rdw_policy::register(&mut reg, |f| rdw_policy::read_file(std::path::Path::new(f)));
    load::register_replay(&mut reg);
    reg
}

/// The whole command line with `registry`: parses the arguments, runs, returns the exit code
/// (2 for bad input, with a one-line message naming the field).
pub fn run(registry: Registry) -> ExitCode {
    let help = registry_help(&registry);
    let cmd = Cli::command().mut_subcommand("eval", |c| c.after_long_help(help.clone()));
    let cli = match Cli::from_arg_matches(&cmd.get_matches()) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    let r = match &cli.command {
        Command::Eval(a) => eval(&registry, a),
        Command::Experiment(a) => experiment::run(&registry, a),
        Command::Suite(a) => suite_run::run(&registry, a),
        Command::List => {
            print!("{help}");
            Ok(())
        }
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

fn print_summary(label: &str, s: &Scenario, m: &Summary, seconds: f64) {
    let world = match &s.virtual_world {
        rdw_core::scenario::VirtualSpec::Preset(p) if p == "open" => String::new(),
        rdw_core::scenario::VirtualSpec::Preset(p) => format!(", virtual {p}"),
        rdw_core::scenario::VirtualSpec::Layout(_) => ", virtual layout from a file".into(),
    };
    let turn = s
        .turn_speed
        .map_or(String::new(), |w| format!(", turns at {w} deg/s"));
    println!(
        "controller {label}, path {}, {} random obstacle(s), seed {}{world}{turn}",
        s.path, s.obstacles.random, s.seed
    );
    println!("  resets                          {}", m.resets);
    println!("  resets per 100 m                {:.3}", m.resets_per_100m);
    println!("  steps                           {}", m.steps);
    println!("  physical distance (m)           {:.1}", m.physical_m);
    println!("  virtual distance (m)            {:.1}", m.virtual_m);
    println!(
        "  virtual m between resets        mean {}  median {}",
        opt(m.mean_virtual_m_between_resets, 2),
        opt(m.median_virtual_m_between_resets, 2)
    );
    println!(
        "  reset angle (deg)               mean {}  SD {}",
        opt(m.reset_angle_mean_deg, 1),
        opt(m.reset_angle_sd_deg, 1)
    );
    println!(
        "  mean |delta g_C| per step       {:.6}",
        m.mean_abs_delta_curvature
    );
    println!(
        "  mean |delta g_T| per step       {:.6}",
        m.mean_abs_delta_translation
    );
    println!("  fallback resets (heading blocked) {}", m.fallback_resets);
    println!(
        "  wall time                       {seconds:.3} s ({:.2} M steps/s)",
        m.steps as f64 / seconds.max(1e-9) / 1e6
    );
}
