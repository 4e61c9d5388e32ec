//! `rdw`: evaluate redirected-walking controllers and reproduce the paper's experiments.

mod experiment;
mod load;
mod plot;
mod sims;

use clap::{Args, Parser, Subcommand};
use rdw_core::{Error, Scenario, Sim, Summary, TraceRow};
use std::io::Write;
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

#[derive(Subcommand)]
enum Command {
    /// Walk one journey and print its resets, distances and gain statistics.
    Eval(EvalArgs),
    /// Reproduce an experiment of the paper: tables, CSV and plots in --out.
    Experiment(experiment::ExperimentArgs),
}

/// The scenario flags shared by `eval` and the experiments. Every flag overrides the
/// `--scenario` file, which overrides the paper's defaults.
#[derive(Args, Clone, Default)]
pub struct ScenarioArgs {
    /// A TOML scenario file (room, obstacles, path, steps, seed, start, controller).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Room: WxH in metres (e.g. 15x15), or a preset: square, L, T, cross, user-study.
    #[arg(long)]
    room: Option<String>,
    /// A room file: TOML with a [room] table (shape/width/depth/size/polygon) and optional [[obstacles.fixed]].
    #[arg(long, conflicts_with = "room")]
    room_file: Option<PathBuf>,
    /// Number of random square obstacles, re-placed every 1,000 steps.
    #[arg(long)]
    obstacles: Option<usize>,
    /// Side of the random obstacles, metres.
    #[arg(long)]
    obstacle_size: Option<f32>,
    /// Reset when the next step would come closer than this to a wall or obstacle, metres.
    #[arg(long)]
    reset_buffer: Option<f32>,
    /// Virtual path: office, exploration-small, exploration-large, long-walk, random, straight, or replay:FILE_OR_DIR.
    #[arg(long)]
    path: Option<String>,
    /// Steps of 0.1 m (1,000,000 = 100 km).
    #[arg(long)]
    steps: Option<u64>,
    /// Random seed (path and obstacles).
    #[arg(long)]
    seed: Option<u64>,
    /// Start pose X,Z,HEADING_DEG (heading counter-clockwise from +x).
    #[arg(long, allow_hyphen_values = true)]
    start: Option<String>,
}

#[derive(Args)]
struct EvalArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Controller preset: heuristic = (ACTG, T2F, S2C); none = no gains with 2:1 resets; rl:FILE = a joint model setting all three parts.
    #[arg(long)]
    controller: Option<String>,
    /// Translation gain: none, ctg, actg, or rl:FILE (an ONNX policy).
    #[arg(long)]
    translation: Option<String>,
    /// Reset policy: 2to1, t2c, corner, t2f, or rl:FILE.
    #[arg(long)]
    reset: Option<String>,
    /// Curvature gain: none, s2c, s2o, or rl:FILE.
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
}

impl ScenarioArgs {
    /// The scenario these flags describe.
    pub fn resolve(&self) -> Result<Scenario, Error> {
        let mut s = match &self.scenario {
            Some(p) => load::scenario_file(p)?,
            None => Scenario::default(),
        };
        if let Some(r) = &self.room {
            apply_room(&mut s, r)?;
        }
        if let Some(f) = &self.room_file {
            s = load::room_file(f, s)?;
        }
        if let Some(n) = self.obstacles {
            s.obstacles.random = n;
        }
        if let Some(v) = self.obstacle_size {
            s.obstacles.size = v;
        }
        if let Some(v) = self.reset_buffer {
            s.reset_buffer = v;
        }
        if let Some(v) = &self.path {
            s.path = v.clone();
        }
        if let Some(v) = self.steps {
            s.steps = v;
        }
        if let Some(v) = self.seed {
            s.seed = v;
        }
        if let Some(v) = &self.start {
            let parts: Vec<Result<f32, _>> =
                v.split(',').map(|x| x.trim().parse::<f32>()).collect();
            match parts.as_slice() {
                [Ok(x), Ok(z), Ok(h)] => s.start = Some([*x, *z, *h]),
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

/// Applies `--room`: WxH or a preset name.
fn apply_room(s: &mut Scenario, r: &str) -> Result<(), Error> {
    let presets = "WxH (e.g. 15x15), square, L, T, cross, user-study";
    match r {
        "square" => s.room = Default::default(),
        "L" | "T" | "cross" => {
            s.room.shape = r.into();
        }
        "user-study" => {
            let u = Scenario::user_study();
            s.room = u.room;
            s.obstacles = u.obstacles;
            s.reset_buffer = u.reset_buffer;
            s.steps = u.steps;
        }
        _ => {
            let dims: Vec<&str> = r.split(['x', 'X']).collect();
            let (Some(w), Some(d)) = (
                dims.first().and_then(|w| w.parse::<f32>().ok()),
                dims.get(1).and_then(|d| d.parse::<f32>().ok()),
            ) else {
                return Err(Error::invalid(
                    "room",
                    format!("unknown room '{r}' (allowed: {presets})"),
                ));
            };
            if dims.len() != 2 {
                return Err(Error::invalid(
                    "room",
                    format!("unknown room '{r}' (allowed: {presets})"),
                ));
            }
            s.room.shape = "rect".into();
            s.room.width = w;
            s.room.depth = d;
        }
    }
    Ok(())
}

fn eval(a: &EvalArgs) -> Result<(), Error> {
    let mut s = a.scenario.resolve()?;
    match a.controller.as_deref() {
        None | Some("heuristic") => {
            if a.controller.is_some() {
                s.controller = Default::default();
            }
        }
        Some("none") => {
            s.controller.translation = "none".into();
            s.controller.reset = "2to1".into();
            s.controller.curvature = "none".into();
        }
        Some(joint) if joint.starts_with("rl:") => {
            s.controller.translation = joint.into();
            s.controller.reset = joint.into();
            s.controller.curvature = joint.into();
        }
        Some(other) => {
            return Err(Error::invalid(
                "controller",
                format!(
                    "unknown controller '{other}' (allowed: heuristic, none, rl:FILE for a joint model)"
                ),
            ));
        }
    }
    if let Some(v) = &a.translation {
        s.controller.translation = v.clone();
    }
    if let Some(v) = &a.reset {
        s.controller.reset = v.clone();
    }
    if let Some(v) = &a.curvature {
        s.controller.curvature = v.clone();
    }
    let path = load::path_model(&s.path)?;
    let controller = load::controller(&s)?;
    let label = controller.label();
    let mut sim = Sim::new(&s, path, controller)?;
    let mut trace_out = match &a.trace {
        Some(p) => {
            sim.set_trace_stride(a.trace_stride.max(1));
            let f = std::fs::File::create(p).map_err(|e| {
                Error::invalid("trace", format!("cannot create {}: {e}", p.display()))
            })?;
            let mut w = std::io::BufWriter::new(f);
            writeln!(w, "{}", TraceRow::CSV_HEADER)
                .map_err(|e| Error::invalid("trace", e.to_string()))?;
            Some(w)
        }
        None => None,
    };
    let bar = experiment::bar(s.steps, "walking");
    let t0 = std::time::Instant::now();
    let chunk = 100_000;
    let mut left = s.steps;
    while left > 0 {
        let n = left.min(chunk);
        sim.run(n)?;
        left -= n;
        bar.inc(n);
        if let Some(w) = trace_out.as_mut() {
            for row in sim.take_trace() {
                writeln!(w, "{}", row.csv()).map_err(|e| Error::invalid("trace", e.to_string()))?;
            }
        }
    }
    let seconds = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let summary = sim.summary();
    if a.json {
        let mut v = serde_json::to_value(&summary).expect("summary serialises");
        v["seconds"] = seconds.into();
        v["controller"] = label.into();
        v["seed"] = s.seed.into();
        v["path"] = s.path.clone().into();
        v["obstacles"] = s.obstacles.random.into();
        println!("{v}");
    } else {
        print_summary(&label, &s, &summary, seconds);
    }
    Ok(())
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

fn print_summary(label: &str, s: &Scenario, m: &Summary, seconds: f64) {
    println!(
        "controller {label}, path {}, {} random obstacle(s), seed {}",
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match &cli.command {
        Command::Eval(a) => eval(a),
        Command::Experiment(a) => experiment::run(a),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
