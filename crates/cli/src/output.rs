//! Output folders and files: the errors of `rdw-io` as the CLI's `Error`, naming the flag,
//! and the files a scenario reads (the inputs no output may replace).

use rdw_core::{Error, Registry, Scenario};
use std::path::Path;

/// Maps an `rdw-io` error to an invalid-input error naming `field` (the flag).
pub fn io_err(field: &str) -> impl Fn(rdw_io::IoError) -> Error + '_ {
    move |e| Error::invalid(field, e.to_string())
}

/// Creates the output folder `dir` (and its parents) of the flag `field`.
pub fn create_dir(field: &str, dir: &Path) -> Result<(), Error> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::invalid(field, format!("cannot create {}: {e}", dir.display())))
}

/// Adds to `inputs` the files `s` reads through `reg`'s prefixes: each controller part named
/// `PREFIX:FILE` (`rl:m.onnx`, a user's own prefix) and a path `PREFIX:FILE_OR_DIR`
/// (`replay:walks`), where FILE exists. Why the registry's prefixes: they are what turns a
/// name into a file, the user's registered ones included.
pub fn scenario_inputs(reg: &Registry, s: &Scenario, inputs: &mut rdw_io::Inputs) {
    let c = &s.controller;
    let parts = [
        ("translation", &c.translation),
        ("reset", &c.reset),
        ("curvature", &c.curvature),
    ];
    for (slot, name) in parts {
        if let Some(f) = reg.prefix_arg(name)
            && Path::new(f).exists()
        {
            inputs.add(format!("(the {slot} part {name})"), f);
        }
    }
    if let Some(f) = reg.path_prefix_arg(&s.path)
        && Path::new(f).exists()
    {
        inputs.add(format!("(the path {})", s.path), f);
    }
}
