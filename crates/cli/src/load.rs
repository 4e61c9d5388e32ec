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

/// The keys a scenario or room file gives, dotted (`steps`, `obstacles.random`, `room.width`);
/// none for a file that cannot be read (its reader reports that).
pub fn file_keys(path: &Path) -> Vec<String> {
    fn walk(t: &toml::Table, at: &str, out: &mut Vec<String>) {
        for (k, v) in t {
            let key = format!("{at}{k}");
            if let toml::Value::Table(inner) = v {
                walk(inner, &format!("{key}."), out);
            }
            out.push(key);
        }
    }
    let mut out = Vec::new();
    if let Some(t) = std::fs::read_to_string(path)
        .ok()
        .and_then(|text| text.parse::<toml::Table>().ok())
    {
        walk(&t, "", &mut out);
    }
    out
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

/// Reads an OpenRDW2 tracking-space file (`Scenario::from_openrdw2`): its room (or rooms),
/// fixed obstacles and users replace those of `base`; the rest of `base` stays. Errors name
/// the file and its line.
pub fn openrdw2(path: &Path, base: Scenario) -> Result<Scenario, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::invalid("openrdw2", format!("cannot read {}: {e}", path.display())))?;
    let file = Scenario::from_openrdw2(&text).map_err(|e| match e {
        Error::Invalid { field, message } => Error::invalid(
            format!("openrdw2 {}", path.display()),
            format!("{field}: {message}"),
        ),
        e => e,
    })?;
    let mut s = base;
    s.room = file.room;
    s.obstacles.fixed = file.obstacles.fixed;
    s.users = file.users;
    s.spaces = file.spaces;
    Ok(s)
}

/// Registers `replay:FILE_OR_DIR` (files on this machine; `rdw_io::walks`).
pub fn register_replay(reg: &mut Registry) {
    rdw_io::walks::register_replay(reg);
}
