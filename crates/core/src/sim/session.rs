//! A driven session: the driven core with its controller and its log (what the page's VR
//! mode, the C ABI and Python's `rdw.Session` run), and the log's files. `Registry::session`
//! builds one from a scenario; `replay` feeds a log's track to a new one and names the first
//! frame that differs.
//!
//! The log keeps every input (pose updates, resyncs, targets) and what each update did, so a
//! replay is exact: f32 and f64 values are written as the shortest decimal that reads back
//! to the same bits (Rust's `Display`, serde_json's `float_roundtrip`).

use crate::error::Error;
use crate::scenario::Scenario;
use crate::sim::driven::{DecisionKind, Driven, Frame, HeadPose, ResetPhase};
use crate::sim::observe::Observer;
use crate::sim::redirector::Controller;
use glam::Vec2;

/// The log format's name and version (the JSON's `format`, the CSV's first line).
pub const LOG_FORMAT: &str = "rdw-session/1";
/// The most rows a log may hold (about 31 hours at 90 Hz).
pub const MAX_LOG_ROWS: usize = 10_000_000;

/// The driven core and its controller, logging what they do.
pub struct Session {
    pub driven: Driven,
    pub controller: Controller,
    /// The scenario it was built from (the log's header).
    scenario: Scenario,
    log: Vec<LogRow>,
    logging: bool,
}

/// What a log row records.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LogEvent {
    /// A pose update (`Session::update`).
    Update,
    /// A re-anchor (`Session::resync`).
    Resync,
    /// The app's next waypoint (`x`, `z`; none: both absent).
    Target,
}

/// One row of a session log: the input, then what the update did (updates only).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LogRow {
    pub event: LogEvent,
    pub t: f64,
    pub x: f32,
    pub z: f32,
    pub yaw: f32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<Frame>,
}

impl Session {
    pub(crate) fn new(driven: Driven, controller: Controller, scenario: Scenario) -> Self {
        Session {
            driven,
            controller,
            scenario,
            log: Vec::new(),
            logging: true,
        }
    }
    /// Stops (or resumes) keeping log rows (a long session that needs no replay).
    pub fn set_logging(&mut self, on: bool) {
        self.logging = on;
    }
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }
    /// One measured pose (see `Driven::update`).
    pub fn update(&mut self, pose: HeadPose) -> Result<Frame, Error> {
        self.update_with(pose, &mut ())
    }
    /// One measured pose, its reset reported to `obs`.
    pub fn update_with<O: Observer + ?Sized>(
        &mut self,
        pose: HeadPose,
        obs: &mut O,
    ) -> Result<Frame, Error> {
        let f = self
            .driven
            .update(pose, self.controller.redirector(), obs)?;
        self.keep(LogEvent::Update, pose, Some(f));
        Ok(f)
    }
    /// Re-anchors after a pause (see `Driven::resync`).
    pub fn resync(&mut self, pose: HeadPose) -> Result<(), Error> {
        self.driven.resync(pose)?;
        self.keep(LogEvent::Resync, pose, None);
        Ok(())
    }
    /// The app's next waypoint (virtual), or none.
    pub fn set_target(&mut self, target: Option<Vec2>) -> Result<(), Error> {
        self.driven.set_target(target)?;
        let t = self.driven.last_pose().map_or(0.0, |p| p.t);
        let (x, z) = target.map_or((f32::NAN, f32::NAN), |v| (v.x, v.y));
        self.keep(LogEvent::Target, HeadPose::new(t, x, z, 0.0), None);
        Ok(())
    }
    fn keep(&mut self, event: LogEvent, p: HeadPose, frame: Option<Frame>) {
        if self.logging && self.log.len() < MAX_LOG_ROWS {
            self.log.push(LogRow {
                event,
                t: p.t,
                x: p.x,
                z: p.z,
                yaw: p.yaw,
                frame,
            });
        }
    }
    /// The rows logged so far.
    pub fn log(&self) -> &[LogRow] {
        &self.log
    }
    /// The log as a file's contents: JSON (`json`) or CSV.
    pub fn log_text(&self, json: bool) -> Result<String, Error> {
        let header = self.scenario.to_toml()?;
        Ok(if json {
            log_json(&header, &self.log)
        } else {
            log_csv(&header, &self.log)
        })
    }
    /// The virtual track, one point per decision, in the recorded-walk format
    /// (`user_virtual_positions.csv`: `x, z` per line) that `--path replay:` and the suite read.
    pub fn virtual_track_csv(&self) -> String {
        virtual_track_csv(&self.log)
    }
}

/// The CSV columns after the `# ` lines of the scenario.
pub const LOG_CSV_HEADER: &str = "event,t,x,z,yaw,decision,translation,curvature,rotation,reset,reset_target,reset_turn,world_rotation,world_x,world_z,virt_x,virt_z,virt_heading";

fn log_json(scenario_toml: &str, rows: &[LogRow]) -> String {
    #[derive(serde::Serialize)]
    struct File<'a> {
        format: &'a str,
        scenario: &'a str,
        rows: &'a [LogRow],
    }
    // Rows hold only numbers, strings and options: serialising cannot fail, and NaN targets
    // (a cleared waypoint) are written as null.
    serde_json::to_string(&File {
        format: LOG_FORMAT,
        scenario: scenario_toml,
        rows,
    })
    .unwrap_or_default()
}

fn num<T: std::fmt::Display + Copy>(v: Option<T>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

fn kebab<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

fn log_csv(scenario_toml: &str, rows: &[LogRow]) -> String {
    let mut out = format!("# {LOG_FORMAT}\n");
    for line in scenario_toml.lines() {
        out.push_str("# ");
        out.push_str(line);
        out.push('\n');
    }
    out.push_str(LOG_CSV_HEADER);
    out.push('\n');
    for r in rows {
        let f = r.frame;
        let fin = |v: f32| (!v.is_nan()).then_some(v);
        let cells = [
            kebab(&r.event),
            r.t.to_string(),
            num(fin(r.x)),
            num(fin(r.z)),
            r.yaw.to_string(),
            f.and_then(|f| f.decision)
                .map(|d| kebab(&d))
                .unwrap_or_default(),
            num(f.map(|f| f.gains.translation)),
            num(f.map(|f| f.gains.curvature)),
            num(f.map(|f| f.gains.rotation)),
            f.map(|f| kebab(&f.reset)).unwrap_or_default(),
            num(f.and_then(|f| f.reset_target)),
            num(f.and_then(|f| f.reset_turn)),
            num(f.map(|f| f.transform.rotation)),
            num(f.map(|f| f.transform.translation.x)),
            num(f.map(|f| f.transform.translation.y)),
            num(f.map(|f| f.virt_pos.x)),
            num(f.map(|f| f.virt_pos.y)),
            num(f.map(|f| f.virt_heading)),
        ];
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

fn virtual_track_csv(rows: &[LogRow]) -> String {
    let mut out = String::new();
    for f in rows.iter().filter_map(|r| r.frame) {
        if f.decision.is_some() {
            out.push_str(&format!("{}, {}\n", f.virt_pos.x, f.virt_pos.y));
        }
    }
    out
}

/// A session log read back: the scenario it ran and its rows.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionLog {
    pub scenario: Scenario,
    pub rows: Vec<LogRow>,
}

impl SessionLog {
    /// Reads a log file's contents, JSON or CSV (told apart by the first character); a
    /// problem names the line or the field.
    pub fn parse(text: &str) -> Result<Self, Error> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        if text.trim_start().starts_with('{') {
            Self::parse_json(text)
        } else {
            Self::parse_csv(text)
        }
    }

    fn parse_json(text: &str) -> Result<Self, Error> {
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct File {
            format: String,
            scenario: String,
            rows: Vec<JsonRow>,
        }
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct JsonRow {
            event: LogEvent,
            t: f64,
            x: Option<f32>,
            z: Option<f32>,
            yaw: f32,
            #[serde(default)]
            frame: Option<Frame>,
        }
        let f: File = serde_json::from_str(text)
            .map_err(|e| Error::invalid("log", format!("not a session log: {e}")))?;
        check_format(&f.format)?;
        if f.rows.len() > MAX_LOG_ROWS {
            return Err(Error::invalid(
                "rows",
                format!("{} rows: at most {MAX_LOG_ROWS}", f.rows.len()),
            ));
        }
        Ok(SessionLog {
            scenario: Scenario::from_toml(&f.scenario)?,
            rows: f
                .rows
                .into_iter()
                .map(|r| LogRow {
                    event: r.event,
                    t: r.t,
                    x: r.x.unwrap_or(f32::NAN),
                    z: r.z.unwrap_or(f32::NAN),
                    yaw: r.yaw,
                    frame: r.frame,
                })
                .collect(),
        })
    }

    fn parse_csv(text: &str) -> Result<Self, Error> {
        let mut lines = text.lines().enumerate();
        let first = lines.next().map(|(_, l)| l.trim()).unwrap_or("");
        check_format(first.strip_prefix("# ").unwrap_or(first))?;
        let mut toml = String::new();
        let mut rows = Vec::new();
        let mut header_seen = false;
        for (i, line) in lines {
            let at = || format!("line {}", i + 1);
            if !header_seen {
                if let Some(l) = line.strip_prefix('#') {
                    toml.push_str(l.strip_prefix(' ').unwrap_or(l));
                    toml.push('\n');
                    continue;
                }
                if line.trim() != LOG_CSV_HEADER {
                    return Err(Error::invalid(
                        at(),
                        format!("expected the header '{LOG_CSV_HEADER}'"),
                    ));
                }
                header_seen = true;
                continue;
            }
            if line.trim().is_empty() {
                continue;
            }
            if rows.len() >= MAX_LOG_ROWS {
                return Err(Error::invalid(
                    at(),
                    format!("more than {MAX_LOG_ROWS} rows"),
                ));
            }
            rows.push(csv_row(line).map_err(|m| Error::invalid(at(), m))?);
        }
        if !header_seen {
            return Err(Error::invalid("log", "no header row"));
        }
        Ok(SessionLog {
            scenario: Scenario::from_toml(&toml)?,
            rows,
        })
    }
}

fn check_format(f: &str) -> Result<(), Error> {
    if f != LOG_FORMAT {
        return Err(Error::invalid(
            "format",
            format!("'{f}': this build reads {LOG_FORMAT} logs"),
        ));
    }
    Ok(())
}

fn csv_row(line: &str) -> Result<LogRow, String> {
    let c: Vec<&str> = line.split(',').map(str::trim).collect();
    if c.len() != 18 {
        return Err(format!("{} cells, expected 18", c.len()));
    }
    fn parse<T: std::str::FromStr>(s: &str, name: &str) -> Result<T, String> {
        s.parse()
            .map_err(|_| format!("{name}: '{s}' is not a number"))
    }
    fn opt<T: std::str::FromStr>(s: &str, name: &str) -> Result<Option<T>, String> {
        if s.is_empty() {
            Ok(None)
        } else {
            parse(s, name).map(Some)
        }
    }
    fn word<T: serde::de::DeserializeOwned>(s: &str, name: &str) -> Result<T, String> {
        serde_json::from_value(serde_json::Value::String(s.to_string()))
            .map_err(|_| format!("{name}: '{s}' is not one of its words"))
    }
    let event: LogEvent = word(c[0], "event")?;
    let frame = if event == LogEvent::Update {
        let decision: Option<DecisionKind> = if c[5].is_empty() {
            None
        } else {
            Some(word(c[5], "decision")?)
        };
        Some(Frame {
            t: parse(c[1], "t")?,
            decision,
            gains: crate::sim::driven::Held {
                translation: parse(c[6], "translation")?,
                curvature: parse(c[7], "curvature")?,
                rotation: parse(c[8], "rotation")?,
            },
            reset: word::<ResetPhase>(c[9], "reset")?,
            reset_target: opt(c[10], "reset_target")?,
            reset_turn: opt(c[11], "reset_turn")?,
            transform: crate::sim::driven::WorldTransform {
                rotation: parse(c[12], "world_rotation")?,
                translation: Vec2::new(parse(c[13], "world_x")?, parse(c[14], "world_z")?),
            },
            virt_pos: Vec2::new(parse(c[15], "virt_x")?, parse(c[16], "virt_z")?),
            virt_heading: parse(c[17], "virt_heading")?,
        })
    } else {
        None
    };
    Ok(LogRow {
        event,
        t: parse(c[1], "t")?,
        x: opt(c[2], "x")?.unwrap_or(f32::NAN),
        z: opt(c[3], "z")?.unwrap_or(f32::NAN),
        yaw: parse(c[4], "yaw")?,
        frame,
    })
}

/// Where a replay first differs from its log.
#[derive(Clone, Debug, PartialEq)]
pub struct Mismatch {
    /// The row (0-based) and its time.
    pub row: usize,
    pub t: f64,
    pub what: String,
}

impl std::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "frame {} (t = {} s): {}", self.row, self.t, self.what)
    }
}

/// The first field in which two frames differ (bits of every number), if any. The values are
/// written out only for that field: a replay compares every frame.
pub fn frame_difference(logged: &Frame, replayed: &Frame) -> Option<String> {
    let (l, r) = (logged, replayed);
    let bits = |v: f32| v.to_bits();
    let obits = |v: Option<f32>| v.map(f32::to_bits);
    let shown = |a: String, b: String| (a, b);
    let checks: [(&str, bool, &dyn Fn() -> (String, String)); 9] = [
        ("decision", l.decision == r.decision, &|| {
            shown(format!("{:?}", l.decision), format!("{:?}", r.decision))
        }),
        (
            "translation",
            bits(l.gains.translation) == bits(r.gains.translation),
            &|| {
                shown(
                    l.gains.translation.to_string(),
                    r.gains.translation.to_string(),
                )
            },
        ),
        (
            "curvature",
            bits(l.gains.curvature) == bits(r.gains.curvature),
            &|| shown(l.gains.curvature.to_string(), r.gains.curvature.to_string()),
        ),
        (
            "rotation",
            bits(l.gains.rotation) == bits(r.gains.rotation),
            &|| shown(l.gains.rotation.to_string(), r.gains.rotation.to_string()),
        ),
        ("reset", l.reset == r.reset, &|| {
            shown(format!("{:?}", l.reset), format!("{:?}", r.reset))
        }),
        (
            "reset_target",
            obits(l.reset_target) == obits(r.reset_target),
            &|| {
                shown(
                    format!("{:?}", l.reset_target),
                    format!("{:?}", r.reset_target),
                )
            },
        ),
        (
            "world_rotation",
            bits(l.transform.rotation) == bits(r.transform.rotation),
            &|| {
                shown(
                    l.transform.rotation.to_string(),
                    r.transform.rotation.to_string(),
                )
            },
        ),
        (
            "world_translation",
            l.transform.translation.to_array().map(bits)
                == r.transform.translation.to_array().map(bits),
            &|| {
                shown(
                    format!("{:?}", l.transform.translation),
                    format!("{:?}", r.transform.translation),
                )
            },
        ),
        (
            "virt_heading",
            bits(l.virt_heading) == bits(r.virt_heading),
            &|| shown(l.virt_heading.to_string(), r.virt_heading.to_string()),
        ),
    ];
    checks.into_iter().find(|c| !c.1).map(|(name, _, values)| {
        let (a, b) = values();
        format!("{name} {a} logged, {b} replayed")
    })
}

/// Feeds a log's inputs to `session` (new, built from the log's scenario) and compares every
/// update's frame with the logged one; the first difference, or the frames replayed.
pub fn replay(session: &mut Session, log: &SessionLog) -> Result<Result<usize, Mismatch>, Error> {
    let mut n = 0;
    for (i, r) in log.rows.iter().enumerate() {
        let pose = HeadPose::new(r.t, r.x, r.z, r.yaw);
        let mismatch = |what: String| Mismatch {
            row: i,
            t: r.t,
            what,
        };
        match r.event {
            LogEvent::Resync => {
                if let Err(e) = session.resync(pose) {
                    return Ok(Err(mismatch(format!("the resync failed: {e}"))));
                }
            }
            LogEvent::Target => {
                let t = (!r.x.is_nan()).then(|| Vec2::new(r.x, r.z));
                if let Err(e) = session.set_target(t) {
                    return Ok(Err(mismatch(format!("the target failed: {e}"))));
                }
            }
            LogEvent::Update => {
                let Some(logged) = r.frame else {
                    return Ok(Err(mismatch("the update row has no frame".into())));
                };
                let f = match session.update(pose) {
                    Ok(f) => f,
                    Err(e) => return Ok(Err(mismatch(format!("the update failed: {e}")))),
                };
                if let Some(d) = frame_difference(&logged, &f) {
                    return Ok(Err(mismatch(d)));
                }
                n += 1;
            }
        }
    }
    Ok(Ok(n))
}
