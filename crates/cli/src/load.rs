//! Reading the CLI's input files: scenarios, room files and recorded walks (`replay:`).

use rdw_core::path::{legs_from_positions, parse_positions_csv};
use rdw_core::{Error, Info, PathModel, Registry, Scenario};
use std::path::{Path, PathBuf};

/// Reads a scenario TOML file.
pub fn scenario_file(path: &Path) -> Result<Scenario, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::invalid("scenario", format!("cannot read {}: {e}", path.display())))?;
    Scenario::from_toml(&text)
        .map_err(|e| Error::invalid(format!("scenario {}", path.display()), e.to_string()))
}

/// Reads a room file (`Scenario::with_room_file`: a scenario file, usually just `[room]` and
/// `[[obstacles.fixed]]`; its keys replace those of `base`). Errors name the file.
pub fn room_file(path: &Path, base: Scenario) -> Result<Scenario, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::invalid("room_file", format!("cannot read {}: {e}", path.display())))?;
    base.with_room_file(&text).map_err(|e| match e {
        Error::Invalid { message, .. } => {
            Error::invalid(format!("room file {}", path.display()), message)
        }
        e => e,
    })
}

/// A room file (the `--room-file` schema) read as a virtual layout, each obstacle's size
/// written out.
pub fn virtual_file(path: &Path) -> Result<rdw_core::scenario::VirtualSpec, Error> {
    use rdw_core::scenario::{FixedObstacle, VirtualLayoutSpec, VirtualSpec};
    let s = room_file(path, Scenario::default())
        .map_err(|e| Error::invalid("virtual", e.to_string()))?;
    let size = s.obstacles.size;
    Ok(VirtualSpec::Layout(VirtualLayoutSpec {
        room: s.room,
        obstacles: s
            .obstacles
            .fixed
            .iter()
            .map(|f| {
                let (w, d) = f.dims(size);
                FixedObstacle {
                    x: f.x,
                    z: f.z,
                    size: None,
                    width: Some(w),
                    depth: Some(d),
                }
            })
            .collect(),
    }))
}

/// The most folders a replay folder walk reads.
const MAX_REPLAY_FOLDERS: usize = 10_000;

/// All `user_virtual_positions.csv` under `dir`, sorted, or the one file given.
fn replay_files(p: &Path) -> Result<Vec<PathBuf>, Error> {
    if p.is_file() {
        return Ok(vec![p.to_path_buf()]);
    }
    if !p.is_dir() {
        return Err(Error::invalid(
            "path",
            format!("replay: {} is neither a file nor a folder", p.display()),
        ));
    }
    let mut out = Vec::new();
    let mut stack = vec![p.to_path_buf()];
    // Folders already walked (by their real path): links back up the tree end here.
    let mut seen = std::collections::HashSet::new();
    while let Some(d) = stack.pop() {
        let real = std::fs::canonicalize(&d).map_err(|e| {
            Error::invalid("path", format!("replay: cannot read {}: {e}", d.display()))
        })?;
        if !seen.insert(real) {
            continue;
        }
        if seen.len() > MAX_REPLAY_FOLDERS {
            return Err(Error::invalid(
                "path",
                format!(
                    "replay: more than {MAX_REPLAY_FOLDERS} folders under {}",
                    p.display()
                ),
            ));
        }
        let rd = std::fs::read_dir(&d).map_err(|e| {
            Error::invalid("path", format!("replay: cannot read {}: {e}", d.display()))
        })?;
        for e in rd.flatten() {
            let q = e.path();
            if q.is_dir() {
                stack.push(q);
            } else if q
                .file_name()
                .is_some_and(|n| n == "user_virtual_positions.csv")
            {
                out.push(q);
            }
        }
    }
    out.sort();
    if out.is_empty() {
        return Err(Error::invalid(
            "path",
            format!(
                "replay: no user_virtual_positions.csv under {}",
                p.display()
            ),
        ));
    }
    Ok(out)
}

/// The recorded walks of `replay:FILE_OR_DIR` as one looping path.
pub fn replay(target: &str) -> Result<PathModel, Error> {
    let mut legs = Vec::new();
    for f in replay_files(Path::new(target))? {
        let text = std::fs::read_to_string(&f).map_err(|e| {
            Error::invalid("path", format!("replay: cannot read {}: {e}", f.display()))
        })?;
        let pts = parse_positions_csv(&f.display().to_string(), &text)?;
        legs.extend(legs_from_positions(&pts));
    }
    PathModel::replay(legs)
}

/// Registers `replay:FILE_OR_DIR` (files on this machine).
pub fn register_replay(reg: &mut Registry) {
    reg.register_path_prefix(
        Info::new(
            "replay:",
            "recorded walks: a user_virtual_positions.csv, or a folder searched for them",
            "OpenRDW (Li et al. 2021) recordings",
        ),
        replay,
    );
}
