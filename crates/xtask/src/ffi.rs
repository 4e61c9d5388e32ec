//! The C ABI's checks beyond `cargo test` (issue 27): the C example (`crates/ffi/examples/
//! walk.c`, built with `cc`) and the Unity package's plain C# (Mono's `mcs` and `mono`,
//! installed from Debian when missing, as chromium is) each drive a session with the head
//! track and write its log; the two logs must be the same bytes, and each must replay bit for
//! bit through the native core. And `cargo xtask unity`: the package's native library.

use crate::tools::{cargo, on_path, run};
use crate::{root, target_dir};
use std::path::PathBuf;
use std::process::Command;

/// The committed 90 Hz head track (tests/data/README.md) and the room it was walked in.
pub(crate) const HEAD_TRACK: &str = "tests/data/head-track.csv";
pub(crate) const HEAD_TRACK_ROOM: &str = "rooms/user-study.toml";

/// The Unity package and where `cargo xtask unity` puts this platform's library.
const UNITY_PACKAGE: &str = "unity/com.rdw-playground.redirection";

fn out_dir() -> Result<PathBuf, String> {
    let d = target_dir().join("rdw-ffi");
    std::fs::create_dir_all(&d).map_err(|e| format!("{}: {e}", d.display()))?;
    Ok(d)
}

/// The cdylib and the `rdw` command that replays the logs.
fn build() -> Result<PathBuf, String> {
    run(cargo().args([
        "build",
        "--release",
        "-p",
        "rdw-ffi",
        "--lib",
        "-p",
        "rdw",
        "--bin",
        "rdw",
    ]))?;
    Ok(target_dir().join("release"))
}

/// `rdw replay-session LOG`: every frame of a log the C or C# caller wrote, replayed by the
/// native core, bit for bit.
fn replay(release: &std::path::Path, log: &std::path::Path) -> Result<(), String> {
    run(Command::new(release.join("rdw"))
        .arg("replay-session")
        .arg(log))
}

fn ensure_mono() -> Result<(), String> {
    if on_path("mcs") && Command::new("mono").arg("--version").output().is_ok() {
        return Ok(());
    }
    let _ = run(Command::new("apt-get").args(["update", "-qq"]));
    run(Command::new("apt-get").args(["install", "-y", "-qq", "mono-mcs", "mono-runtime"]))
}

/// The C example and the C# test against the cdylib. Returns the library and the track for
/// the Python test's comparison.
pub(crate) fn ffi_tests() -> Result<(PathBuf, PathBuf), String> {
    let release = build()?;
    let lib = release.join("librdw_ffi.so");
    let track = root().join(HEAD_TRACK);
    let room = root().join(HEAD_TRACK_ROOM);
    let out = out_dir()?;
    let include = root().join("crates/ffi/include");
    // C: built against the committed header, linked to the cdylib found beside it at run time.
    let walk = out.join("walk");
    run(Command::new("cc")
        .args(["-O2", "-Wall", "-Werror", "-std=c11", "-I"])
        .arg(&include)
        .arg(root().join("crates/ffi/examples/walk.c"))
        .arg("-L")
        .arg(&release)
        .arg(format!("-Wl,-rpath,{}", release.display()))
        .args(["-lrdw_ffi", "-lm", "-o"])
        .arg(&walk))?;
    let c_log = out.join("walk-c.json");
    run(Command::new(&walk)
        .arg(&track)
        .arg(&c_log)
        .arg("heuristic")
        .arg("")
        .arg(&room))?;
    replay(&release, &c_log)?;
    // The same in C with APF, and with an RL model given as bytes (in its slot of the
    // heuristic, its forward pass our MLP loops).
    let apf_log = out.join("walk-c-apf.json");
    run(Command::new(&walk)
        .arg(&track)
        .arg(&apf_log)
        .arg("messinger-apf")
        .arg("")
        .arg(&room))?;
    replay(&release, &apf_log)?;
    let rl_log = out.join("walk-c-rl.json");
    run(Command::new(&walk)
        .arg(&track)
        .arg(&rl_log)
        .arg("")
        .arg("models/rl-curvature.onnx")
        .arg(&room))?;
    replay(&release, &rl_log)?;
    // C#: the package's Native.cs and RdwSession.cs under Mono.
    ensure_mono()?;
    let runtime = root().join(UNITY_PACKAGE).join("Runtime");
    let exe = out.join("SessionTest.exe");
    run(Command::new("mcs")
        .arg(format!("-out:{}", exe.display()))
        .arg(runtime.join("Native.cs"))
        .arg(runtime.join("RdwSession.cs"))
        .arg(root().join("crates/ffi/tests/csharp/SessionTest.cs")))?;
    let cs_log = out.join("walk-cs.json");
    run(Command::new("mono")
        .arg(&exe)
        .arg(&track)
        .arg(&cs_log)
        .arg(&room)
        .env("LD_LIBRARY_PATH", &release))?;
    let (a, b) = (
        std::fs::read(&c_log).map_err(|e| e.to_string())?,
        std::fs::read(&cs_log).map_err(|e| e.to_string())?,
    );
    if a != b {
        return Err(format!(
            "the C# session's log {} differs from the C example's {}",
            cs_log.display(),
            c_log.display()
        ));
    }
    replay(&release, &cs_log)?;
    eprintln!("xtask: the C example and the C# session gave the same log, and it replays");
    Ok((lib, track))
}

/// `cargo xtask unity`: this platform's native library into the package's `Plugins/`.
pub(crate) fn unity() -> Result<(), String> {
    run(cargo().args(["build", "--release", "-p", "rdw-ffi", "--lib"]))?;
    let (dir, file) = if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        ("linux-x86_64", "librdw_ffi.so")
    } else {
        return Err(
            "cargo xtask unity builds linux-x86_64 here; see the package's README for the others"
                .into(),
        );
    };
    let to = root().join(UNITY_PACKAGE).join("Plugins").join(dir);
    std::fs::create_dir_all(&to).map_err(|e| format!("{}: {e}", to.display()))?;
    let from = target_dir().join("release").join(file);
    std::fs::copy(&from, to.join(file)).map_err(|e| format!("{}: {e}", from.display()))?;
    // The symbol table is a fifth of the file (33 MB -> 26 MB); the exported rdw_* stay.
    if on_path("strip") || std::path::Path::new("/usr/bin/strip").exists() {
        run(Command::new("strip")
            .arg("--strip-unneeded")
            .arg(to.join(file)))?;
    }
    eprintln!("xtask: {} -> {}", from.display(), to.join(file).display());
    Ok(())
}
