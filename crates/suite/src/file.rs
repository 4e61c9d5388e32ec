//! The benchmark suite file (`suites/rdw-2027.toml`): rows (named controllers), rooms, paths
//! and the listed cells, parsed with serde (unknown keys rejected) and checked up front, so a
//! bad file fails before any walk with one line naming the field.

use rdw_core::scenario::{RoomKind, RoomSpec, VirtualSpec};
use rdw_core::{ControllerSpec, Error, Registry, Scenario};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The walking speed every suite states: the simulation's step is 0.1 m per 0.1 s.
pub const WALKING_SPEED_MPS: f64 = 1.0;

/// The least number of legs of its path model a replicate holds (rdw-2027.3 on): a 2 km
/// long-walk replicate held about two, so its seeds barely differed.
pub const MIN_LEGS: f64 = 20.0;

/// The least seeds of a cell of a suite of `rows` rows under rdw-2027.3's rules: the smallest
/// exact two-sided Wilcoxon p of n pairs, 2 / 2^n, must pass Holm's first step over the
/// `rows - 1` rows tested against the baseline at `alpha` (at 0.05, 10 pairs for up to 25
/// rows).
pub fn min_seeds_for(rows: usize, alpha: f64) -> u64 {
    let tested = rows.saturating_sub(1).max(1) as f64;
    (5..=64u64)
        .find(|&n| 2f64.powi(1 - n as i32) * tested < alpha)
        .unwrap_or(64)
}

/// The least number of seeds a generated-path cell may have: with 5 the smallest exact
/// two-sided Wilcoxon p-value is 0.0625, with 15 it is 6e-5.
pub const MIN_SEEDS: u64 = 15;

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteFile {
    /// "rdw-2027.1": a change of any cell, row or setting makes a new version.
    pub version: String,
    #[serde(default)]
    pub description: String,
    /// The row every other row is compared with (paired Wilcoxon, Holm over rows).
    pub baseline: String,
    /// Why that row is the baseline (the reports print it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baseline_reason: Option<String>,
    /// Must be 1.0 (stated so the times between resets can be read as seconds).
    pub walking_speed_mps: f64,
    pub stats: StatsSettings,
    pub controllers: Vec<Row>,
    pub rooms: Vec<RoomDef>,
    pub paths: Vec<PathDef>,
    pub cells: Vec<CellGroup>,
    pub quick: Quick,
    /// What runs the `rl:` rows' forward passes: "auto" (our own exports in rdw-policy's
    /// plain loops, the same bits natively and in the page; from rdw-2027.3) or "tract" (the
    /// default, so rdw-2027.1 and rdw-2027.2, measured with tract, keep reproducing).
    #[serde(default)]
    pub rl_engine: Option<String>,
    /// The rules the suite is measured with (`crate::Rules`): "rdw-2027.3", or absent for
    /// rdw-2027.1 and rdw-2027.2's.
    #[serde(default)]
    pub rules: Option<String>,
}

/// The prefix an `rl:` row runs under for the suite's `rl_engine` (see `SuiteFile`).
fn engine_prefix(engine: Option<&str>) -> Result<&'static str, Error> {
    match engine.unwrap_or("tract") {
        "tract" => Ok("rl-tract:"),
        "auto" => Ok("rl:"),
        e => Err(inv(
            "rl_engine",
            format!("unknown '{e}' (allowed: auto, tract)"),
        )),
    }
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StatsSettings {
    /// Bootstrap resamples for every interval.
    pub bootstrap: usize,
    /// Seed of the bootstrap (mixed with each statistic's name).
    pub seed: u64,
    /// Family-wise significance level (after Holm).
    pub alpha: f64,
}

/// A row: a preset, a whole redirector, or three named parts.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Row {
    pub name: String,
    /// "heuristic", "field" or "learned" (`--controllers @learned` selects a group).
    pub group: String,
    #[serde(default)]
    pub preset: Option<String>,
    #[serde(default)]
    pub redirector: Option<String>,
    #[serde(default)]
    pub translation: Option<String>,
    #[serde(default)]
    pub reset: Option<String>,
    #[serde(default)]
    pub curvature: Option<String>,
    /// Degrees per second the walker turns at for this row (OpenRDW's walker: 90; absent:
    /// the paper's instant turn), so a method can be run as its authors' simulator ran it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turn_speed: Option<f32>,
    /// The cells a learned row was trained on (cell-id patterns, `*` for any text, e.g.
    /// "15x15-*/random/*"): the reports mark them, so a learned row is not judged at home
    /// unseen.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub in_distribution: Vec<String>,
    /// What a reader must know about the row (e.g. why it still has reset storms).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

impl Row {
    /// Whether `cell` (an id) is one this row was trained on (`in_distribution`).
    pub fn trained_in(&self, cell: &str) -> bool {
        self.in_distribution.iter().any(|p| glob(p, cell))
    }
}

/// `*`-only glob matching (what `in_distribution` patterns need; no crate for one loop).
fn glob(pattern: &str, text: &str) -> bool {
    let mut parts = pattern.split('*');
    let first = parts.next().unwrap_or_default();
    let Some(mut rest) = text.strip_prefix(first) else {
        return false;
    };
    let parts: Vec<&str> = parts.collect();
    let Some((last, middle)) = parts.split_last() else {
        return rest.is_empty();
    };
    for m in middle {
        match rest.find(m) {
            Some(i) => rest = &rest[i + m.len()..],
            None => return false,
        }
    }
    rest.len() >= last.len() && rest.ends_with(last)
}

pub const GROUPS: [&str; 3] = ["heuristic", "field", "learned"];

/// A physical room: a shape (rect, L, T, cross, polygon, user-study) and random obstacles,
/// or a room file (`room_file`, instead of `shape` and its sizes).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RoomDef {
    pub name: String,
    /// The leaderboard's room family ("15x15", "square", "shape", "user-study").
    pub family: String,
    /// The outline; absent when `room_file` gives the room.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape: Option<String>,
    /// A room file (`rooms/held-out/h01.toml`, relative to the suite file; the format
    /// `--room-file` reads): its room and fixed obstacles, nothing else (a key a room cannot
    /// hold, such as `steps`, is refused). The cell's buffer replaces the file's. Its
    /// SHA-256 is recorded as the input `rooms.NAME` (`Suite::input_hashes`), so a changed
    /// file is refused as a changed model is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub room_file: Option<String>,
    #[serde(default)]
    pub width: Option<f32>,
    #[serde(default)]
    pub depth: Option<f32>,
    #[serde(default)]
    pub size: Option<f32>,
    #[serde(default)]
    pub polygon: Vec<[f32; 2]>,
    /// Random 2.5 m squares re-placed every 1,000 steps (the paper's).
    #[serde(default)]
    pub obstacles: usize,
    /// The room is this many separate rooms of its shape (OpenRDW2's separate spaces, Xu et
    /// al. 2023), one user each at its centre, every reset everyone's (rdw-2027.4 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub separate: Option<usize>,
    /// Moving obstacles (`[[rooms.moving]]`, the scenario's `[[obstacles.moving]]`; with
    /// `separate`, every room gets them; rdw-2027.4 on).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub moving: Vec<rdw_core::scenario::MovingSpec>,
}

/// A path: a generated model over seeds, or a folder of recorded walks (one replicate each).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PathDef {
    pub name: String,
    /// A generated path model (random, office, exploration-small, exploration-large, long-walk).
    #[serde(default)]
    pub model: Option<String>,
    /// Seeds 1..=seeds, the same for every row (paired).
    #[serde(default)]
    pub seeds: Option<u64>,
    /// A folder of recorded walks, relative to the suite file; each walk is one replicate.
    #[serde(default)]
    pub walks: Option<String>,
    /// How many walks the folder must hold (a frozen suite notices missing data).
    #[serde(default)]
    pub count: Option<usize>,
    /// The seed of the obstacle draws of a walk's run.
    #[serde(default)]
    pub seed: Option<u64>,
    /// Physical kilometres per run (a recorded walk loops until then).
    pub distance_km: f64,
}

/// Listed cells: every room x path x buffer of this entry (the file lists the combinations;
/// nothing is crossed beyond one entry).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CellGroup {
    pub rooms: Vec<String>,
    pub paths: Vec<String>,
    pub buffers: Vec<f32>,
    /// A virtual layout preset ("open", "maze", ...), or `file:PATH`: a room file (relative to
    /// the suite file) read as the virtual layout (`VirtualLayoutSpec::from_room_file`), its
    /// SHA-256 recorded as the input `virtual.PATH`. The file's name must start with `v-`:
    /// it names the cells, `ROOM/PATH/bBUFFER/v-NAME` (a preset's are `.../vNAME`).
    #[serde(default = "open", rename = "virtual")]
    pub virtual_world: String,
    /// The first this many of each generated path's seeds only (e.g. 10 of 15 in the held-out
    /// rooms): fewer runs where many rooms carry the spread, the same runs as the path's first
    /// seeds elsewhere. At least what the paired test needs (`min_seeds_for`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<u64>,
    /// Users walking each room at once, one cell per count (rdw-2027.4 on): placed evenly on
    /// a circle of half the room's inradius facing its centre (`crowd.placement = circle`),
    /// reset at each other by OpenRDW's rule. A `separate` room takes one user per room (its
    /// count, the default); a room with `moving` obstacles and no count walks one user. The
    /// cells are `ROOM/PATH/bBUFFER/uN`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub users: Vec<usize>,
}

/// A suite file that extends another (`extends = "rdw-2027.3.toml"`, rdw-2027.4): the base's
/// rows, statistics, baseline and settings, its rooms, paths, cells and quick cells, then
/// this file's rows, rooms, paths, cells and quick cells after them; its own version, description
/// and rules. The base stays as it is (a frozen version), and its cells are this version's
/// too, walked the same way (same ids, scenarios and seeds). The base sits in the same
/// folder (its relative paths, models, walks and room files, stay right) and extends none.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Extension {
    extends: String,
    version: String,
    #[serde(default)]
    description: String,
    rules: Option<String>,
    /// Rows this version adds after the base's (new models, issue 28); a name the base has
    /// is refused.
    #[serde(default)]
    controllers: Vec<Row>,
    #[serde(default)]
    rooms: Vec<RoomDef>,
    #[serde(default)]
    paths: Vec<PathDef>,
    #[serde(default)]
    cells: Vec<CellGroup>,
    #[serde(default)]
    quick: Option<ExtensionQuick>,
}

/// The quick cells an extension adds to its base's.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExtensionQuick {
    cells: Vec<String>,
}

impl Extension {
    /// The extension a file's text is, or None when it has no `extends` key.
    fn parse(text: &str, origin: &str) -> Result<Option<Extension>, Error> {
        let has = match toml::from_str::<toml::Table>(text) {
            Ok(t) => t.contains_key("extends"),
            // Not TOML: SuiteFile::parse names the line.
            Err(_) => false,
        };
        if !has {
            return Ok(None);
        }
        toml::from_str(text).map(Some).map_err(|e| {
            let msg = e.message().replace('\n', " ");
            let at = e
                .span()
                .map(|s| format!(" (line {})", text[..s.start].lines().count().max(1)))
                .unwrap_or_default();
            inv(format!("suite {origin}"), format!("{msg}{at}"))
        })
    }

    /// The whole suite file (the base with this file's additions) and the base's SHA-256.
    fn merged(self, folder: &Path) -> Result<(SuiteFile, String), Error> {
        if self.extends.is_empty() || self.extends.contains(['/', '\\']) {
            return Err(inv(
                "extends",
                format!(
                    "'{}' must name a suite file in the same folder",
                    self.extends
                ),
            ));
        }
        let path = folder.join(&self.extends);
        let bytes = std::fs::read(&path)
            .map_err(|e| inv("extends", format!("cannot read {}: {e}", path.display())))?;
        let text = String::from_utf8(bytes.clone())
            .map_err(|_| inv("extends", format!("{} is not UTF-8", path.display())))?;
        let origin = path.display().to_string();
        if Extension::parse(&text, &origin)?.is_some() {
            return Err(inv(
                "extends",
                format!(
                    "{} extends another file: extend a whole suite",
                    self.extends
                ),
            ));
        }
        let mut file = SuiteFile::parse(&text, &origin)?;
        if self.version == file.version {
            return Err(inv(
                "version",
                format!("'{}' is the base's version: give a new one", self.version),
            ));
        }
        let (mine, theirs) = (
            crate::Rules::of(self.rules.as_deref())?,
            crate::Rules::of(file.rules.as_deref())?,
        );
        // The base's cells must walk as the base walks them: the same rules, or rdw-2027.4
        // over rdw-2027.3 (which measures one user as rdw-2027.3 does).
        let same =
            mine == theirs || (theirs == crate::Rules::V2027_3 && mine == crate::Rules::V2027_4);
        if !same {
            return Err(inv(
                "rules",
                "an extension keeps its base's rules (or rdw-2027.4 over rdw-2027.3)",
            ));
        }
        file.version = self.version;
        file.description = self.description;
        file.rules = self.rules;
        for r in &self.controllers {
            if file.controllers.iter().any(|b| b.name == r.name) {
                return Err(inv(
                    "controllers",
                    format!("'{}' is a row of the base: name a new row", r.name),
                ));
            }
        }
        file.controllers.extend(self.controllers);
        file.rooms.extend(self.rooms);
        file.paths.extend(self.paths);
        file.cells.extend(self.cells);
        if let Some(q) = self.quick {
            file.quick.cells.extend(q.cells);
        }
        Ok((file, sha256_hex(&bytes)))
    }
}

/// The prefix of a `virtual` that names a layout file.
pub const VIRTUAL_FILE: &str = "file:";

fn open() -> String {
    "open".into()
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Quick {
    /// Cell ids ("ROOM/PATH/bBUFFER") of the quick subset (the same runs as the full suite).
    pub cells: Vec<String>,
    /// In the quick subset, every n-th recorded walk only (1 = all), so it stays fast; the
    /// runs are the full suite's runs of those walks.
    #[serde(default = "one")]
    pub walks_every: usize,
}

fn one() -> usize {
    1
}

/// One replicate of a cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Replicate {
    /// "s3" for seed 3; a walk's folder relative to the walks folder.
    pub id: String,
    pub seed: u64,
    /// The walk's folder, for recorded walks.
    pub walk: Option<PathBuf>,
}

/// A cell, expanded: its id, room family and the scenario without controller and seed.
#[derive(Clone, Debug)]
pub struct Cell {
    pub id: String,
    pub room: String,
    pub family: String,
    pub path: String,
    pub buffer: f32,
    pub scenario: Scenario,
    pub replicates: Vec<Replicate>,
    /// The files the cell's scenario was read from besides the suite file: (the input's
    /// name, `rooms.NAME` or `virtual.PATH`, and the file), hashed by `Suite::input_hashes`.
    pub files: Vec<(String, PathBuf)>,
    /// Users walking at once: 1, or a crowd cell's count (rdw-2027.4; its scenario
    /// `is_crowd`, walked by `Registry::crowd`).
    pub users: usize,
}

impl Cell {
    /// Whether the cell walks a crowd (several users, separate rooms or moving obstacles).
    pub fn is_crowd(&self) -> bool {
        self.scenario.is_crowd()
    }
}

/// A suite, checked: rows with their specs, cells expanded, the file's hash.
#[derive(Clone, Debug)]
pub struct Suite {
    pub file: SuiteFile,
    pub path: PathBuf,
    pub sha256: String,
    pub rows: Vec<(Row, ControllerSpec)>,
    pub cells: Vec<Cell>,
    /// The rules the file names (`crate::Rules`).
    pub rules: crate::Rules,
}

impl SuiteFile {
    /// Parses a suite file's text (`origin` names it in errors); unknown keys are refused.
    pub fn parse(text: &str, origin: &str) -> Result<SuiteFile, Error> {
        toml::from_str(text).map_err(|e| {
            let msg = e.message().replace('\n', " ");
            let at = e
                .span()
                .map(|s| format!(" (line {})", text[..s.start].lines().count().max(1)))
                .unwrap_or_default();
            inv(format!("suite {origin}"), format!("{msg}{at}"))
        })
    }

    /// Checks the version, walking speed and statistics settings.
    pub fn check_settings(&self) -> Result<(), Error> {
        if self.version.trim().is_empty() || self.version.contains(char::is_whitespace) {
            return Err(inv(
                "version",
                "must be a name without spaces, e.g. rdw-2027.1",
            ));
        }
        if self.walking_speed_mps != WALKING_SPEED_MPS {
            return Err(inv(
                "walking_speed_mps",
                format!(
                    "must be {WALKING_SPEED_MPS} (the simulation walks 0.1 m per 0.1 s), got {}",
                    self.walking_speed_mps
                ),
            ));
        }
        let st = &self.stats;
        if !(100..=100_000).contains(&st.bootstrap) {
            return Err(inv(
                "stats.bootstrap",
                format!("{} resamples, allowed 100 to 100000", st.bootstrap),
            ));
        }
        if !(st.alpha > 0.0 && st.alpha < 0.5) {
            return Err(inv(
                "stats.alpha",
                format!("{} is not in (0, 0.5)", st.alpha),
            ));
        }
        Ok(())
    }

    /// The rows with the controller each names, checked (names, groups, one kind of spec, the
    /// baseline among them). `rl` maps an `rl:FILE` name to the one the registry resolves (the
    /// CLI: relative to the suite file; the page: the bundled model's name).
    pub fn row_specs(
        &self,
        reg: &Registry,
        rl: impl Fn(&str) -> String,
    ) -> Result<Vec<(Row, ControllerSpec)>, Error> {
        let prefix = engine_prefix(self.rl_engine.as_deref())?;
        let rules = crate::Rules::of(self.rules.as_deref())?;
        let rl = |name: &str| {
            let n = rl(name);
            match n.strip_prefix("rl:") {
                Some(f) => format!("{prefix}{f}"),
                None => n,
            }
        };
        // Rows.
        let mut rows = Vec::new();
        for (i, r) in self.controllers.iter().enumerate() {
            let f = |k: &str| format!("controllers[{i}].{k}");
            if r.name.is_empty()
                || r.name.contains([',', '/', '|', '@'])
                || r.name.contains(char::is_whitespace)
            {
                return Err(inv(
                    f("name"),
                    format!("'{}' must be non-empty without spaces , / | @", r.name),
                ));
            }
            if rows
                .iter()
                .any(|(o, _): &(Row, ControllerSpec)| o.name == r.name)
            {
                return Err(inv(f("name"), format!("'{}' is given twice", r.name)));
            }
            if !GROUPS.contains(&r.group.as_str()) {
                return Err(inv(
                    f("group"),
                    format!("'{}' (allowed: {})", r.group, GROUPS.join(", ")),
                ));
            }
            let parts = [&r.translation, &r.reset, &r.curvature];
            let n_parts = parts.iter().filter(|p| p.is_some()).count();
            let spec = match (&r.preset, &r.redirector, n_parts) {
                (Some(p), None, 0) => reg
                    .controller_spec(rules.resolve(None, p))
                    .map_err(|e| inv(f("preset"), e.to_string()))?,
                (None, Some(w), 0) => ControllerSpec::whole(&rl(w)),
                (None, None, 3) => ControllerSpec::parts(
                    &rl(r.translation.as_deref().unwrap_or_default()),
                    &rl(r.reset.as_deref().unwrap_or_default()),
                    &rl(r.curvature.as_deref().unwrap_or_default()),
                ),
                _ => {
                    return Err(inv(
                        f("name"),
                        format!(
                            "'{}' needs exactly one of: preset, redirector, or all three of translation, reset, curvature",
                            r.name
                        ),
                    ));
                }
            };
            if let Some(w) = r.turn_speed
                && !(rdw_core::scenario::MIN_TURN_SPEED..=rdw_core::scenario::MAX_TURN_SPEED)
                    .contains(&w)
            {
                return Err(inv(
                    f("turn_speed"),
                    format!(
                        "{w} deg/s, allowed {} to {}",
                        rdw_core::scenario::MIN_TURN_SPEED,
                        rdw_core::scenario::MAX_TURN_SPEED
                    ),
                ));
            }
            // Each name as this suite's version means it (a legacy `2to1` is `2to1-paper`).
            let spec = rules.resolve_spec(&spec);
            rows.push((r.clone(), spec));
        }
        if rows.is_empty() {
            return Err(inv("controllers", "the suite has no rows"));
        }
        if !rows.iter().any(|(r, _)| r.name == self.baseline) {
            return Err(inv(
                "baseline",
                format!("'{}' is not a row of [[controllers]]", self.baseline),
            ));
        }
        Ok(rows)
    }
}

impl PathDef {
    /// The replicates of a generated path model: seeds 1..=seeds, checked (`f` names fields).
    /// Under `Rules::V2027_3` (issue 24) a replicate must hold at least `MIN_LEGS` legs even
    /// at the smallest translation gain, and `MIN_SEEDS` gives way to what the test needs:
    /// enough pairs that the smallest exact p (2 / 2^n) survives Holm over the other rows.
    fn generated(
        &self,
        m: &str,
        f: &dyn Fn(&str) -> String,
        rules: crate::Rules,
        rows: usize,
        alpha: f64,
    ) -> Result<Vec<Replicate>, Error> {
        let model =
            rdw_core::PathModel::from_name(m).map_err(|e| inv(f("model"), e.to_string()))?;
        if rules.v3_metrics() {
            let legs = self.distance_km * 1000.0 * rdw_core::units::MIN_TRANSLATION as f64
                / model.longest_leg() as f64;
            if legs < MIN_LEGS {
                return Err(inv(
                    f("distance_km"),
                    format!(
                        "{} km holds at least {legs:.1} legs of '{m}' (up to {} m each at g_T {}); a replicate needs {MIN_LEGS}",
                        self.distance_km,
                        model.longest_leg(),
                        rdw_core::units::MIN_TRANSLATION
                    ),
                ));
            }
        }
        if m == "straight" {
            return Err(inv(
                f("model"),
                "a straight line is not one of the paper's path models",
            ));
        }
        let seeds = self
            .seeds
            .ok_or_else(|| inv(f("seeds"), "a generated path needs seeds"))?;
        let min_seeds = if rules.v3_metrics() {
            min_seeds_for(rows, alpha)
        } else {
            MIN_SEEDS
        };
        if !(min_seeds..=10_000).contains(&seeds) {
            return Err(inv(
                f("seeds"),
                format!(
                    "{seeds} seeds, allowed {min_seeds} to 10000 (fewer cannot give a small exact Wilcoxon p-value)"
                ),
            ));
        }
        if self.count.is_some() || self.seed.is_some() {
            return Err(inv(
                f("count"),
                "count and seed belong to recorded walks (walks = ...)",
            ));
        }
        Ok((1..=seeds)
            .map(|k| Replicate {
                id: format!("s{k}"),
                seed: k,
                walk: None,
            })
            .collect())
    }
}

/// A cell's scenario: the room, its obstacles, reset buffer and virtual world of `room`, the
/// path `model` walked for `p`'s distance, all else the defaults (start, turns); the row's
/// controller and the replicate's seed come in `Suite::scenario`.
fn cell_scenario(room: &Scenario, p: &PathDef, model: &str) -> Scenario {
    Scenario {
        room: room.room.clone(),
        obstacles: room.obstacles.clone(),
        spaces: room.spaces.clone(),
        crowd: room.crowd.clone(),
        reset_buffer: room.reset_buffer,
        virtual_world: room.virtual_world.clone(),
        distance_km: Some(p.distance_km),
        path: model.to_string(),
        ..Scenario::default()
    }
}

/// A room's crowd settings (rdw-2027.4): `separate` copies of its room and fixed obstacles
/// as `[[spaces]]` (one user each, the count `user_count` gives), and its `moving` obstacles
/// (in every copy). Refused under earlier rules, naming the field.
fn crowd_room(
    s: &mut Scenario,
    r: &RoomDef,
    rules: crate::Rules,
    f: &dyn Fn(&str) -> String,
) -> Result<(), Error> {
    if !rules.crowd_cells() {
        if r.separate.is_some() {
            return Err(inv(
                f("separate"),
                "separate rooms need rules = \"rdw-2027.4\"",
            ));
        }
        if !r.moving.is_empty() {
            return Err(inv(
                f("moving"),
                "moving obstacles need rules = \"rdw-2027.4\"",
            ));
        }
        return Ok(());
    }
    let copies = r.separate.unwrap_or(1);
    if r.separate.is_some() && !(2..=rdw_core::scenario::crowd::MAX_SPACES + 1).contains(&copies) {
        return Err(inv(
            f("separate"),
            format!(
                "{copies} rooms, allowed 2 to {}",
                rdw_core::scenario::crowd::MAX_SPACES + 1
            ),
        ));
    }
    if copies > 1 && r.obstacles > 0 {
        return Err(inv(
            f("separate"),
            "separate rooms take fixed obstacles (a room file), not random ones",
        ));
    }
    s.spaces = (1..copies)
        .map(|_| rdw_core::scenario::SpaceSpec {
            room: s.room.clone(),
            obstacles: s.obstacles.fixed.clone(),
        })
        .collect();
    if let Some(i) = r.moving.iter().position(|m| m.space != 0) {
        return Err(inv(
            format!("{}[{i}].space", f("moving")),
            "a suite room's moving obstacles give no space (with separate, every room gets them)",
        ));
    }
    s.obstacles.moving = (0..copies)
        .flat_map(|k| {
            r.moving
                .iter()
                .map(move |m| rdw_core::scenario::MovingSpec {
                    space: k,
                    ..m.clone()
                })
        })
        .collect();
    Ok(())
}

/// The users of each cell an entry makes in room `rs` (`CellGroup::users`): `None`, the
/// one-user cell; `Some(n)`, a crowd cell of n users.
fn user_counts(
    g: &CellGroup,
    rs: &Scenario,
    rules: crate::Rules,
    f: &dyn Fn(&str) -> String,
) -> Result<Vec<Option<usize>>, Error> {
    if !g.users.is_empty() && !rules.crowd_cells() {
        return Err(inv(f("users"), "several users need rules = \"rdw-2027.4\""));
    }
    let separate = rs.spaces.len() + 1;
    if separate > 1 {
        if let Some(n) = g.users.iter().find(|&&n| n != separate) {
            return Err(inv(
                f("users"),
                format!("{n} users in {separate} separate rooms: one user each, {separate}"),
            ));
        }
        return Ok(vec![Some(separate)]);
    }
    let moving = !rs.obstacles.moving.is_empty();
    if g.users.is_empty() {
        return Ok(vec![moving.then_some(1)]);
    }
    g.users
        .iter()
        .map(|&n| {
            if !(1..=rdw_core::scenario::crowd::MAX_USERS).contains(&n) {
                Err(inv(
                    f("users"),
                    format!("{n} users, allowed 1 to {}", rdw_core::scenario::crowd::MAX_USERS),
                ))
            } else if n == 1 && !moving {
                Err(inv(
                    f("users"),
                    "1 user in a room without moving obstacles is the one-user cell: leave users out",
                ))
            } else {
                Ok(Some(n))
            }
        })
        .collect()
}

/// The room family of rooms no committed model was trained in (rdw-2027.3): the reports give
/// each row's rank on it alone.
pub const HELD_OUT: &str = "held-out";

/// The room name of "rank for my room" cells (`my-room/PATH/bBUFFER`).
pub const MY_ROOM: &str = "my-room";

fn inv(field: impl Into<String>, msg: impl Into<String>) -> Error {
    Error::invalid(field, msg)
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    hex(&sha2::Sha256::digest(bytes))
}

/// Buffer as written in a cell id: 0, 0.2, 0.4.
pub fn buffer_label(b: f32) -> String {
    format!("{b}")
}

impl Suite {
    /// Reads and checks a suite file. Every error is one line naming the field.
    pub fn load(path: &Path, reg: &Registry) -> Result<Suite, Error> {
        let bytes = std::fs::read(path)
            .map_err(|e| inv("suite", format!("cannot read {}: {e}", path.display())))?;
        let text = String::from_utf8(bytes.clone())
            .map_err(|_| inv("suite", format!("{} is not UTF-8", path.display())))?;
        let origin = path.display().to_string();
        let base = path.parent().unwrap_or(Path::new("."));
        let Some(ext) = Extension::parse(&text, &origin)? else {
            let file = SuiteFile::parse(&text, &origin)?;
            return Self::check(file, path, base, sha256_hex(&bytes), reg);
        };
        let (file, base_sha) = ext.merged(base)?;
        // Both files fix the runs: the hash of this file's hash and the base file's.
        let sha = sha256_hex(format!("{}\n{base_sha}\n", sha256_hex(&bytes)).as_bytes());
        Self::check(file, path, base, sha, reg)
    }

    fn check(
        file: SuiteFile,
        path: &Path,
        base: &Path,
        sha256: String,
        reg: &Registry,
    ) -> Result<Suite, Error> {
        file.check_settings()?;
        let rules = crate::Rules::of(file.rules.as_deref())?;
        let rows = file.row_specs(reg, |name| rel_rl(name, base))?;
        // Rooms.
        let mut rooms = Vec::new();
        let mut room_files: Vec<Option<PathBuf>> = Vec::new();
        for (i, r) in file.rooms.iter().enumerate() {
            let f = |k: &str| format!("rooms[{i}].{k}");
            if r.name.is_empty()
                || r.name.contains(['/', '|', ','])
                || rooms.iter().any(|(n, _): &(String, Scenario)| *n == r.name)
            {
                return Err(inv(
                    f("name"),
                    format!("'{}' is empty, repeated or holds / | ,", r.name),
                ));
            }
            if r.family.is_empty() {
                return Err(inv(f("family"), "must not be empty"));
            }
            if r.obstacles > 10 {
                return Err(inv(
                    f("obstacles"),
                    format!("{} random obstacles, at most 10", r.obstacles),
                ));
            }
            let mut s = Scenario::default();
            let shape = match (&r.shape, &r.room_file) {
                (Some(shape), None) => shape.as_str(),
                (None, Some(rf)) => {
                    if r.width.is_some() || r.depth.is_some() || r.size.is_some() {
                        return Err(inv(
                            f("room_file"),
                            "the room file gives the room: no width, depth or size",
                        ));
                    }
                    if !r.polygon.is_empty() {
                        return Err(inv(
                            f("room_file"),
                            "the room file gives the room: no polygon",
                        ));
                    }
                    let path = base.join(rf);
                    let l = read_layout(&path).map_err(|e| inv(f("room_file"), e))?;
                    s.room = l.room;
                    s.obstacles.fixed = l.obstacles;
                    s.obstacles.random = r.obstacles;
                    s.space()
                        .map_err(|e| inv(f("room_file"), format!("{rf}: {e}")))?;
                    crowd_room(&mut s, r, rules, &f)?;
                    rooms.push((r.name.clone(), s));
                    room_files.push(Some(path));
                    continue;
                }
                _ => {
                    return Err(inv(
                        f("shape"),
                        format!("'{}' needs exactly one of shape or room_file", r.name),
                    ));
                }
            };
            match (shape, RoomKind::from_name(shape)) {
                ("user-study", _) => {
                    s.set_room("user-study")?;
                }
                (_, Some(kind)) => {
                    s.room = RoomSpec {
                        shape: kind,
                        width: r.width.unwrap_or(15.0),
                        depth: r.depth.unwrap_or(15.0),
                        size: r.size.unwrap_or(15.0),
                        polygon: r.polygon.clone(),
                    };
                    let (needs, what) = match kind {
                        RoomKind::Rect => {
                            (r.width.is_some() && r.depth.is_some(), "width and depth")
                        }
                        RoomKind::Polygon => (!r.polygon.is_empty(), "polygon = [[x, z], ...]"),
                        _ => (r.size.is_some(), "size"),
                    };
                    if !needs {
                        return Err(inv(f("shape"), format!("'{shape}' needs {what}")));
                    }
                }
                (other, None) => {
                    let names: Vec<String> = RoomKind::ALL.map(RoomKind::name).into();
                    return Err(inv(
                        f("shape"),
                        format!(
                            "unknown shape '{other}' (allowed: {}, user-study)",
                            names.join(", ")
                        ),
                    ));
                }
            }
            s.obstacles.random = r.obstacles;
            s.space().map_err(|e| inv(f("shape"), e.to_string()))?;
            crowd_room(&mut s, r, rules, &f)?;
            rooms.push((r.name.clone(), s));
            room_files.push(None);
        }
        // Paths.
        let mut paths: Vec<(String, Vec<Replicate>, String)> = Vec::new();
        for (i, p) in file.paths.iter().enumerate() {
            let f = |k: &str| format!("paths[{i}].{k}");
            if p.name.is_empty()
                || p.name.contains(['/', '|', ','])
                || paths.iter().any(|(n, _, _)| *n == p.name)
            {
                return Err(inv(
                    f("name"),
                    format!("'{}' is empty, repeated or holds / | ,", p.name),
                ));
            }
            if !(p.distance_km > 0.0 && p.distance_km <= 100.0) {
                return Err(inv(
                    f("distance_km"),
                    format!("{} km, allowed (0, 100]", p.distance_km),
                ));
            }
            match (&p.model, &p.walks) {
                (Some(m), None) => {
                    let reps = p.generated(m, &f, rules, rows.len(), file.stats.alpha)?;
                    paths.push((p.name.clone(), reps, m.clone()));
                }
                (None, Some(w)) => {
                    if p.seeds.is_some() {
                        return Err(inv(
                            f("seeds"),
                            "recorded walks are the replicates: no seeds",
                        ));
                    }
                    let dir = base.join(w);
                    let found = walk_folders(&dir).map_err(|e| inv(f("walks"), e))?;
                    if let Some(c) = p.count
                        && c != found.len()
                    {
                        return Err(inv(
                            f("count"),
                            format!(
                                "{} holds {} walks, the suite expects {c}",
                                dir.display(),
                                found.len()
                            ),
                        ));
                    }
                    let seed = p.seed.unwrap_or(1);
                    let reps = found
                        .into_iter()
                        .map(|(id, d)| Replicate {
                            id,
                            seed,
                            walk: Some(d),
                        })
                        .collect();
                    paths.push((p.name.clone(), reps, "replay".into()));
                }
                _ => {
                    return Err(inv(
                        f("model"),
                        format!("'{}' needs exactly one of model or walks", p.name),
                    ));
                }
            }
        }
        // Cells.
        let mut cells: Vec<Cell> = Vec::new();
        for (i, g) in file.cells.iter().enumerate() {
            let f = |k: &str| format!("cells[{i}].{k}");
            if g.rooms.is_empty() || g.paths.is_empty() || g.buffers.is_empty() {
                return Err(inv(
                    f("rooms"),
                    "rooms, paths and buffers must each list at least one",
                ));
            }
            let (vs, vlabel, vfile) = match g.virtual_world.strip_prefix(VIRTUAL_FILE) {
                Some(rel) => {
                    let path = base.join(rel);
                    let stem = path
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    if !stem.starts_with("v-") || stem.contains(['/', '|', ',', ' ']) {
                        return Err(inv(
                            f("virtual"),
                            format!(
                                "'{rel}': a layout file's name starts with v- and holds no | , or space (it names the cells: .../v-NAME)"
                            ),
                        ));
                    }
                    let l = read_layout(&path).map_err(|e| inv(f("virtual"), e))?;
                    (
                        VirtualSpec::Layout(l),
                        stem,
                        Some((format!("virtual.{rel}"), path)),
                    )
                }
                None => (
                    VirtualSpec::Preset(g.virtual_world.clone()),
                    format!("v{}", g.virtual_world),
                    None,
                ),
            };
            vs.space().map_err(|e| inv(f("virtual"), e.to_string()))?;
            for b in &g.buffers {
                if !(b.is_finite() && (0.0..=1.0).contains(b)) {
                    return Err(inv(f("buffers"), format!("{b} m, allowed 0 to 1")));
                }
            }
            for room in &g.rooms {
                let k = rooms
                    .iter()
                    .position(|(n, _)| n == room)
                    .ok_or_else(|| inv(f("rooms"), format!("'{room}' is not in [[rooms]]")))?;
                let rs = &rooms[k].1;
                let mut files: Vec<(String, PathBuf)> = room_files[k]
                    .iter()
                    .map(|p| (format!("rooms.{room}"), p.clone()))
                    .collect();
                files.extend(vfile.clone());
                let rdef = file
                    .rooms
                    .iter()
                    .find(|r| &r.name == room)
                    .expect("found above");
                for path in &g.paths {
                    let (_, reps, model) = paths
                        .iter()
                        .find(|(n, _, _)| n == path)
                        .ok_or_else(|| inv(f("paths"), format!("'{path}' is not in [[paths]]")))?;
                    let pdef = file
                        .paths
                        .iter()
                        .find(|p| &p.name == path)
                        .expect("found above");
                    let reps = match g.seeds {
                        None => reps.clone(),
                        Some(n) => {
                            let least = min_seeds_for(rows.len(), file.stats.alpha);
                            if reps.iter().any(|r| r.walk.is_some()) {
                                return Err(inv(
                                    f("seeds"),
                                    format!(
                                        "'{path}' is recorded walks: its walks are the replicates"
                                    ),
                                ));
                            }
                            if !(least..=reps.len() as u64).contains(&n) {
                                return Err(inv(
                                    f("seeds"),
                                    format!(
                                        "{n}, allowed {least} (the paired test's least) to {} ('{path}' has {})",
                                        reps.len(),
                                        reps.len()
                                    ),
                                ));
                            }
                            reps[..n as usize].to_vec()
                        }
                    };
                    let counts = user_counts(g, rs, rules, &f)?;
                    for &b in &g.buffers {
                        for &n in &counts {
                            let mut id = format!("{room}/{path}/b{}", buffer_label(b));
                            if !vs.is_open() {
                                id.push_str(&format!("/{vlabel}"));
                            }
                            if let Some(n) = n {
                                id.push_str(&format!("/u{n}"));
                            }
                            if cells.iter().any(|c| c.id == id) {
                                return Err(inv(f("rooms"), format!("cell {id} is listed twice")));
                            }
                            let mut here = rs.clone();
                            here.reset_buffer = b;
                            here.virtual_world = vs.clone();
                            if let Some(n) = n
                                && here.spaces.is_empty()
                            {
                                here.crowd.count = n;
                            }
                            let s = cell_scenario(&here, pdef, model);
                            // The room must leave room for the buffer, and the scenario must build.
                            let mut probe = s.clone();
                            if let Some(w) = reps.first().and_then(|r| r.walk.as_ref()) {
                                probe.path = format!("replay:{}", w.display());
                            }
                            let built = if probe.is_crowd() {
                                reg.crowd(&probe).map(|_| ())
                            } else {
                                reg.sim(&probe).map(|_| ())
                            };
                            built.map_err(|e| inv(f("buffers"), format!("cell {id}: {e}")))?;
                            cells.push(Cell {
                                id,
                                room: room.clone(),
                                family: rdef.family.clone(),
                                path: path.clone(),
                                buffer: b,
                                users: s.user_count(),
                                scenario: s,
                                replicates: reps.clone(),
                                files: files.clone(),
                            });
                        }
                    }
                }
            }
        }
        if cells.is_empty() {
            return Err(inv("cells", "the suite lists no cells"));
        }
        if !(1..=80).contains(&file.quick.walks_every) {
            return Err(inv(
                "quick.walks_every",
                format!("{}, allowed 1 to 80", file.quick.walks_every),
            ));
        }
        if file.quick.cells.is_empty() {
            return Err(inv(
                "quick.cells",
                "lists no cell (--quick would run nothing)",
            ));
        }
        for (i, q) in file.quick.cells.iter().enumerate() {
            if !cells.iter().any(|c| &c.id == q) {
                return Err(inv(
                    format!("quick.cells[{i}]"),
                    format!("'{q}' is not a cell of the suite"),
                ));
            }
        }
        Ok(Suite {
            file,
            path: path.to_path_buf(),
            sha256,
            rows,
            cells,
            rules,
        })
    }

    /// The file's rows over one room of the caller's ("rank for my room" in the page): the
    /// room, its obstacles, reset buffer and virtual world taken from `room`, crossed with the
    /// file's generated `paths` (their seeds and distances); everything else (start, turns,
    /// stop rule) as in every cell of the suite, so a room that is a suite room gives that
    /// cell's runs exactly. `rows` come from `SuiteFile::row_specs`.
    pub fn for_room(
        file: SuiteFile,
        sha256: String,
        rows: Vec<(Row, ControllerSpec)>,
        room: &Scenario,
        paths: &[String],
        reg: &Registry,
    ) -> Result<Suite, Error> {
        file.check_settings()?;
        let rules = crate::Rules::of(file.rules.as_deref())?;
        if paths.is_empty() {
            return Err(inv("paths", "name at least one of the suite's path models"));
        }
        let mut cells = Vec::new();
        for (i, name) in paths.iter().enumerate() {
            let f = |k: &str| format!("paths[{i}].{k}");
            let p =
                file.paths.iter().find(|p| &p.name == name).ok_or_else(|| {
                    inv(f("name"), format!("'{name}' is not a path of the suite"))
                })?;
            let Some(m) = &p.model else {
                return Err(inv(
                    f("name"),
                    format!(
                        "'{name}' is a folder of recorded walks; only generated paths run here"
                    ),
                ));
            };
            let replicates = p.generated(m, &f, rules, rows.len(), file.stats.alpha)?;
            let s = cell_scenario(room, p, m);
            reg.sim(&s).map_err(|e| inv("room", e.to_string()))?;
            let mut id = format!("{MY_ROOM}/{name}/b{}", buffer_label(s.reset_buffer));
            if !s.virtual_world.is_open() {
                id.push_str("/vlayout");
            }
            cells.push(Cell {
                id,
                room: MY_ROOM.into(),
                family: MY_ROOM.into(),
                path: name.clone(),
                buffer: s.reset_buffer,
                scenario: s,
                replicates,
                files: Vec::new(),
                users: 1,
            });
        }
        Ok(Suite {
            file,
            path: PathBuf::from(MY_ROOM),
            sha256,
            rows,
            cells,
            rules,
        })
    }

    /// The rows `--controllers` selects (names, or @group), in the file's order.
    pub fn select_rows(&self, list: Option<&str>) -> Result<Vec<usize>, Error> {
        let Some(list) = list else {
            return Ok((0..self.rows.len()).collect());
        };
        let mut keep = vec![false; self.rows.len()];
        let items: Vec<&str> = list
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .collect();
        if items.is_empty() {
            return Err(inv("controllers", format!("'{list}' names no row")));
        }
        for item in items {
            if let Some(g) = item.strip_prefix('@') {
                if !GROUPS.contains(&g) {
                    return Err(inv(
                        "controllers",
                        format!("unknown group '@{g}' (allowed: @heuristic, @field, @learned)"),
                    ));
                }
                self.rows
                    .iter()
                    .enumerate()
                    .filter(|(_, (r, _))| r.group == g)
                    .for_each(|(i, _)| keep[i] = true);
            } else {
                let i = self
                    .rows
                    .iter()
                    .position(|(r, _)| r.name == item)
                    .ok_or_else(|| {
                        inv(
                            "controllers",
                            format!(
                                "'{item}' is not a row of the suite (rows: {})",
                                self.rows
                                    .iter()
                                    .map(|(r, _)| r.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        )
                    })?;
                keep[i] = true;
            }
        }
        // The baseline always runs: the comparisons need it.
        if let Some(b) = self
            .rows
            .iter()
            .position(|(r, _)| r.name == self.file.baseline)
        {
            keep[b] = true;
        }
        Ok((0..self.rows.len()).filter(|i| keep[*i]).collect())
    }

    /// The cells `--quick` selects (or all).
    pub fn select_cells(&self, quick: bool) -> Vec<usize> {
        (0..self.cells.len())
            .filter(|&i| !quick || self.file.quick.cells.contains(&self.cells[i].id))
            .collect()
    }

    /// The replicates of `cell` a run walks: all, or in the quick subset every
    /// `walks_every`-th recorded walk.
    pub fn replicates(&self, cell: usize, quick: bool) -> Vec<usize> {
        let c = &self.cells[cell];
        let every = if quick {
            self.file.quick.walks_every
        } else {
            1
        };
        (0..c.replicates.len())
            .filter(|k| c.replicates[*k].walk.is_none() || k % every == 0)
            .collect()
    }

    /// The scenario of one run.
    pub fn scenario(&self, row: usize, cell: usize, rep: usize) -> Scenario {
        let c = &self.cells[cell];
        let r = &c.replicates[rep];
        let mut s = c.scenario.clone();
        s.seed = r.seed;
        if let Some(w) = &r.walk {
            s.path = format!("replay:{}", w.display());
        }
        s.controller = self.rows[row].1.clone();
        if let Some(w) = self.rows[row].0.turn_speed {
            s.turn_speed = Some(w);
        }
        s
    }
}

impl Suite {
    /// The SHA-256 of every file the runs of `rows` x `cells` read besides the suite file:
    /// each row's files (`controllers.NAME`: what its parts' registered prefixes read, e.g.
    /// `rl:FILE`, `Registry::prefix_arg`) and each recorded-walk path's walks (`paths.NAME`,
    /// over every walk's id and bytes in order), and each room file (`rooms.NAME`) and virtual
    /// layout file (`virtual.PATH`) a cell was read from (the file's SHA-256). Natively only;
    /// a file that cannot be read is an error naming the row, path or room.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn input_hashes(
        &self,
        reg: &Registry,
        rows: &[usize],
        cells: &[usize],
    ) -> Result<std::collections::BTreeMap<String, String>, Error> {
        use sha2::Digest;
        let mut out = std::collections::BTreeMap::new();
        for &r in rows {
            let (row, spec) = &self.rows[r];
            let mut files: Vec<&str> = spec
                .names()
                .into_iter()
                .filter_map(|n| reg.prefix_arg(n))
                // A prefix whose argument is no file (a user's own) reads nothing to hash.
                .filter(|f| Path::new(f).is_file())
                .collect();
            files.dedup();
            if files.is_empty() {
                continue;
            }
            let field = format!("controllers.{}", row.name);
            let mut h = sha2::Sha256::new();
            for f in files {
                let bytes = std::fs::read(f)
                    .map_err(|e| inv(field.clone(), format!("cannot read {f}: {e}")))?;
                h.update(sha256_hex(&bytes));
            }
            out.insert(field, hex(&h.finalize()));
        }
        for &c in cells {
            let cell = &self.cells[c];
            for (field, f) in &cell.files {
                if out.contains_key(field) {
                    continue;
                }
                let bytes = std::fs::read(f)
                    .map_err(|e| inv(field.clone(), format!("cannot read {}: {e}", f.display())))?;
                out.insert(field.clone(), sha256_hex(&bytes));
            }
            let field = format!("paths.{}", cell.path);
            if out.contains_key(&field) || cell.replicates.iter().all(|r| r.walk.is_none()) {
                continue;
            }
            let mut h = sha2::Sha256::new();
            for r in &cell.replicates {
                let Some(w) = &r.walk else { continue };
                let f = w.join("user_virtual_positions.csv");
                let bytes = std::fs::read(&f)
                    .map_err(|e| inv(field.clone(), format!("cannot read {}: {e}", f.display())))?;
                h.update(format!("{}\n{}\n", r.id, sha256_hex(&bytes)));
            }
            out.insert(field, hex(&h.finalize()));
        }
        Ok(out)
    }
}

/// A room file as a layout: its room and fixed obstacles, every other key refused
/// (`VirtualLayoutSpec::from_room_file`); the error names the file.
fn read_layout(path: &Path) -> Result<rdw_core::scenario::VirtualLayoutSpec, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    rdw_core::scenario::VirtualLayoutSpec::from_room_file(&text).map_err(|e| match e {
        Error::Invalid { message, .. } => format!("{}: {message}", path.display()),
        e => format!("{}: {e}", path.display()),
    })
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// `rl:FILE` with FILE relative to the suite file's folder.
fn rel_rl(name: &str, base: &Path) -> String {
    match name.strip_prefix("rl:") {
        Some(f) if Path::new(f).is_relative() => format!("rl:{}", base.join(f).display()),
        _ => name.to_string(),
    }
}

/// The folders under `dir` holding a `user_virtual_positions.csv`, sorted, with their id
/// (the folder relative to `dir`, '/'-separated).
fn walk_folders(dir: &Path) -> Result<Vec<(String, PathBuf)>, String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let rd = std::fs::read_dir(&d).map_err(|e| format!("cannot read {}: {e}", d.display()))?;
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                if out.len() + stack.len() > 100_000 {
                    return Err(format!("too many folders under {}", dir.display()));
                }
                stack.push(p);
            } else if p
                .file_name()
                .is_some_and(|n| n == "user_virtual_positions.csv")
            {
                let folder = d.clone();
                let id = folder
                    .strip_prefix(dir)
                    .unwrap_or(&folder)
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect::<Vec<_>>()
                    .join("/");
                out.push((id, folder));
            }
        }
    }
    out.sort();
    if out.is_empty() {
        return Err(format!(
            "no user_virtual_positions.csv under {}",
            dir.display()
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-cell suite under rdw-2027.3's rules with `rows` copies of a row and the path given.
    fn v3(rows: usize, path: &str) -> Result<Suite, Error> {
        let mut t = String::from(
            "version = \"t\"\nrules = \"rdw-2027.3\"\nbaseline = \"r0\"\nwalking_speed_mps = 1.0\n\
             [stats]\nbootstrap = 100\nseed = 1\nalpha = 0.05\n",
        );
        for i in 0..rows {
            t.push_str(&format!(
                "[[controllers]]\nname = \"r{i}\"\ngroup = \"heuristic\"\npreset = \"none\"\n"
            ));
        }
        t.push_str(&format!(
            "[[rooms]]\nname = \"sq\"\nfamily = \"f\"\nshape = \"rect\"\nwidth = 10.0\ndepth = 10.0\n\
             [[paths]]\nname = \"p\"\n{path}\n\
             [[cells]]\nrooms = [\"sq\"]\npaths = [\"p\"]\nbuffers = [0.2]\n\
             [quick]\ncells = [\"sq/p/b0.2\"]\n"
        ));
        let file = SuiteFile::parse(&t, "t")?;
        Suite::check(
            file,
            Path::new("t.toml"),
            Path::new("."),
            String::new(),
            &Registry::builtin(),
        )
    }

    #[test]
    fn the_frozen_suites_keep_the_names_they_were_measured_with() {
        // rdw-2027.1/2 give no `rules`: their 2:1 rows (and the `none` preset's reset) run the
        // rule they ran, `2to1-paper`; the same names in rdw-2027.3 are the storm-free `2to1`.
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../suites");
        for f in ["rdw-2027.toml", "rdw-2027.2.toml"] {
            let text = std::fs::read_to_string(root.join(f)).unwrap();
            let file = SuiteFile::parse(&text, f).unwrap();
            assert_eq!(
                crate::Rules::of(file.rules.as_deref()).unwrap(),
                crate::Rules::Legacy
            );
            let rows = file
                .row_specs(&Registry::builtin(), str::to_string)
                .unwrap();
            for row in ["s2c-2to1", "s2o-2to1", "none"] {
                let (_, spec) = rows.iter().find(|(r, _)| r.name == row).unwrap();
                assert_eq!(spec.reset, "2to1-paper", "{f} {row}");
            }
        }
    }

    #[test]
    fn in_distribution_patterns() {
        assert!(glob("15x15-*/random/*", "15x15-o2/random/b0.2"));
        assert!(!glob("15x15-*/random/*", "15x15-o2/office/b0.2"));
        assert!(!glob("15x15-*/random/*", "sq10/random/b0.2"));
        assert!(glob("sq10/walks/b0.2", "sq10/walks/b0.2"));
        assert!(!glob("sq10/walks/b0.2", "sq10/walks/b0.2/vmaze"));
        assert!(glob("*/vmaze", "L/random/b0.2/vmaze") && !glob("*/vmaze", "L/random/b0.2"));
        assert!(glob("a*a", "aa") && !glob("a*a", "a"));
    }

    #[test]
    fn a_v3_replicate_holds_twenty_legs_and_enough_seeds_for_holm() {
        // 2 km of long-walk holds two legs: refused, naming the field.
        let e = v3(3, "model = \"long-walk\"\nseeds = 15\ndistance_km = 2.0")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("paths[0].distance_km") && e.contains("20"),
            "{e}"
        );
        // 24 km holds 20.6 at g_T 0.86: fine, and 10 seeds pass Holm over 2 other rows.
        let s = v3(3, "model = \"long-walk\"\nseeds = 10\ndistance_km = 24.0").unwrap();
        assert_eq!(s.cells[0].replicates.len(), 10);
        // With 40 rows, 10 pairs' smallest p (0.00195) x 39 > 0.05: refused.
        let e = v3(40, "model = \"random\"\nseeds = 10\ndistance_km = 1.0")
            .unwrap_err()
            .to_string();
        assert!(e.contains("paths[0].seeds"), "{e}");
        assert_eq!(min_seeds_for(40, 0.05), 11);
        assert_eq!(min_seeds_for(22, 0.05), 10);
        // The legacy rules keep 15 seeds and any distance.
        assert_eq!(MIN_SEEDS, 15);
        // A cell may take the first n of a path's seeds, no fewer than the test needs.
        let s = v3(3, "model = \"random\"\nseeds = 15\ndistance_km = 1.0\n[[cells]]\nrooms = [\"sq\"]\npaths = [\"p\"]\nbuffers = [0.4]\nseeds = 10").unwrap();
        assert_eq!(s.cells.len(), 2);
        // (The entry with `seeds` comes first in the file: cells[0].)
        assert_eq!(
            (s.cells[0].replicates.len(), s.cells[1].replicates.len()),
            (10, 15)
        );
        assert_eq!(s.cells[0].replicates[9].id, "s10");
        let e = v3(3, "model = \"random\"\nseeds = 15\ndistance_km = 1.0\n[[cells]]\nrooms = [\"sq\"]\npaths = [\"p\"]\nbuffers = [0.4]\nseeds = 16")
            .unwrap_err()
            .to_string();
        assert!(e.contains("cells[0].seeds"), "{e}");
    }
}
