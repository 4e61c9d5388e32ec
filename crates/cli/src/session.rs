//! `rdw session` (a head track, or the simulated person, through a driven session, written as
//! its log) and `rdw replay-session` (a log's track through a new session, compared frame by
//! frame: the check that a headset app, the C ABI or Python ran this core).

use crate::eval::set_controller;
use crate::output;
use crate::scenario_args::ScenarioArgs;
use clap::Args;
use rdw_core::sim::session::{SessionLog, replay};
use rdw_core::sim::walker::{Person, head_track_csv, parse_head_track};
use rdw_core::{Error, Registry};
use std::path::{Path, PathBuf};

/// The largest session log or head track read (bytes).
const MAX_FILE_BYTES: u64 = 2 << 30;
/// The longest simulated person's walk, seconds (a day).
const MAX_PERSON_S: f64 = 86_400.0;

#[derive(Args)]
pub struct SessionArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Controller: a preset, a registered redirector, or rl:FILE; see `rdw list`.
    #[arg(long)]
    controller: Option<String>,
    /// Translation gain part (see `rdw list`).
    #[arg(long)]
    translation: Option<String>,
    /// Reset policy part.
    #[arg(long)]
    reset: Option<String>,
    /// Curvature gain part.
    #[arg(long)]
    curvature: Option<String>,
    /// A head track to feed (`t,x,z,yaw` per line after that header).
    #[arg(long, conflicts_with = "person")]
    track: Option<PathBuf>,
    /// Instead of a track: the simulated person walks this many seconds, starting at the
    /// scenario's start (90 Hz unless --hz).
    #[arg(long)]
    person: Option<f64>,
    /// Poses per second of the simulated person.
    #[arg(long, default_value_t = 90.0)]
    hz: f64,
    /// The session log to write: JSON if it ends in .json, else CSV.
    #[arg(long)]
    out: PathBuf,
    /// Also write the poses fed as a head track file.
    #[arg(long)]
    track_out: Option<PathBuf>,
    /// Also write the virtual track in the recorded-walk format (`--path replay:FILE`).
    #[arg(long)]
    virtual_out: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    overwrite: bool,
}

#[derive(Args)]
pub struct ReplayArgs {
    /// A session log (JSON or CSV) from `rdw session`, the page's VR mode, the C ABI or Python.
    file: PathBuf,
}

fn read_bounded(field: &str, path: &Path) -> Result<String, Error> {
    let bad = |e: String| Error::invalid(field, format!("cannot read {}: {e}", path.display()));
    let len = std::fs::metadata(path)
        .map_err(|e| bad(e.to_string()))?
        .len();
    if len > MAX_FILE_BYTES {
        return Err(Error::invalid(
            field,
            format!(
                "{} is {len} bytes: at most {MAX_FILE_BYTES}",
                path.display()
            ),
        ));
    }
    std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))
}

/// `rdw session`.
pub fn session(reg: &Registry, a: &SessionArgs) -> Result<(), Error> {
    let mut s = a.scenario.resolve()?;
    set_controller(
        reg,
        &mut s,
        a.controller.as_deref(),
        [&a.translation, &a.reset, &a.curvature].map(|v| v.as_deref()),
    )?;
    let person = match (a.person, &a.track) {
        (Some(p), _) if !(p.is_finite() && p > 0.0 && p <= MAX_PERSON_S) => {
            return Err(Error::invalid(
                "person",
                format!("{p} s: from 0 to {MAX_PERSON_S} s"),
            ));
        }
        (Some(p), _) => Some(p),
        (None, Some(_)) => None,
        (None, None) => {
            return Err(Error::invalid(
                "track",
                "give --track FILE or --person SECONDS",
            ));
        }
    };
    if !(a.hz.is_finite() && (1.0..=1000.0).contains(&a.hz)) {
        return Err(Error::invalid("hz", format!("{}: from 1 to 1000", a.hz)));
    }
    // Every output checked before the walk: none may replace an input or an existing file.
    let mut inputs = a.scenario.inputs();
    output::scenario_inputs(reg, &s, &mut inputs);
    if let Some(t) = &a.track {
        inputs.add("track", t);
    }
    let outs = [
        ("out", Some(&a.out)),
        ("track_out", a.track_out.as_ref()),
        ("virtual_out", a.virtual_out.as_ref()),
    ];
    for (field, p) in outs {
        if let Some(p) = p {
            rdw_io::create_parent(p).map_err(output::io_err(field))?;
            rdw_io::check_output(p, a.overwrite, &inputs).map_err(output::io_err(field))?;
        }
    }
    let mut session = reg.session(&s)?;
    let mut fed = Vec::new();
    match person {
        Some(seconds) => {
            let (pos, yaw) = s.checked()?.start;
            let mut p = Person::new(pos, yaw, a.hz);
            while p.pose().t <= seconds {
                fed.push(p.pose());
                p.step(&mut session)?;
            }
        }
        None => {
            let path = a
                .track
                .as_ref()
                .map(PathBuf::as_path)
                .unwrap_or(Path::new(""));
            let text = read_bounded("track", path)?;
            fed = parse_head_track(&path.display().to_string(), &text)?;
            for (i, pose) in fed.iter().enumerate() {
                session
                    .update(*pose)
                    .map_err(|e| Error::invalid(format!("track line {}", i + 2), e.to_string()))?;
            }
        }
    }
    let json = a.out.extension().is_some_and(|e| e == "json");
    let log = session.log_text(json)?;
    rdw_io::write_atomic(&a.out, log.as_bytes()).map_err(output::io_err("out"))?;
    if let Some(p) = &a.track_out {
        rdw_io::write_atomic(p, head_track_csv(&fed).as_bytes())
            .map_err(output::io_err("track_out"))?;
    }
    if let Some(p) = &a.virtual_out {
        rdw_io::write_atomic(p, session.virtual_track_csv().as_bytes())
            .map_err(output::io_err("virtual_out"))?;
    }
    let c = session.driven.counts();
    let text = format!(
        "{}: {} poses, {:.1} s; {} resets ({} wall, {} obstacle, {} within the buffer; {} T2F fallbacks), {:.2} m physical, {:.2} m virtual, {:.2} resets per 100 m; log {}\n",
        session.controller.label(),
        fed.len(),
        fed.last().map_or(0.0, |p| p.t),
        c.resets,
        c.resets_wall,
        c.resets_obstacle,
        c.resets_inside,
        c.fallbacks,
        c.physical_m,
        c.virtual_m,
        c.resets_per_100m(),
        a.out.display()
    );
    Ok(rdw_io::console::out(&text)?)
}

/// `rdw replay-session`: exit 0 when every frame replays bit for bit, else exit 2 naming the
/// first that differs.
pub fn replay_session(reg: &Registry, a: &ReplayArgs) -> Result<(), Error> {
    let text = read_bounded("file", &a.file)?;
    let log = SessionLog::parse(&text)
        .map_err(|e| Error::invalid(a.file.display().to_string(), e.to_string()))?;
    let mut session = reg.session(&log.scenario)?;
    match replay(&mut session, &log)? {
        Ok(n) => Ok(rdw_io::console::out(&format!(
            "{}: all {n} frames replay exactly ({})\n",
            a.file.display(),
            session.controller.label()
        ))?),
        Err(m) => Err(Error::invalid(a.file.display().to_string(), m.to_string())),
    }
}
