//! The registry `rdw` runs with and its listing (`rdw list`, `rdw eval --help`).

use crate::load;
use rdw_core::{Registry, Slot};

/// The registry as the help shows it: one line per entry with its citation.
pub fn registry_help(reg: &Registry) -> String {
    let mut out = String::new();
    let line = |out: &mut String, i: &rdw_core::Info| {
        out.push_str(&format!(
            "  {:<12} {} [{}]\n",
            i.name, i.description, i.citation
        ));
    };
    for slot in Slot::ALL {
        out.push_str(&format!("{slot} parts:\n"));
        reg.parts(slot).for_each(|i| line(&mut out, i));
    }
    out.push_str("controllers (--controller NAME):\n");
    for (i, spec) in reg.presets() {
        out.push_str(&format!(
            "  {:<12} {} = {} [{}]\n",
            i.name,
            i.description,
            spec.label(),
            i.citation
        ));
    }
    reg.redirectors().for_each(|i| line(&mut out, i));
    out.push_str("prefixes (any part, or all three for a whole controller):\n");
    reg.prefixes().for_each(|i| line(&mut out, i));
    out.push_str("paths:\n");
    out.push_str(&format!("  {}\n", rdw_core::PathModel::names().join(", ")));
    reg.path_prefixes().for_each(|i| line(&mut out, i));
    out.push_str(
        "virtual worlds (--virtual NAME or a room file; a layout walks its navigation graph):\n",
    );
    out.push_str(&format!(
        "  {}\n",
        rdw_core::scenario::presets::virtual_presets().join(", ")
    ));
    out
}

/// The built-in heuristics, the `rl:` prefix (ONNX files) and `replay:` paths (recorded
/// walks: a CSV file or a folder of them): what `rdw` itself runs with.
pub fn default_registry() -> Registry {
    let mut reg = Registry::builtin();
    rdw_policy::register(&mut reg, |f| rdw_policy::read_file(&model_path(f)));
    load::register_replay(&mut reg);
    reg
}

/// The file an `rl:` name reads: the path as given, or, for a bare name that is no file,
/// `models/NAME.onnx`: the page names the committed models so (`rl:rl-curvature`), and a
/// session log the page wrote then replays from the repository's root.
fn model_path(name: &str) -> std::path::PathBuf {
    let given = std::path::Path::new(name);
    let bare = !name.contains(['/', '\\']) && given.extension().is_none();
    let committed = std::path::Path::new("models").join(format!("{name}.onnx"));
    if bare && !given.exists() && committed.is_file() {
        committed
    } else {
        given.to_path_buf()
    }
}
