//! Output folders and files: the errors of `rdw-io` as the CLI's `Error`, naming the flag.

use rdw_core::Error;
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
