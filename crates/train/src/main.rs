//! `train`: PPO for one RL part of the redirection controller (or Pendulum-v1), exported as
//! an ML-Agents-style ONNX policy with a JSON card, a CSV learning curve and its SVG plot.

use clap::{CommandFactory, FromArgMatches, Parser};
use std::path::PathBuf;
use train::config::Config;
use train::{Fail, Job};

#[derive(Parser, Debug)]
#[command(
    name = "train",
    about = "Train an RL redirection controller part with PPO (SPEC section 6)"
)]
struct Cli {
    /// curvature, translation or reset.
    #[arg(long)]
    component: Option<String>,
    /// Random obstacles in the 15 x 15 m room.
    #[arg(long)]
    obstacles: Option<usize>,
    #[arg(long)]
    path: Option<String>,
    /// Simulation steps in all.
    #[arg(long)]
    steps: Option<u64>,
    #[arg(long)]
    seed: Option<u64>,
    /// GAE lambda (the paper prints 0.995; ML-Agents' default is 0.95).
    #[arg(long)]
    lambda: Option<f64>,
    /// Weight of the reward's |delta g| term (the paper's 0.1; more for smoother gains).
    #[arg(long)]
    delta_penalty: Option<f64>,
    /// Parallel environments.
    #[arg(long)]
    envs: Option<usize>,
    /// Users walking each environment's room at once, one policy for all (parameter
    /// sharing; the curvature part; 1-8).
    #[arg(long)]
    users: Option<usize>,
    /// Simulation steps per episode.
    #[arg(long)]
    episode_steps: Option<u64>,
    /// Steps of the evaluation on the card (1000000 = 100 km).
    #[arg(long)]
    eval_steps: Option<u64>,
    /// The model file to write (NAME.onnx; NAME.json, NAME.csv and NAME.svg go beside it).
    #[arg(long)]
    out: PathBuf,
    /// A TOML file with any of the configuration keys (flags given win over it).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Train in this scenario file's room (its obstacles, fixed or random, its path model or
    /// recorded walks, its virtual layout; the `rdw eval --scenario` schema).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Train in this room file's room (the `rdw eval --room-file` schema), over the scenario
    /// (given or the paper's).
    #[arg(long)]
    room_file: Option<PathBuf>,
    /// Checkpoint file (default: NAME.ckpt.json beside the model).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Continue from the checkpoint (it must have the same configuration).
    #[arg(long)]
    resume: bool,
    /// Replace existing outputs: the model, its card (NAME.json), curve (NAME.csv) and plot
    /// (NAME.svg), and start afresh even though a checkpoint exists. Without it an existing
    /// output is never replaced (with --resume: except the checkpoint and its curve).
    #[arg(long)]
    overwrite: bool,
    /// Validate PPO on Pendulum-v1 with the RL Zoo's settings instead.
    #[arg(long)]
    pendulum: bool,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
}

fn job(cli: Cli) -> Result<Job, Fail> {
    let base = if cli.pendulum {
        Config::pendulum()
    } else {
        Config::default()
    };
    let mut cfg = match &cli.config {
        None => base,
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| Fail::Input(format!("--config {}: {e}", p.display())))?;
            // Keys and types are checked on the file itself, so errors give its own lines.
            Config::from_toml(&text)
                .map_err(|e| Fail::Input(format!("--config {}: {e}", p.display())))?;
            let file: toml::Table = text.parse().map_err(|e: toml::de::Error| {
                Fail::Input(format!(
                    "--config {}: {}",
                    p.display(),
                    e.to_string().replace('\n', " ")
                ))
            })?;
            let mut merged = toml::Table::try_from(&base).expect("config serialises");
            merged.extend(file);
            Config::from_toml(&toml::to_string(&merged).expect("table serialises"))
                .map_err(|e| Fail::Input(format!("--config {}: {e}", p.display())))?
        }
    };
    // Flags given win over the file.
    macro_rules! override_with_flags {
        ($($key:ident),*) => {$(
            if let Some(v) = cli.$key {
                cfg.$key = v;
            }
        )*};
    }
    override_with_flags!(
        component,
        obstacles,
        path,
        steps,
        seed,
        lambda,
        delta_penalty,
        envs,
        users,
        episode_steps,
        eval_steps
    );
    // The training scenario: the config's, then --scenario, then --room-file over it.
    let read = |p: &PathBuf, flag: &str| {
        std::fs::read_to_string(p)
            .map_err(|e| Fail::Input(format!("--{flag} {}: {e}", p.display())))
    };
    if let Some(p) = &cli.scenario {
        let s = rdw_core::Scenario::from_toml(&read(p, "scenario")?)
            .map_err(|e| Fail::Input(format!("--scenario {}: {e}", p.display())))?;
        cfg.scenario = Some(s);
    }
    if let Some(p) = &cli.room_file {
        let base = cfg
            .scenario
            .clone()
            .unwrap_or_else(|| train::envs::scenario(&cfg));
        let s = base
            .with_room_file(&read(p, "room-file")?)
            .map_err(|e| Fail::Input(format!("--room-file {}: {e}", p.display())))?;
        // The paper's defaults for obstacles and path now live in the scenario.
        cfg.obstacles = Config::default().obstacles;
        cfg.path = Config::default().path;
        cfg.scenario = Some(s);
    }
    if cli.pendulum && cfg.component != "pendulum" {
        return Err(Fail::Input(
            "--pendulum trains Pendulum-v1; leave --component out".into(),
        ));
    }
    if !cli.pendulum && cfg.component == "pendulum" {
        return Err(Fail::Input(
            "component: use --pendulum for the Pendulum-v1 validation".into(),
        ));
    }
    let checkpoint = cli
        .checkpoint
        .unwrap_or_else(|| cli.out.with_extension("ckpt.json"));
    let mut inputs = rdw_io::Inputs::new();
    for (flag, p) in [
        ("config", &cli.config),
        ("scenario", &cli.scenario),
        ("room-file", &cli.room_file),
    ] {
        if let Some(p) = p {
            inputs.add(format!("--{flag} {}", p.display()), p);
        }
    }
    Ok(Job {
        inputs,
        config: cfg,
        out: cli.out,
        checkpoint,
        resume: cli.resume,
        overwrite: cli.overwrite,
        quiet: cli.quiet,
    })
}

fn main() {
    // candle's element-wise ops spin at a barrier for their worker threads; on this 2-core
    // machine with anything else running, that spinning was a third of the training time, and
    // CANDLE_NUM_THREADS=1 trained twice as fast (matrix products still use every core).
    if std::env::var_os("CANDLE_NUM_THREADS").is_none() {
        // SAFETY: first thing in main, before any thread exists.
        unsafe { std::env::set_var("CANDLE_NUM_THREADS", "1") };
    }
    let code = match rdw_io::console::parse(Cli::command()) {
        Ok(m) => match Cli::from_arg_matches(&m) {
            Ok(cli) => train_and_report(cli),
            Err(e) => rdw_io::console::clap_exit(e),
        },
        Err(code) => code,
    };
    std::process::exit(code.into());
}

/// Trains and says where the files went; the exit code (0, 1 for a failed run, 2 for bad
/// input or a stdout that cannot be written: the files written are kept).
fn train_and_report(cli: Cli) -> u8 {
    let result = job(cli).and_then(|j| {
        let card = train::run(&j)?;
        rdw_io::outln!("wrote {} and its card, curve and plot", j.out.display())?;
        if let Some(e) = card.get("evaluation") {
            rdw_io::outln!(
                "evaluation: {}",
                serde_json::to_string(e).unwrap_or_default()
            )?;
        }
        Ok(())
    });
    match result {
        Ok(()) => 0,
        Err(e) => rdw_io::console::fail(&e, e.exit_code() as u8),
    }
}
