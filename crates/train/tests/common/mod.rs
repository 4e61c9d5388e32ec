//! Helpers shared by the trainer's test files.
#![allow(dead_code)]

use std::path::PathBuf;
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
        checkpoint: out.with_extension("ckpt.json"),
        config: cfg,
        out,
        resume: false,
        overwrite: false,
        quiet: true,
    }
}
