//! Project tasks, the README's commands:
//! - `cargo xtask run [--port N] [--no-build]` (alias `serve`): builds the wasm module and the
//!   page into `out/www/` and serves it on 127.0.0.1, printing the address.
//! - `cargo xtask web`: only builds `out/www/`.
//! - `cargo xtask eval [rdw eval flags]`: the command-line evaluation (`rdw eval`).
//! - `cargo xtask test [cargo test flags]`: every test: native workspace tests, the wasm32
//!   determinism check, the web crate's browser tests (`wasm-pack test --headless --chrome`)
//!   and the page's end-to-end tests (playwright-core driving Debian's chromium).
//! - `cargo xtask test-web`: only the browser and end-to-end tests.
//!
//! Each installs what a fresh machine lacks (the wasm32 target) first.

use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

fn root() -> PathBuf {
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

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"))
}

fn run(cmd: &mut Command) -> Result<(), String> {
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

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn ensure_wasm_target() -> Result<(), String> {
    let out = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map_err(|e| format!("rustup: {e}"))?;
    if !String::from_utf8_lossy(&out.stdout).contains("wasm32-unknown-unknown") {
        run(Command::new("rustup").args(["target", "add", "wasm32-unknown-unknown"]))?;
    }
    Ok(())
}

fn on_path(tool: &str) -> bool {
    Command::new(tool)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

fn need(tool: &str, how: &str) -> Result<(), String> {
    if on_path(tool) {
        Ok(())
    } else {
        Err(format!("{tool} not found on PATH; install it with: {how}"))
    }
}

/// The wasm-bindgen CLI must match the `wasm-bindgen` crate exactly (pinned in crates/web).
const WASM_BINDGEN_VERSION: &str = "0.2.130";

/// Installs what the web build and the browser tests need when it is missing: the wasm32
/// target, wasm-bindgen-cli (the pinned version), wasm-pack, Debian's chromium and chromedriver.
fn ensure_web_tools(browser: bool) -> Result<(), String> {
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
fn install(args: &[&str]) -> Result<(), String> {
    let locked = run(cargo().args(["install", "--locked"]).args(args));
    if locked.is_ok() {
        return locked;
    }
    eprintln!("xtask: retrying without --locked");
    run(cargo().arg("install").args(args))
}

/// The page's folder: `out/www`.
fn www_out() -> PathBuf {
    root().join("out/www")
}

fn copy_dir(from: &Path, to: &Path) -> Result<(), String> {
    std::fs::create_dir_all(to).map_err(|e| format!("{}: {e}", to.display()))?;
    for entry in std::fs::read_dir(from).map_err(|e| format!("{}: {e}", from.display()))? {
        let entry = entry.map_err(|e| e.to_string())?;
        let (src, dst) = (entry.path(), to.join(entry.file_name()));
        if src.is_dir() {
            copy_dir(&src, &dst)?;
        } else {
            std::fs::copy(&src, &dst)
                .map_err(|e| format!("{} -> {}: {e}", src.display(), dst.display()))?;
        }
    }
    Ok(())
}

/// Builds `out/www`: the wasm module (profile `web`, simd128) through wasm-bindgen, the page's
/// static files, and the ONNX models of `models/` with their `index.json`.
fn build_web(wasm_opt: bool) -> Result<PathBuf, String> {
    ensure_web_tools(false)?;
    let mut build = cargo();
    build.args([
        "build",
        "--profile",
        "web",
        "--target",
        "wasm32-unknown-unknown",
        "-p",
        "rdw-web",
        "--lib",
    ]);
    build.env("RUSTFLAGS", "-C target-feature=+simd128");
    run(&mut build)?;
    let wasm = target_dir().join("wasm32-unknown-unknown/web/rdw_web.wasm");
    let out = www_out();
    if out.exists() {
        std::fs::remove_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    }
    copy_dir(&root().join("www"), &out)?;
    let pkg = out.join("pkg");
    run(Command::new("wasm-bindgen")
        .args(["--target", "web", "--no-typescript", "--out-dir"])
        .arg(&pkg)
        .arg(&wasm))?;
    if wasm_opt {
        need("wasm-opt", "apt-get install -y binaryen")?;
        let f = pkg.join("rdw_web_bg.wasm");
        let flags = [
            "--enable-bulk-memory",
            "--enable-nontrapping-float-to-int",
            "--enable-sign-ext",
            "--enable-reference-types",
            "--enable-multivalue",
            "--enable-mutable-globals",
            "--enable-simd",
        ];
        run(Command::new("wasm-opt")
            .arg("-Os")
            .args(flags)
            .arg(&f)
            .arg("-o")
            .arg(&f))?;
    }
    let models = out.join("models");
    std::fs::create_dir_all(&models).map_err(|e| e.to_string())?;
    let mut names = Vec::new();
    if let Ok(dir) = std::fs::read_dir(root().join("models")) {
        for e in dir.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            if name.ends_with(".onnx") {
                std::fs::copy(e.path(), models.join(&name)).map_err(|e| e.to_string())?;
                names.push(name);
            }
        }
    }
    names.sort();
    let index = format!(
        "[{}]\n",
        names
            .iter()
            .map(|n| format!("\"{}\"", n.replace('"', "")))
            .collect::<Vec<_>>()
            .join(", ")
    );
    std::fs::write(models.join("index.json"), index).map_err(|e| e.to_string())?;
    eprintln!(
        "xtask: page built in {} ({} model(s))",
        out.display(),
        names.len()
    );
    Ok(out)
}

fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "wasm" => "application/wasm",
        "json" => "application/json",
        "csv" | "md" | "txt" => "text/plain; charset=utf-8",
        "svg" => "image/svg+xml",
        "png" => "image/png",
        _ => "application/octet-stream",
    }
}

/// Answers one HTTP request with a file under `dir` (GET and HEAD only).
fn answer(mut s: TcpStream, dir: &Path) {
    let mut line = String::new();
    let mut reader = BufReader::new(match s.try_clone() {
        Ok(c) => c,
        Err(_) => return,
    });
    if reader.read_line(&mut line).is_err() {
        return;
    }
    loop {
        let mut h = String::new();
        match reader.read_line(&mut h) {
            Ok(0) | Err(_) => break,
            Ok(_) if h.trim().is_empty() => break,
            Ok(_) => {}
        }
    }
    let mut parts = line.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or("/"));
    let path = target.split(['?', '#']).next().unwrap_or("/");
    let rel = path.trim_start_matches('/');
    let rel = if rel.is_empty() || rel.ends_with('/') {
        format!("{rel}index.html")
    } else {
        rel.to_string()
    };
    let file = dir.join(&rel);
    let ok = !rel.split('/').any(|c| c == "..") && file.is_file();
    let (status, body, ctype) = if method != "GET" && method != "HEAD" {
        (
            "405 Method Not Allowed",
            b"method not allowed\n".to_vec(),
            "text/plain",
        )
    } else if ok {
        match std::fs::read(&file) {
            Ok(b) => ("200 OK", b, content_type(&file)),
            Err(_) => (
                "500 Internal Server Error",
                b"read error\n".to_vec(),
                "text/plain",
            ),
        }
    } else {
        ("404 Not Found", b"not found\n".to_vec(), "text/plain")
    };
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {ctype}\r\nContent-Length: {}\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n",
        body.len()
    );
    let _ = s.write_all(head.as_bytes());
    if method != "HEAD" {
        let _ = s.write_all(&body);
    }
}

/// Serves `dir` on 127.0.0.1 from `port` (or the next free of ten), forever.
fn serve_dir(dir: &Path, port: u16) -> Result<(), String> {
    let listener = (port..port.saturating_add(10))
        .find_map(|p| TcpListener::bind(("127.0.0.1", p)).ok())
        .ok_or_else(|| format!("no free port in {port}..{}", port.saturating_add(10)))?;
    let addr = listener.local_addr().map_err(|e| e.to_string())?;
    println!(
        "RDW Playground: http://{addr}/  (serving {}; Ctrl-C stops)",
        dir.display()
    );
    let _ = std::io::stdout().flush();
    for s in listener.incoming().flatten() {
        let dir = dir.to_path_buf();
        std::thread::spawn(move || answer(s, &dir));
    }
    Ok(())
}

fn serve(extra: &[String]) -> Result<(), String> {
    let mut port = 8080u16;
    let (mut build, mut wasm_opt) = (true, false);
    let mut it = extra.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--port" => {
                port = it
                    .next()
                    .and_then(|p| p.parse().ok())
                    .ok_or("--port needs a number")?
            }
            "--no-build" => build = false,
            "--wasm-opt" => wasm_opt = true,
            other => {
                return Err(format!(
                    "unknown flag {other} (allowed: --port N, --no-build, --wasm-opt)"
                ));
            }
        }
    }
    let dir = if build {
        build_web(wasm_opt)?
    } else {
        www_out()
    };
    serve_dir(&dir, port)
}

fn test(extra: &[String]) -> Result<(), String> {
    ensure_wasm_target()?;
    run(cargo()
        .args(["test", "--workspace", "--release"])
        .args(extra))?;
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
    eprintln!("xtask: all tests passed");
    Ok(())
}

/// A Chrome profile folder of its own for each run.
fn fresh_profile(name: &str) -> Result<PathBuf, String> {
    let d = target_dir()
        .join("rdw-browser")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).map_err(|e| format!("{}: {e}", d.display()))?;
    Ok(d)
}

const CHROME_ARGS: [&str; 9] = [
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
fn browser_tests() -> Result<(), String> {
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

fn which(tool: &str) -> Result<String, String> {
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

/// The page's end-to-end tests: `node --test tests/e2e` (playwright-core, /usr/bin/chromium)
/// on a fresh `out/www`; screenshots go to `artifacts/screenshots/`.
fn e2e_tests() -> Result<(), String> {
    need("node", "apt-get install -y nodejs npm")?;
    let www = build_web(false)?;
    let e2e = root().join("tests/e2e");
    if !e2e.join("node_modules/playwright-core").exists() {
        let lock = e2e.join("package-lock.json").exists();
        run(Command::new("npm")
            .args([
                if lock { "ci" } else { "install" },
                "--no-audit",
                "--no-fund",
                "--prefix",
            ])
            .arg(&e2e))?;
    }
    let profile = fresh_profile("e2e")?;
    let mut cmd = Command::new("node");
    cmd.args(["--test", "--test-concurrency=1", "tests/e2e/"]);
    cmd.env("RDW_WWW", &www)
        .env("RDW_CHROME_PROFILE", &profile)
        .env("RDW_SCREENSHOTS", root().join("artifacts/screenshots"));
    run(&mut cmd)
}

fn eval(extra: &[String]) -> Result<(), String> {
    run(cargo()
        .args(["run", "--release", "-p", "rdw", "--", "eval"])
        .args(extra))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let r = match args.first().map(String::as_str) {
        Some("test") => test(&args[1..]),
        Some("test-web") => browser_tests().and_then(|_| e2e_tests()),
        Some("run") | Some("serve") => serve(&args[1..]),
        Some("web") => build_web(args[1..].iter().any(|a| a == "--wasm-opt")).map(|_| ()),
        Some("eval") => eval(&args[1..]),
        _ => Err("usage: cargo xtask run|serve [--port N] [--no-build] [--wasm-opt] | cargo xtask web | cargo xtask eval [rdw eval flags] | cargo xtask test [cargo test flags] | cargo xtask test-web".into()),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}
