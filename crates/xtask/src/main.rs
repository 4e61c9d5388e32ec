//! Project tasks, the README's commands:
//! - `cargo xtask run [--port N] [--no-build]` (alias `serve`): builds the page and its wasm
//!   module into `out/www/` and serves it on 127.0.0.1, printing the address; the training
//!   worker's module is built after that, while the page is already served.
//! - `cargo xtask web`: only builds `out/www/`.
//! - `cargo xtask dist [--out DIR] [--overwrite]`: the page as a static folder (default
//!   `out/dist`) for any static host.
//! - `cargo xtask eval [rdw eval flags]`: the command-line evaluation (`rdw eval`).
//! - `cargo xtask test [cargo test flags]`: every test: native workspace tests, the wasm32
//!   determinism check, the web crate's browser tests (`wasm-pack test --headless --chrome`)
//!   and the page's end-to-end tests (playwright-core driving Debian's chromium).
//! - `cargo xtask test-web`: only the browser and end-to-end tests.
//! - `cargo xtask test-ffi`: only the C ABI's C example and C# test (Mono installed when missing).
//! - `cargo xtask unity`: the Unity package's native library for this platform (linux-x86_64).
//! - `cargo xtask test-python`: only the Python package's tests (venv and wheel cached in ~/.cache).
//!
//! Each installs what a fresh machine lacks (the wasm32 target) first.

mod dist;
mod ffi;
mod layers;
mod python;
mod serve;
mod test;
mod tools;
mod typecheck;
mod web;

use std::path::PathBuf;
use std::process::ExitCode;
use tools::{cargo, run};

pub(crate) fn root() -> PathBuf {
    // `cargo run` sets CARGO_MANIFEST_DIR at run time too; prefer it, because with a build
    // folder shared between clones the compile-time path may be another clone's.
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    manifest
        .join("../..")
        .canonicalize()
        .expect("workspace root")
}

pub(crate) fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"))
}

pub(crate) fn eval(extra: &[String]) -> Result<(), String> {
    run(cargo()
        .args(["run", "--release", "-p", "rdw", "--", "eval"])
        .args(extra))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let r = match args.first().map(String::as_str) {
        Some("test") => test::test(&args[1..]),
        Some("test-python") => python::python_tests(),
        Some("test-web") => test::browser_tests().and_then(|_| test::e2e_tests()),
        Some("run") | Some("serve") => serve::serve(&args[1..]),
        Some("web") => web::build_web(args[1..].iter().any(|a| a == "--wasm-opt")).map(|_| ()),
        Some("eval") => eval(&args[1..]),
        Some("dist") => dist::dist(&args[1..]),
        Some("layers") => layers::check(),
        Some("test-ffi") => ffi::ffi_tests().map(|_| ()),
        Some("unity") => ffi::unity(),
        _ => Err("usage: cargo xtask run|serve [--port N] [--no-build] [--wasm-opt] | cargo xtask web | cargo xtask dist [--out DIR] [--overwrite] | cargo xtask eval [rdw eval flags] | cargo xtask test [cargo test flags] | cargo xtask test-web | cargo xtask test-python | cargo xtask test-ffi | cargo xtask unity | cargo xtask layers".into()),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}
