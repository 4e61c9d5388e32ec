//! Reading the CLI's input files: scenarios, room files and recorded walks (`replay:`).

use rdw_core::{Error, Registry, Scenario};
use std::path::Path;

/// Reads a scenario TOML file.
pub fn scenario_file(path: &Path) -> Result<Scenario, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::invalid("scenario", format!("cannot read {}: {e}", path.display())))?;
    Scenario::from_toml(&text)
        .map_err(|e| Error::invalid(format!("scenario {}", path.display()), e.to_string()))
}

/// Reads a room file: a scenario file (usually just `[room]` and `[[obstacles.fixed]]`, but
/// any key of a scenario). Every key it holds replaces that key of `base`, and only those
/// (`Scenario::with_toml`).
pub fn room_file(path: &Path, base: Scenario) -> Result<Scenario, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::invalid("room_file", format!("cannot read {}: {e}", path.display())))?;
    base.with_toml(&text, &format!("room file {}", path.display()))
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

/// Registers `replay:FILE_OR_DIR` (files on this machine; `rdw_io::walks`).
pub fn register_replay(reg: &mut Registry) {
    rdw_io::walks::register_replay(reg);
}
