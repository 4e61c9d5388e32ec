//! Regression tests of issue 29 for `train`: no input is ever overwritten (group 3), a full or
//! closed stdout is an error or a quiet end, never a panic (group 4), and a resumed state is
//! checked as strictly as fresh input (group 6).

use std::fs::OpenOptions;
use std::path::Path;
use std::process::{Command, Stdio};

mod common;
use common::{dir, job, tiny, tiny_toml, train_bin};
use train::{Fail, run};

fn edit_json(src: &Path, dst: &Path, f: impl FnOnce(&mut serde_json::Value)) {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src).unwrap()).unwrap();
    f(&mut v);
    std::fs::write(dst, serde_json::to_string(&v).unwrap()).unwrap();
}

/// Runs `train` in `d` with its stdout on `stdout`: (exit code, stderr).
fn train_to(d: &Path, args: &[&str], stdout: Stdio) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_train"))
        .current_dir(d)
        .args(args)
        .stdout(stdout)
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn full() -> Stdio {
    OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap()
        .into()
}

// Group 3: no input is ever overwritten.

#[test]
fn overwrite_never_replaces_the_config_room_file_or_scenario() {
    let d = dir("inputs");
    tiny_toml(&d, "");
    let room = "[room]\nshape = \"rect\"\nwidth = 12.0\ndepth = 12.0\n";
    // Each input under the name of one of the outputs of --out m.onnx.
    for (flag, name) in [
        ("--config", "m.json"),
        ("--config", "m.ckpt.json"),
        ("--room-file", "m.csv"),
        ("--scenario", "m.svg"),
        ("--scenario", "m.onnx.lock"),
    ] {
        if flag == "--config" {
            std::fs::copy(d.join("run.toml"), d.join(name)).unwrap();
        } else {
            std::fs::write(d.join(name), room).unwrap();
        }
        let before = std::fs::read(d.join(name)).unwrap();
        let mut args = vec![flag, name, "--out", "m.onnx", "--overwrite"];
        if flag != "--config" {
            args.extend(["--config", "run.toml"]);
        }
        let (code, err) = train_bin(&d, &args);
        assert_eq!(code, 2, "{flag} {name}: {err}");
        assert!(
            err.contains(&format!("would overwrite the input {flag} {name}")),
            "{flag} {name}: {err}"
        );
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert_eq!(std::fs::read(d.join(name)).unwrap(), before, "{name}");
        assert!(!d.join("m.onnx").exists(), "trained anyway");
        std::fs::remove_file(d.join(name)).unwrap();
    }
}

// Group 4: a full or closed stdout.

#[test]
fn a_full_stdout_after_training_is_exit_2_and_the_files_are_kept() {
    let d = dir("full");
    tiny_toml(&d, "");
    let (code, err) = train_to(
        &d,
        &["--config", "run.toml", "--out", "m.onnx", "--quiet"],
        full(),
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("stdout"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    for f in ["m.onnx", "m.json", "m.csv", "m.svg", "m.ckpt.json"] {
        assert!(d.join(f).is_file(), "{f} missing");
    }
    let (code, err) = train_to(&d, &["--help"], full());
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("stdout"), "{err}");
}

#[test]
fn a_closed_stdout_ends_quietly_with_exit_0() {
    let d = dir("closed");
    tiny_toml(&d, "");
    for args in [
        &["--config", "run.toml", "--out", "m.onnx", "--quiet"][..],
        &["--help"][..],
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let (code, err) = train_to(&d, args, writer.into());
        assert_eq!(code, 0, "{args:?}: {err}");
        assert_eq!(err, "", "{args:?}");
    }
    assert!(d.join("m.json").is_file());
}

#[test]
fn a_negative_number_reaches_the_value_check() {
    let d = dir("negative");
    for flag in ["--steps", "--obstacles", "--envs", "--seed"] {
        let (code, err) = train_bin(&d, &[flag, "-1", "--out", "m.onnx"]);
        assert_eq!(code, 2, "{flag}: {err}");
        assert!(err.contains("invalid value '-1'"), "{flag}: {err}");
    }
    // A float flag reaches the configuration's own range check.
    let (code, err) = train_bin(&d, &["--lambda", "-0.5", "--out", "m.onnx"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("lambda must be in [0, 1]"), "{err}");
}

// Group 6: a resumed state is checked as strictly as fresh input.

/// A finished tiny run in `d` (2 updates of 512 steps): its checkpoint.
fn finished(d: &Path) -> std::path::PathBuf {
    let out = d.join("m.onnx");
    run(&job(tiny("curvature"), out.clone())).unwrap();
    out.with_extension("ckpt.json")
}

/// Resumes `ckpt` edited by `f` into `d/bad.ckpt.json`: the error.
fn resume_edited(d: &Path, ckpt: &Path, f: impl FnOnce(&mut serde_json::Value)) -> Fail {
    let bad = d.join("bad.ckpt.json");
    edit_json(ckpt, &bad, f);
    let mut j = job(tiny("curvature"), d.join("r.onnx"));
    j.checkpoint = bad;
    j.resume = true;
    let e = run(&j).unwrap_err();
    assert!(!d.join("r.onnx").exists() && !d.join("r.json").exists());
    e
}

#[test]
fn resume_refuses_counts_a_run_of_this_configuration_cannot_reach() {
    let d = dir("counts");
    let ckpt = finished(&d);
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit); 7] = [
        // The reported case: 10^12 steps, the curve and all.
        ("state.history[1].steps", |v| {
            v["state"]["steps"] = 1_000_000_000_000u64.into();
            v["state"]["history"][1]["steps"] = 1_000_000_000_000u64.into();
        }),
        ("state.steps", |v| {
            v["state"]["steps"] = 1_000_000_000_000u64.into()
        }),
        // A third update after the budget was reached.
        ("state.history[2].steps", |v| {
            let s = &mut v["state"];
            let mut row = s["history"][1].clone();
            row["update"] = 3.into();
            row["steps"] = 1536.into();
            row["experiences"] = 1536.into();
            s["history"].as_array_mut().unwrap().push(row);
            s["update"] = 3.into();
            s["steps"] = 1536.into();
            s["experiences"] = 1536.into();
            s["nets"]["t"] = 12.into();
            s["norm"]["count"] = 1536.0.into();
        }),
        ("state.experiences", |v| {
            v["state"]["experiences"] = 10_000_000.into()
        }),
        ("state.nets.t", |v| {
            v["state"]["nets"]["t"] = 1_000_000.into()
        }),
        ("state.norm.count", |v| {
            v["state"]["norm"]["count"] = 1e15.into()
        }),
        ("state.history", |v| {
            v["state"]["history"].as_array_mut().unwrap().pop();
        }),
    ];
    for (field, edit) in cases {
        let e = resume_edited(&d, &ckpt, edit);
        let m = e.to_string();
        assert_eq!(e.exit_code(), 2, "{field}: {m}");
        assert!(m.contains(field), "{field}: {m}");
        assert!(m.contains("bad.ckpt.json"), "{field}: {m}");
        assert!(!m.contains('\n'), "{m}");
    }
}

#[test]
fn resume_refuses_a_log_std_outside_the_configured_range() {
    let d = dir("log-std");
    let ckpt = finished(&d);
    for x in [50.0, -11.0] {
        let e = resume_edited(&d, &ckpt, |v| {
            let params = v["state"]["nets"]["params"].as_array_mut().unwrap();
            let p = params
                .iter_mut()
                .find(|p| p["name"] == "actor.log_std")
                .unwrap();
            p["data"] = serde_json::json!([x]);
        });
        let m = e.to_string();
        assert_eq!(e.exit_code(), 2, "{m}");
        assert!(m.contains("actor.log_std") && m.contains("[-10, 2]"), "{m}");
    }
}

#[test]
fn training_keeps_the_log_std_in_range_so_its_checkpoints_resume() {
    // Started at the top of the range with a strong entropy bonus (which pushes the log-std
    // up) and a large step: without the clip the state would leave the range and could not
    // be checkpointed.
    let d = dir("log-std-top");
    let cfg = train::config::Config {
        init_log_std: 2.0,
        entropy: 1.0,
        learning_rate: 0.05,
        schedule: "constant".into(),
        ..tiny("curvature")
    };
    let out = d.join("m.onnx");
    run(&job(cfg.clone(), out.clone())).unwrap();
    let s = train::read_checkpoint(&out.with_extension("ckpt.json"), &cfg, 64, 1).unwrap();
    assert!(
        s.nets.log_std().iter().all(|&l| l <= 2.0),
        "{:?}",
        s.nets.log_std()
    );
}
