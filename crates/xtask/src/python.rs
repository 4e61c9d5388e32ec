//! The Python package's tests (`crates/python`): a venv in ~/.cache (maturin, gymnasium,
//! numpy, pytest, pettingzoo and ray installed only when missing), the wheel built once per source state
//! into ~/.cache/rdw-wheels (outside the clone) and installed when it changed, then pytest.
//! Skipped, saying so, only when python3 is absent.

use crate::tools::{cargo, on_path, run};
use crate::{root, target_dir};
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn cache() -> PathBuf {
    std::env::var_os("HOME")
        .map(PathBuf::from)
        .unwrap_or_else(std::env::temp_dir)
        .join(".cache")
}

/// What the wheel is built from: the package and the crates it links, the lock file.
const SOURCES: [&str; 9] = [
    "crates/python/src",
    "crates/python/python",
    "crates/python/Cargo.toml",
    "crates/python/pyproject.toml",
    "crates/core",
    "crates/cli",
    "crates/policy",
    "crates/ffi",
    "Cargo.lock",
];

/// A key of the sources' contents (paths and bytes).
fn source_key() -> String {
    let mut all = Vec::new();
    for s in SOURCES {
        crate::tools::tree_files(&root().join(s), &mut all);
    }
    let mut h = std::hash::DefaultHasher::new();
    for f in &all {
        f.strip_prefix(root()).unwrap_or(f).hash(&mut h);
        std::fs::read(f).unwrap_or_default().hash(&mut h);
    }
    format!("{:016x}", h.finish())
}

fn python_has(py: &Path, module: &str) -> bool {
    Command::new(py)
        .args(["-c", &format!("import {module}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

pub(crate) fn python_tests() -> Result<(), String> {
    let t0 = Instant::now();
    let python = [
        "python3.11",
        "python3.12",
        "python3.10",
        "python3.13",
        "python3",
    ]
    .into_iter()
    .find(|p| on_path(p));
    let Some(python) = python else {
        eprintln!("xtask: SKIPPED the Python package's tests: python3 is not on the PATH");
        return Ok(());
    };
    let venv = std::env::var_os("RDW_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| cache().join("rdw-venv"));
    let py = venv.join("bin/python");
    if !py.exists() {
        run(Command::new(python).args(["-m", "venv"]).arg(&venv))?;
    }
    let pip = |args: &[&str]| {
        run(Command::new(&py)
            .args(["-m", "pip", "install", "-q"])
            .args(args))
    };
    let missing: Vec<&str> = [
        ("maturin", "maturin>=1.9,<2"),
        ("gymnasium", "gymnasium>=1.0"),
        ("numpy", "numpy"),
        ("pytest", "pytest"),
        // `rdw.parallel_env`'s test runs `pettingzoo.test.parallel_api_test` (issue 25);
        // pettingzoo needs only numpy and gymnasium (no torch).
        ("pettingzoo", "pettingzoo>=1.24"),
    ]
    .into_iter()
    .filter(|(m, _)| !python_has(&py, m))
    .map(|(_, p)| p)
    .collect();
    if !missing.is_empty() {
        pip(&missing)?;
    }
    // Ray (about 30 s to install once): the test of suite cells as Ray tasks. Without it that
    // one test is skipped with a message; everything else still runs.
    if !python_has(&py, "ray") && pip(&["ray[default]"]).is_err() {
        eprintln!("xtask: could not install ray; its test will be skipped");
    }
    // The wheel, once per source state, outside the clone.
    let key = source_key();
    let wheels = cache().join("rdw-wheels").join(&key);
    let wheel = |d: &Path| {
        std::fs::read_dir(d).ok().and_then(|r| {
            r.flatten()
                .map(|e| e.path())
                .find(|p| p.extension().is_some_and(|x| x == "whl"))
        })
    };
    let whl = match wheel(&wheels) {
        Some(w) => {
            eprintln!("xtask: reusing {}", w.display());
            w
        }
        None => {
            run(Command::new(venv.join("bin/maturin"))
                .args([
                    "build",
                    "--release",
                    "--quiet",
                    "-m",
                    "crates/python/Cargo.toml",
                    "-o",
                ])
                .arg(&wheels)
                .env("CARGO_TARGET_DIR", target_dir()))?;
            wheel(&wheels).ok_or("maturin wrote no wheel")?
        }
    };
    let marker = venv.join("rdw-wheel.key");
    if std::fs::read_to_string(&marker).ok().as_deref() != Some(key.as_str()) {
        run(Command::new(&py)
            .args([
                "-m",
                "pip",
                "install",
                "-q",
                "--force-reinstall",
                "--no-deps",
            ])
            .arg(&whl))?;
        std::fs::write(&marker, &key).map_err(|e| e.to_string())?;
    }
    // The tests compare with the CLI binary.
    run(cargo().args(["build", "--release", "-p", "rdw"]))?;
    run(Command::new(&py)
        .args(["-m", "pytest", "-q", "crates/python/tests"])
        .env("RDW_BIN", target_dir().join("release/rdw")))?;
    eprintln!(
        "xtask: Python package tests passed in {:.0} s",
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
