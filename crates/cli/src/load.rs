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

/// Reads a room file: a TOML `[room]` table (and optionally `[obstacles]` and
/// `reset_buffer`), in the scenario format. Returns the scenario with those parts replaced.
pub fn room_file(path: &Path, mut base: Scenario) -> Result<Scenario, Error> {
    let s = scenario_file(path)?;
    base.room = s.room;
    if !s.obstacles.fixed.is_empty() {
        base.obstacles.fixed = s.obstacles.fixed;
    }
    Ok(base)
}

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
    while let Some(d) = stack.pop() {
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
