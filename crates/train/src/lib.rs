//! `train`: a native PPO trainer for the RL redirection controllers of Chang et al. 2021
//! (SPEC section 6), validated on gymnasium's Pendulum-v1, exporting ONNX policies in
//! Unity ML-Agents 2.x layout with a JSON card beside each.

pub mod config;
pub mod envs;
pub mod nets;
pub mod plot;
pub mod ppo;

use config::Config;
use envs::{Pendulum, RdwEnv, TrainEnv};
use ppo::{Slot, State};
use rdw_core::{Component, Controller, PathModel, Sim, Summary};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Why a run stopped. `Input` (exit code 2): a bad flag, config, checkpoint or model;
/// `Run` (exit code 1): a failure while training or evaluating.
#[derive(Debug, Clone, PartialEq)]
pub enum Fail {
    Input(String),
    Run(String),
}

impl std::fmt::Display for Fail {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Fail::Input(m) | Fail::Run(m) => f.write_str(m),
        }
    }
}

impl Fail {
    pub fn exit_code(&self) -> i32 {
        match self {
            Fail::Input(_) => 2,
            Fail::Run(_) => 1,
        }
    }
}

/// What the command line asked for, after merging the config file.
#[derive(Clone, Debug)]
pub struct Job {
    pub config: Config,
    pub out: PathBuf,
    pub checkpoint: PathBuf,
    pub resume: bool,
    /// Start afresh even if a checkpoint exists (it is replaced at the first save).
    pub overwrite: bool,
    pub quiet: bool,
}

/// Files beside the model: NAME.csv, NAME.svg, NAME.json.
pub fn sibling(out: &Path, ext: &str) -> PathBuf {
    out.with_extension(ext)
}

/// Writes `bytes` to `path` through a temporary file and a rename, so an interrupted write
/// never leaves a half file under `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// A checkpoint: the trainer's whole state (weights, Adam moments and step, observation
/// statistics, step counts, configuration, learning curve).
#[derive(serde::Serialize, serde::Deserialize)]
struct Checkpoint {
    format: u32,
    state: State,
}

const CHECKPOINT_FORMAT: u32 = 1;

fn save_checkpoint(path: &Path, state: &State) -> Result<(), String> {
    let c = Checkpoint {
        format: CHECKPOINT_FORMAT,
        state: state.clone(),
    };
    write_atomic(
        path,
        serde_json::to_string(&c)
            .map_err(|e| e.to_string())?
            .as_bytes(),
    )
}

fn load_checkpoint(path: &Path) -> Result<State, Fail> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Fail::Input(format!("--resume: {}: {e}", path.display())))?;
    let c: Checkpoint = serde_json::from_str(&text).map_err(|e| {
        Fail::Input(format!(
            "--resume: {}: not a checkpoint of this trainer: {e}",
            path.display()
        ))
    })?;
    if c.format != CHECKPOINT_FORMAT {
        return Err(Fail::Input(format!(
            "--resume: {}: checkpoint format {}, {CHECKPOINT_FORMAT} expected",
            path.display(),
            c.format
        )));
    }
    Ok(c.state)
}

fn component(cfg: &Config) -> Option<Component> {
    Component::from_name(&cfg.component).ok()
}

fn make_env(cfg: &Config) -> Result<Box<dyn TrainEnv>, String> {
    Ok(match component(cfg) {
        Some(c) => Box::new(RdwEnv::new(c, cfg.obstacles, &cfg.path, cfg.episode_steps)?),
        None => Box::new(Pendulum::new(cfg.episode_steps)),
    })
}

/// The controller names with the RL part in place (paper Table "Algorithm used").
pub fn rl_names(c: Component, model: &str) -> (String, String, String) {
    let rl = format!("rl:{model}");
    match c {
        Component::Curvature => ("actg".into(), "t2f".into(), rl),
        Component::Translation => (rl, "t2f".into(), "s2c".into()),
        Component::Reset => ("actg".into(), rl, "s2c".into()),
    }
}

/// A journey of `steps` in the training room with `controller`.
fn journey(cfg: &Config, controller: Controller, steps: u64, seed: u64) -> Result<Summary, String> {
    let mut sc = envs::scenario(cfg.obstacles, &cfg.path);
    sc.seed = seed;
    sc.steps = steps;
    let mut sim = Sim::new(
        &sc,
        PathModel::from_name(&cfg.path).map_err(|e| e.to_string())?,
        controller,
    )
    .map_err(|e| e.to_string())?;
    sim.run(steps).map_err(|e| e.to_string())?;
    Ok(sim.summary())
}

/// The RL controller (from the exported bytes, run by tract) against the heuristic
/// (ACTG, T2F, S2C) on the same scenario and seed.
pub fn evaluate_model(
    cfg: &Config,
    onnx: &[u8],
    steps: u64,
    seed: u64,
) -> Result<(Summary, Summary), String> {
    let c = component(cfg).ok_or("no RL part for this component")?;
    let (t, r, cu) = rl_names(c, "model");
    let controller = rdw_policy::controller_with_policies(&t, &r, &cu, |_| Ok(onnx.to_vec()))
        .map_err(|e| e.to_string())?;
    let (a, b) = rayon::join(
        || journey(cfg, controller, steps, seed),
        || journey(cfg, Controller::heuristic(), steps, seed),
    );
    Ok((a?, b?))
}

/// Checks the exported file against the trainer's own forward pass on random observations;
/// returns the largest difference.
pub fn check_export(state: &State, onnx: &[u8], samples: usize, seed: u64) -> Result<f32, String> {
    use rand::{RngExt, SeedableRng};
    let policy =
        rdw_policy::Policy::from_bytes(onnx, state.nets.actions).map_err(|e| e.to_string())?;
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut worst = 0.0f32;
    for _ in 0..samples {
        let obs: [f32; rdw_core::OBS_SIZE] =
            std::array::from_fn(|_| rng.random::<f32>() * 2.4 - 1.2);
        let got = policy.act(&obs).map_err(|e| e.to_string())?;
        let (mu, _) = state.nets.forward(&nets::normalize_rows(&state.norm, &obs));
        for (g, m) in got.iter().zip(mu) {
            worst = worst.max((g - m.clamp(-1.0, 1.0)).abs());
        }
    }
    Ok(worst)
}

/// Trains as `job` says and writes the model, its card, the learning curve (CSV + SVG) and
/// checkpoints. Existing model files are replaced only once everything succeeded.
pub fn run(job: &Job) -> Result<serde_json::Value, Fail> {
    let cfg = &job.config;
    cfg.check().map_err(Fail::Input)?;
    if job.out.extension().and_then(|e| e.to_str()) != Some("onnx") {
        return Err(Fail::Input(format!(
            "--out {}: the model file must end in .onnx",
            job.out.display()
        )));
    }
    // Building one environment checks the scenario (path name, obstacle placement).
    let mut probe = make_env(cfg).map_err(|e| Fail::Input(format!("scenario: {e}")))?;
    probe
        .reset(cfg.seed)
        .map_err(|e| Fail::Input(format!("scenario: {e}")))?;
    let (obs_n, k) = (probe.obs_size(), probe.actions());
    drop(probe);

    let mut state = if job.resume {
        let s = load_checkpoint(&job.checkpoint)?;
        let diff = cfg.differences(&s.config);
        if !diff.is_empty() {
            return Err(Fail::Input(format!(
                "--resume: {} was trained with another configuration: {}",
                job.checkpoint.display(),
                diff.join("; ")
            )));
        }
        s
    } else {
        if job.checkpoint.exists() && !job.overwrite {
            return Err(Fail::Input(format!(
                "checkpoint {} exists: pass --resume to continue it or --overwrite to start afresh",
                job.checkpoint.display()
            )));
        }
        State::new(cfg.clone(), obs_n, k)
    };

    let mut slots: Vec<Slot> = (0..cfg.envs)
        .map(|i| Slot::new(make_env(cfg)?, i as u64, state.update * 1_000_000, cfg.seed))
        .collect::<Result<_, String>>()
        .map_err(|e| Fail::Input(format!("scenario: {e}")))?;

    let bar = indicatif::ProgressBar::new(cfg.steps);
    if job.quiet {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {human_pos}/{human_len} ({eta}) {msg}",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    bar.set_position(state.steps.min(cfg.steps));
    let plain = !job.quiet && !std::io::stderr().is_terminal();
    // The curve so far lives beside the checkpoint; NAME.csv is replaced only at the end.
    let progress_csv = sibling(&job.checkpoint, "csv");
    let started = Instant::now();
    while state.steps < cfg.steps {
        let row = ppo::iterate(&mut state, &mut slots).map_err(Fail::Run)?;
        let msg = format!(
            "{:.0} steps/s, episode reward {:.2}, resets/100m {:.3}, std {:.3}",
            row.steps_per_s, row.episode_reward, row.resets_per_100m, row.std
        );
        bar.set_position(state.steps.min(cfg.steps));
        bar.set_message(msg.clone());
        if plain {
            eprintln!(
                "update {} steps {} {msg} | rollout {:.2}s (env {:.2}s act {:.2}s cpu) forward {:.2}s backward {:.2}s adam {:.2}s",
                row.update,
                row.steps,
                row.t_rollout,
                row.t_env,
                row.t_act,
                row.t_forward,
                row.t_backward,
                row.t_optimizer
            );
        }
        if state.update % cfg.checkpoint_every == 0 || state.steps >= cfg.steps {
            save_checkpoint(&job.checkpoint, &state).map_err(Fail::Run)?;
            write_curve(&progress_csv, &state).map_err(Fail::Run)?;
        }
    }
    bar.finish_and_clear();
    let train_wall = started.elapsed().as_secs_f64();

    // Export, check, evaluate; only then replace the files.
    let policy = state.nets.to_policy(&state.norm);
    let onnx = policy.to_onnx().map_err(Fail::Run)?;
    let mut card = serde_json::json!({
        "component": cfg.component,
        "room": "rect 15 x 15 m",
        "obstacles": cfg.obstacles,
        "path": cfg.path,
        "steps": state.steps,
        "experiences": state.experiences,
        "updates": state.update,
        "seed": cfg.seed,
        "hyperparameters": cfg,
        "wall_time_s": state.wall_s,
        "wall_time_this_run_s": train_wall,
        "steps_per_s": state.steps as f64 / state.wall_s.max(1e-9),
        "onnx": {
            "input": format!("obs_0 float32 [batch, {obs_n}]"),
            "outputs": ["continuous_actions", "deterministic_continuous_actions", "version_number", "memory_size", "continuous_action_output_shape"],
            "deterministic_export": "continuous_actions = deterministic_continuous_actions = clip(mean, -1, 1); normalisation inside the graph",
            "version_number": rdw_policy::onnx::VERSION_NUMBER,
            "memory_size": 0,
            "continuous_action_output_shape": k,
            "bytes": onnx.len(),
        },
    });
    if component(cfg).is_some() {
        let diff = check_export(&state, &onnx, 200, cfg.seed).map_err(Fail::Run)?;
        if diff > 1e-5 {
            return Err(Fail::Run(format!(
                "the exported model differs from the trainer by {diff} (> 1e-5)"
            )));
        }
        let eval_seed = cfg.seed.wrapping_add(1_000_003);
        let t0 = Instant::now();
        let (rl, heuristic) =
            evaluate_model(cfg, &onnx, cfg.eval_steps, eval_seed).map_err(Fail::Run)?;
        card["export_max_abs_diff"] = serde_json::json!(diff);
        card["evaluation"] = serde_json::json!({
            "steps": cfg.eval_steps,
            "km": cfg.eval_steps as f64 * rdw_core::STEP as f64 / 1000.0,
            "seed": eval_seed,
            "rl": rl,
            "heuristic": heuristic,
            "heuristic_controller": "(ACTG, T2F, S2C)",
            "rl_resets_vs_heuristic": rl.resets as f64 / heuristic.resets.max(1) as f64,
            "wall_s": t0.elapsed().as_secs_f64(),
        });
    } else {
        let make = || -> Box<dyn TrainEnv> { Box::new(Pendulum::new(cfg.episode_steps)) };
        let episodes = (cfg.eval_steps / cfg.episode_steps).max(1);
        let ret = ppo::evaluate_return(&state, &make, episodes, cfg.seed).map_err(Fail::Run)?;
        card["evaluation"] =
            serde_json::json!({ "episodes": episodes, "mean_return_deterministic": ret });
    }
    write_curve(&sibling(&job.out, "csv"), &state).map_err(Fail::Run)?;
    plot::learning_curve(&sibling(&job.out, "svg"), &state.history, &cfg.component)
        .map_err(Fail::Run)?;
    let card_text = serde_json::to_string_pretty(&card).map_err(|e| Fail::Run(e.to_string()))?;
    write_atomic(&job.out, &onnx).map_err(Fail::Run)?;
    write_atomic(&sibling(&job.out, "json"), card_text.as_bytes()).map_err(Fail::Run)?;
    Ok(card)
}

fn write_curve(path: &Path, state: &State) -> Result<(), String> {
    let mut s = String::from(ppo::Row::CSV_HEADER);
    s.push('\n');
    for r in &state.history {
        s.push_str(&r.csv());
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}
