//! Helpers shared by the trainer's test files.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use train::Job;
use train::config::Config;

/// A fresh scratch folder for one test.
pub fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rdw-train-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A configuration that trains in a second.
pub fn tiny(component: &str) -> Config {
    Config {
        component: component.into(),
        steps: 1024,
        envs: 2,
        episode_steps: 300,
        buffer_size: 512,
        batch_size: 256,
        epochs: 2,
        hidden: 16,
        checkpoint_every: 1,
        eval_steps: 2000,
        ..Config::default()
    }
}

/// A quiet job writing `out` with the checkpoint beside it.
pub fn job(cfg: Config, out: PathBuf) -> Job {
    Job {
        inputs: Default::default(),
        checkpoint: out.with_extension("ckpt.json"),
        config: cfg,
        out,
        resume: false,
        overwrite: false,
        quiet: true,
    }
}

/// The `tiny("curvature")` configuration as a TOML file for the binary.
pub fn tiny_toml(d: &Path, extra: &str) -> PathBuf {
    let c = tiny("curvature");
    let p = d.join("run.toml");
    let base = format!(
        "steps = {}\nenvs = {}\nepisode_steps = {}\nbuffer_size = {}\nbatch_size = {}\nepochs = {}\nhidden = {}\ncheckpoint_every = 1\neval_steps = {}\n",
        c.steps,
        c.envs,
        c.episode_steps,
        c.buffer_size,
        c.batch_size,
        c.epochs,
        c.hidden,
        c.eval_steps
    );
    // The keys in `extra` replace the base's.
    let key = |l: &str| l.split('=').next().unwrap_or("").trim().to_string();
    let given: Vec<String> = extra.lines().map(key).collect();
    let mut text: String = base
        .lines()
        .filter(|l| !given.contains(&key(l)))
        .map(|l| format!("{l}\n"))
        .collect();
    text.push_str(extra);
    text.push('\n');
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs the `train` binary in `d`; returns (exit code, stderr).
pub fn train_bin(d: &Path, args: &[&str]) -> (i32, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_train"))
        .current_dir(d)
        .args(args)
        .arg("--quiet")
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
