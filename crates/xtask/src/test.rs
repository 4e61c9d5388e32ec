//! `cargo xtask test`: every test, native, wasm32 and in the browser.

use crate::tools::{cargo, ensure_wasm_target, ensure_web_tools, need, run, which};
use crate::web::build_web;
use crate::{root, target_dir};
use std::path::PathBuf;
use std::process::Command;

pub(crate) fn test(extra: &[String]) -> Result<(), String> {
    crate::layers::check()?;
    ensure_wasm_target()?;
    run(cargo()
        .args(["test", "--workspace", "--release"])
        .args(extra))?;
    // The "own controller" example: registered from outside, walked 100 km by the CLI's calls.
    run(cargo().args([
        "run",
        "--release",
        "-p",
        "rdw-core",
        "--example",
        "own_controller",
    ]))?;
    // The C ABI: the C example and the Unity package's C# under Mono, their logs replayed.
    let (ffi_lib, track) = crate::ffi::ffi_tests()?;
    // SAFETY of the environment: xtask is single-threaded here; the Python test reads these.
    unsafe {
        std::env::set_var("RDW_FFI_LIB", &ffi_lib);
        std::env::set_var("RDW_HEAD_TRACK", &track);
    }
    // The Python package: the envs, the vector env, evaluate/suite against the CLI, Ray.
    crate::python::python_tests()?;
    run(cargo().args([
        "build",
        "--release",
        "-p",
        "rdw-det-wasm",
        "--target",
        "wasm32-unknown-unknown",
    ]))?;
    let wasm = target_dir().join("wasm32-unknown-unknown/release/rdw_det_wasm.wasm");
    run(Command::new("node")
        .arg("tests/wasm/determinism.mjs")
        .arg(&wasm)
        .arg("tests/golden/determinism.json"))?;
    browser_tests()?;
    e2e_tests()?;
    crate::typecheck::typecheck()?;
    eprintln!("xtask: all tests passed");
    Ok(())
}

/// A Chrome profile folder of its own for each run.
pub(crate) fn fresh_profile(name: &str) -> Result<PathBuf, String> {
    let d = target_dir()
        .join("rdw-browser")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).map_err(|e| format!("{}: {e}", d.display()))?;
    Ok(d)
}

pub(crate) const CHROME_ARGS: [&str; 9] = [
    "--headless",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--enable-unsafe-webgpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-dev-shm-usage",
];

/// `wasm-pack test --headless --chrome crates/web` with Debian's chromium and chromedriver.
pub(crate) fn browser_tests() -> Result<(), String> {
    ensure_web_tools(true)?;
    let profile = fresh_profile("wasm-bindgen-test")?;
    let mut args: Vec<String> = CHROME_ARGS.iter().map(|s| s.to_string()).collect();
    args.push(format!("--user-data-dir={}", profile.display()));
    let json = format!(
        "{{\"goog:chromeOptions\": {{\"binary\": \"/usr/bin/chromium\", \"args\": [{}]}}}}\n",
        args.iter()
            .map(|a| format!("\"{a}\""))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let wd = profile.join("webdriver.json");
    std::fs::write(&wd, json).map_err(|e| e.to_string())?;
    let mut cmd = Command::new("wasm-pack");
    cmd.args([
        "test",
        "--headless",
        "--chrome",
        "--chromedriver",
        &which("chromedriver")?,
        "crates/web",
    ]);
    cmd.env("WASM_BINDGEN_TEST_WEBDRIVER_JSON", &wd)
        .env("WASM_BINDGEN_TEST_DRIVER_TIMEOUT", "120");
    run(&mut cmd)
}

/// The page's end-to-end tests: `node --test tests/e2e` (playwright-core, /usr/bin/chromium)
/// on a fresh `out/www`; screenshots go to `artifacts/screenshots/`.
pub(crate) fn e2e_tests() -> Result<(), String> {
    need("node", "apt-get install -y nodejs npm")?;
    let www = build_web(false)?;
    let e2e = root().join("tests/e2e");
    // Installed again when the lock file changed since the last install (a new test
    // dependency, as iwer was), not only when node_modules is missing.
    let lock_text = std::fs::read(e2e.join("package-lock.json")).ok();
    let stamp = e2e.join("node_modules/.rdw-installed-lock");
    let stale = lock_text.is_some() && std::fs::read(&stamp).ok() != lock_text;
    if stale || !e2e.join("node_modules/playwright-core").exists() {
        let lock = lock_text.is_some();
        run(Command::new("npm")
            .args([
                if lock { "ci" } else { "install" },
                "--no-audit",
                "--no-fund",
                "--prefix",
            ])
            .arg(&e2e))?;
        if let Some(text) = &lock_text {
            std::fs::write(&stamp, text).map_err(|e| format!("{}: {e}", stamp.display()))?;
        }
    }
    let profile = fresh_profile("e2e")?;
    let mut cmd = Command::new("node");
    cmd.args(["--test", "--test-concurrency=1", "tests/e2e/"]);
    cmd.env("RDW_WWW", &www)
        .env("RDW_CHROME_PROFILE", &profile)
        .env("RDW_SCREENSHOTS", root().join("artifacts/screenshots"))
        // The suite test compares the page with `rdw suite run` (built by the native tests).
        .env("RDW_BIN", target_dir().join("release/rdw"));
    run(&mut cmd)
}
