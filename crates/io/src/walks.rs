//! Recorded walks on this machine: `replay:FILE_OR_DIR` reads a `user_virtual_positions.csv`
//! (OpenRDW's format) or every one under a folder, as one looping path. Shared by the CLI and
//! the trainer (the page and the suite in wasm32 register walks from memory instead).

use rdw_core::sim::path::{legs_from_positions, parse_positions_csv};
use rdw_core::{Error, Info, PathModel, Registry};
use std::path::{Path, PathBuf};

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
