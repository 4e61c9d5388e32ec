//! `cargo xtask run`: build and run the playground's command-line evaluation.
//! `cargo xtask test`: every test (native workspace tests, then the wasm32 determinism check).
//! Each installs what a fresh machine lacks (the wasm32 target) first.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("workspace root")
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root().join("target"))
}

fn run(cmd: &mut Command) -> Result<(), String> {
    eprintln!("xtask: {:?}", cmd);
    let st = cmd.current_dir(root()).status().map_err(|e| format!("cannot start {:?}: {e}", cmd.get_program()))?;
    if st.success() { Ok(()) } else { Err(format!("{:?} failed ({st})", cmd.get_program())) }
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn ensure_wasm_target() -> Result<(), String> {
    let out = Command::new("rustup").args(["target", "list", "--installed"]).output().map_err(|e| format!("rustup: {e}"))?;
    if !String::from_utf8_lossy(&out.stdout).contains("wasm32-unknown-unknown") {
        run(Command::new("rustup").args(["target", "add", "wasm32-unknown-unknown"]))?;
    }
    Ok(())
}

fn test(extra: &[String]) -> Result<(), String> {
    ensure_wasm_target()?;
    run(cargo().args(["test", "--workspace", "--release"]).args(extra))?;
    run(cargo().args(["build", "--release", "-p", "rdw-det-wasm", "--target", "wasm32-unknown-unknown"]))?;
    let wasm = target_dir().join("wasm32-unknown-unknown/release/rdw_det_wasm.wasm");
    run(Command::new("node").arg("tests/wasm/determinism.mjs").arg(&wasm).arg("tests/golden/determinism.json"))?;
    eprintln!("xtask: all tests passed");
    Ok(())
}

fn run_playground(extra: &[String]) -> Result<(), String> {
    run(cargo().args(["run", "--release", "-p", "rdw", "--", "eval"]).args(extra))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let r = match args.first().map(String::as_str) {
        Some("test") => test(&args[1..]),
        Some("run") => run_playground(&args[1..]),
        _ => Err("usage: cargo xtask run [rdw eval flags] | cargo xtask test [cargo test flags]".into()),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}
