//! `rdw eval`: one journey, its summary as a table or JSON, and its trace as CSV; the
//! controller flags and the JSON object are the ones the Python package's `evaluate` uses.
//! A crowd scenario (`Scenario::is_crowd`: several users, rooms or moving obstacles, issue
//! 25) walks through `Registry::crowd` and prints a row per user and the crowd's figures.

use crate::scenario_args::ScenarioArgs;
use crate::{output, progress};
use clap::Args;
use rdw_core::sim::crowd::{CrowdJourney, CrowdObserver, CrowdSummary};
use rdw_core::{Error, Registry, Scenario, Summary, TraceRecorder, TraceRow};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The flags of `rdw eval`.
#[derive(Args)]
pub struct EvalArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Controller: a preset (heuristic = (ACTG, T2F, S2C); none = no gains with 2:1 resets), a registered redirector, or rl:FILE (a joint model setting all three parts); see `rdw list`.
    #[arg(long)]
    controller: Option<String>,
    /// Translation gain: a registered part (none, ctg, actg, apf; see `rdw list`), or rl:FILE (an ONNX policy).
    #[arg(long)]
    translation: Option<String>,
    /// Reset policy: a registered part (2to1, 2to1-paper, t2c, corner, t2f, r2c, mr2c, r2g, sfr2g, apf, arc, freeze-turn; see `rdw list`), or rl:FILE.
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
    /// Users walking the room at once (1-8; sets `[crowd] count`): started evenly on a circle
    /// of half the room's inradius facing the centre, unless `[crowd] placement` or
    /// `[[users]]` says otherwise.
    #[arg(long, allow_negative_numbers = true)]
    users: Option<usize>,
}

/// `rdw eval`: walks one journey, writes its trace if asked, prints its summary.
pub fn eval(reg: &Registry, a: &EvalArgs) -> Result<(), Error> {
    let mut s = a.scenario.resolve()?;
    set_controller(
        reg,
        &mut s,
        a.controller.as_deref(),
        [&a.translation, &a.reset, &a.curvature].map(|v| v.as_deref()),
    )?;
    if let Some(n) = a.users {
        set_users(&mut s, n)?;
    }
    if let Some(p) = &a.trace {
        // Checked before the walk: the trace must not replace an input or an existing file.
        let mut inputs = a.scenario.inputs();
        output::scenario_inputs(reg, &s, &mut inputs);
        rdw_io::create_parent(p).map_err(output::io_err("trace"))?;
        rdw_io::check_output(p, a.overwrite, &inputs).map_err(output::io_err("trace"))?;
    }
    if s.is_crowd() {
        return eval_crowd(reg, &s, a);
    }
    let mut journey = reg.journey(&s)?;
    let label = journey.label();
    // Rows collected while walking; the file is written (atomically) when the journey ends.
    let mut trace = a.trace.as_ref().map(|_| TraceRecorder::new(a.trace_stride));
    let bar = progress::bar(1000, "walking");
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
        rdw_io::write_atomic(p, csv.as_bytes()).map_err(output::io_err("trace"))?;
    }
    let seconds = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let summary = journey.summary();
    let text = if a.json {
        format!("{}\n", eval_json(&label, &s, &summary, seconds))
    } else {
        summary_text(&label, &s, &summary, seconds)
    };
    Ok(rdw_io::console::out(&text)?)
}

/// `--users N`: `[crowd] count = N`; a scenario that lists its `[[users]]` must list N.
pub fn set_users(s: &mut Scenario, n: usize) -> Result<(), Error> {
    if !s.users.is_empty() && s.users.len() != n {
        return Err(Error::invalid(
            "users",
            format!(
                "--users {n}, but the file lists {} [[users]]",
                s.users.len()
            ),
        ));
    }
    if !(1..=rdw_core::scenario::crowd::MAX_USERS).contains(&n) {
        return Err(Error::invalid(
            "users",
            format!("--users {n}: 1 to {}", rdw_core::scenario::crowd::MAX_USERS),
        ));
    }
    s.crowd.count = n;
    Ok(())
}

/// A crowd's trace: each user's rows (`TraceRecorder`, every `stride` steps and every reset).
struct CrowdTrace(Vec<TraceRecorder>);

impl CrowdObserver for CrowdTrace {
    fn on_reset(&mut self, user: usize, e: &rdw_core::ResetEvent) {
        rdw_core::Observer::on_reset(&mut self.0[user], e);
    }
    fn on_step(&mut self, user: usize, e: &rdw_core::StepEvent) {
        rdw_core::Observer::on_step(&mut self.0[user], e);
    }
}

/// The CSV of a crowd's trace: the single-user trace's columns after a `user` column, user 0's
/// rows first.
fn crowd_trace_csv(trace: &mut CrowdTrace) -> String {
    let mut csv = format!("user,{}\n", TraceRow::CSV_HEADER);
    for (i, rec) in trace.0.iter_mut().enumerate() {
        for row in rec.take() {
            let _ = writeln!(csv, "{i},{}", row.csv());
        }
    }
    csv
}

/// Walks a crowd scenario to its stop rule with the progress bar, writes its trace if asked
/// (checked before by `eval`); prints the table or JSON.
fn eval_crowd(reg: &Registry, s: &Scenario, a: &EvalArgs) -> Result<(), Error> {
    let mut journey = reg.crowd(s)?;
    let mut trace = CrowdTrace(
        (0..journey.crowd.len())
            .map(|_| TraceRecorder::new(a.trace_stride))
            .collect(),
    );
    let bar = progress::bar(1000, "walking");
    let t0 = std::time::Instant::now();
    while !journey.done() {
        if a.trace.is_some() {
            journey.advance(10_000, &mut trace)?;
        } else {
            journey.advance(10_000, &mut ())?;
        }
        bar.set_position((journey.progress() * 1000.0) as u64);
    }
    if let Some(p) = &a.trace {
        let csv = crowd_trace_csv(&mut trace);
        rdw_io::write_atomic(p, csv.as_bytes()).map_err(output::io_err("trace"))?;
    }
    let seconds = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let json = a.json;
    let text = if json {
        format!("{}\n", crowd_json(&journey))
    } else {
        crowd_text(&journey, s, seconds)
    };
    Ok(rdw_io::console::out(&text)?)
}

/// The object `rdw eval --json` prints for a crowd: `{"crowd": CrowdSummary, "users":
/// [Summary, ...]}` (the page's e2e test compares its counters with it).
pub fn crowd_json(journey: &CrowdJourney) -> serde_json::Value {
    serde_json::json!({
        "crowd": journey.crowd.summary(),
        "users": journey.crowd.summaries(),
    })
}

/// The table `rdw eval` prints for a crowd: a row per user, then the crowd's resets by
/// cause, per user per 100 virtual m, and fairness.
fn crowd_text(journey: &CrowdJourney, s: &Scenario, seconds: f64) -> String {
    let crowd = &journey.crowd;
    let users = crowd.summaries();
    let c: CrowdSummary = crowd.summary();
    let mut out = String::new();
    macro_rules! w {
        ($($arg:tt)*) => {
            let _ = writeln!(out, $($arg)*);
        };
    }
    let rooms = if crowd.separate() {
        format!(
            "{} separate rooms (resets synchronised)",
            s.spaces.len() + 1
        )
    } else {
        "one room".into()
    };
    w!(
        "controller {}, path {}, seed {}, {} user(s) in {rooms}, rule {}, user buffer {} m, {} moving obstacle(s)",
        journey.label(),
        s.path,
        s.seed,
        c.users,
        serde_json::to_value(s.crowd.rule)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
        s.crowd.user_buffer,
        s.obstacles.moving.len()
    );
    w!("  user  room  resets  wall  obstacle  user  sync  per 100 m  physical m  virtual m");
    for (i, u) in users.iter().enumerate() {
        w!(
            "  {i:<4}  {:<4}  {:<6}  {:<4}  {:<8}  {:<4}  {:<4}  {:<9.3}  {:<10.1}  {:.1}",
            crowd.room_of(i),
            u.resets,
            u.resets_wall,
            u.resets_obstacle,
            u.resets_user,
            u.resets_sync,
            u.resets_per_100m,
            u.physical_m,
            u.virtual_m
        );
    }
    let b = &c.by_cause;
    w!(
        "  crowd: {} resets (wall {}, obstacle {}, user {}, sync {})",
        c.resets,
        b.wall,
        b.obstacle,
        b.user,
        b.sync
    );
    w!(
        "  resets per user per 100 virtual m   {:.3} (wall {:.3}, obstacle {:.3}, user {:.3}, sync {:.3})",
        c.resets_per_100m_virtual,
        c.wall_per_100m_virtual,
        c.obstacle_per_100m_virtual,
        c.user_per_100m_virtual,
        c.sync_per_100m_virtual
    );
    w!(
        "  fairness                            CV {:.3}, max/min {}",
        c.resets_cv,
        opt(c.resets_max_over_min, 2)
    );
    let steps: u64 = users.iter().map(|u| u.steps).sum();
    w!(
        "  wall time                           {seconds:.3} s ({:.2} M user-steps/s)",
        steps as f64 / seconds.max(1e-9) / 1e6
    );
    out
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

/// Walks `s` to its stop rule and returns what `rdw eval --json` prints (without a trace);
/// a crowd scenario gives `crowd_json`'s object.
pub fn evaluate(reg: &Registry, s: &Scenario) -> Result<serde_json::Value, Error> {
    if s.is_crowd() {
        let mut journey = reg.crowd(s)?;
        journey.run_to_stop(&mut ())?;
        return Ok(crowd_json(&journey));
    }
    let mut journey = reg.journey(s)?;
    let t0 = std::time::Instant::now();
    journey.run_to_stop(&mut ())?;
    let seconds = t0.elapsed().as_secs_f64();
    Ok(eval_json(&journey.label(), s, &journey.summary(), seconds))
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

/// The table `rdw eval` prints.
fn summary_text(label: &str, s: &Scenario, m: &Summary, seconds: f64) -> String {
    let world = match &s.virtual_world {
        rdw_core::scenario::VirtualSpec::Preset(p) if p == "open" => String::new(),
        rdw_core::scenario::VirtualSpec::Preset(p) => format!(", virtual {p}"),
        rdw_core::scenario::VirtualSpec::Layout(_) => ", virtual layout from a file".into(),
    };
    let turn = s
        .turn_speed
        .map_or(String::new(), |w| format!(", turns at {w} deg/s"));
    let mut out = String::new();
    macro_rules! w {
        ($($arg:tt)*) => {
            let _ = writeln!(out, $($arg)*);
        };
    }
    w!(
        "controller {label}, path {}, {} random obstacle(s), seed {}{world}{turn}",
        s.path,
        s.obstacles.random,
        s.seed
    );
    w!("  resets                          {}", m.resets);
    w!("  resets per 100 m                {:.3}", m.resets_per_100m);
    w!("  steps                           {}", m.steps);
    w!("  physical distance (m)           {:.1}", m.physical_m);
    w!("  virtual distance (m)            {:.1}", m.virtual_m);
    w!(
        "  virtual m between resets        mean {}  median {}",
        opt(m.mean_virtual_m_between_resets, 2),
        opt(m.median_virtual_m_between_resets, 2)
    );
    w!(
        "  reset angle (deg)               mean {}  SD {}",
        opt(m.reset_angle_mean_deg, 1),
        opt(m.reset_angle_sd_deg, 1)
    );
    w!(
        "  mean |delta g_C| per step       {:.6}",
        m.mean_abs_delta_curvature
    );
    w!(
        "  mean |delta g_T| per step       {:.6}",
        m.mean_abs_delta_translation
    );
    w!("  fallback resets (heading blocked) {}", m.fallback_resets);
    w!(
        "  wall time                       {seconds:.3} s ({:.2} M steps/s)",
        m.steps as f64 / seconds.max(1e-9) / 1e6
    );
    out
}
