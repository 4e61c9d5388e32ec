//! Running commands and installing what a fresh machine lacks (wasm32 target, wasm-bindgen-cli,
//! wasm-pack, Debian's chromium and chromedriver).

use crate::root;
use std::path::Path;
use std::process::Command;

pub(crate) fn run(cmd: &mut Command) -> Result<(), String> {
    eprintln!("xtask: {:?}", cmd);
    let st = cmd
        .current_dir(root())
        .status()
        .map_err(|e| format!("cannot start {:?}: {e}", cmd.get_program()))?;
    if st.success() {
        Ok(())
    } else {
        Err(format!("{:?} failed ({st})", cmd.get_program()))
    }
}

pub(crate) fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

pub(crate) fn ensure_wasm_target() -> Result<(), String> {
    let out = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map_err(|e| format!("rustup: {e}"))?;
    if !String::from_utf8_lossy(&out.stdout).contains("wasm32-unknown-unknown") {
        run(Command::new("rustup").args(["target", "add", "wasm32-unknown-unknown"]))?;
    }
    Ok(())
}

pub(crate) fn on_path(tool: &str) -> bool {
    Command::new(tool)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

pub(crate) fn need(tool: &str, how: &str) -> Result<(), String> {
    if on_path(tool) {
        Ok(())
    } else {
        Err(format!("{tool} not found on PATH; install it with: {how}"))
    }
}

/// The wasm-bindgen CLI must match the `wasm-bindgen` crate exactly (pinned in crates/web).
pub(crate) const WASM_BINDGEN_VERSION: &str = "0.2.130";

/// Installs what the web build and the browser tests need when it is missing: the wasm32
/// target, wasm-bindgen-cli (the pinned version), wasm-pack, Debian's chromium and chromedriver.
pub(crate) fn ensure_web_tools(browser: bool) -> Result<(), String> {
    ensure_wasm_target()?;
    let bindgen_ok = Command::new("wasm-bindgen")
        .arg("--version")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains(WASM_BINDGEN_VERSION));
    if !bindgen_ok {
        install(&["wasm-bindgen-cli", "--version", WASM_BINDGEN_VERSION])?;
    }
    if !browser {
        return Ok(());
    }
    if !on_path("wasm-pack") {
        install(&["wasm-pack"])?;
    }
    if !on_path("chromedriver") || !Path::new("/usr/bin/chromium").exists() {
        let _ = run(Command::new("apt-get").args(["update", "-qq"]));
        run(Command::new("apt-get").args(["install", "-y", "-qq", "chromium", "chromium-driver"]))?;
    }
    Ok(())
}

/// `cargo install --locked`, then without `--locked` if that fails: a crate of the tool's
/// own lock file can be yanked from crates.io later (webpki-roots 1.0.11 of
/// wasm-bindgen-cli 0.2.130's was), and then only a fresh resolution builds.
pub(crate) fn install(args: &[&str]) -> Result<(), String> {
    let locked = run(cargo().args(["install", "--locked"]).args(args));
    if locked.is_ok() {
        return locked;
    }
    eprintln!("xtask: retrying without --locked");
    run(cargo().arg("install").args(args))
}

pub(crate) fn which(tool: &str) -> Result<String, String> {
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {tool}"))
        .output()
        .map_err(|e| e.to_string())?;
    let p = String::from_utf8_lossy(&out.stdout).trim().to_string();
    if p.is_empty() {
        Err(format!("{tool} not found"))
    } else {
        Ok(p)
    }
}

/// Every file under `p` (or `p` itself), in sorted order, `__pycache__` folders left out: the
/// one walk of the wheel's source key and the import check.
pub(crate) fn tree_files(p: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    if p.is_dir() {
        let mut es: Vec<_> = std::fs::read_dir(p)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .collect();
        es.sort();
        for e in es {
            if e.file_name().is_some_and(|n| n != "__pycache__") {
                tree_files(&e, out);
            }
        }
    } else if p.is_file() {
        out.push(p.to_path_buf());
    }
}
