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
use rdw_core::{Component, ControllerSpec, Registry, Summary};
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

/// The lock file beside an output: `NAME.onnx.lock` (see `rdw_io::RunLock`).
pub fn lock_path(path: &Path) -> PathBuf {
    let mut p = path.as_os_str().to_owned();
    p.push(".lock");
    PathBuf::from(p)
}

fn io_input(e: rdw_io::IoError) -> Fail {
    Fail::Input(e.to_string())
}

/// A checkpoint: the trainer's whole state (weights, Adam moments and step, observation
/// statistics, step counts, configuration, learning curve).
#[derive(serde::Serialize, serde::Deserialize)]
struct Checkpoint {
    format: u32,
    state: State,
}

const CHECKPOINT_FORMAT: u32 = 1;

/// Writes the checkpoint and the curve so far (`curve`, beside it) as one set, the checkpoint
/// last; refuses a state that could not be resumed (it would replace a good checkpoint).
fn save_checkpoint(path: &Path, curve: &Path, state: &State) -> Result<(), Fail> {
    check_state(state, state.nets.obs, state.nets.actions)
        .map_err(|m| Fail::Run(format!("the state to checkpoint is not valid: {m}")))?;
    let c = Checkpoint {
        format: CHECKPOINT_FORMAT,
        state: state.clone(),
    };
    let text =
        serde_json::to_string(&c).map_err(|e| Fail::Run(format!("{}: {e}", path.display())))?;
    let mut set = rdw_io::OutputSet::new();
    set.stage(curve, curve_csv(state)).marker(path, text);
    set.commit().map_err(io_input)
}

fn load_checkpoint(path: &Path) -> Result<State, Fail> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Fail::Input(format!("--resume: {}: {e}", path.display())))?;
    // The error names the field (serde_path_to_error), not only a line and column.
    let mut de = serde_json::Deserializer::from_str(&text);
    let c: Checkpoint = serde_path_to_error::deserialize(&mut de)
        .map_err(|e| format!("{}: {}", e.path(), e.inner()))
        .and_then(|c| de.end().map(|()| c).map_err(|e| e.to_string()))
        .map_err(|e| {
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
        Some(c) => Box::new(RdwEnv::new(
            c,
            envs::scenario(cfg),
            cfg.episode_steps,
            cfg.delta_penalty as f32,
        )?),
        None => Box::new(Pendulum::new(cfg.episode_steps)),
    })
}

/// The card's room in words ("rect 15 x 15 m", "L 15 m", "polygon 6 corners"), with its
/// fixed obstacles; the page lists a model first when the room on screen is its room.
pub fn room_label(s: &rdw_core::Scenario) -> String {
    let r = &s.room;
    let mut l = match r.shape.as_str() {
        "rect" => format!("rect {} x {} m", r.width, r.depth),
        "polygon" => format!("polygon {} corners", r.polygon.len()),
        other => format!("{other} {} m", r.size),
    };
    if !s.obstacles.fixed.is_empty() {
        l.push_str(&format!(", {} fixed obstacle(s)", s.obstacles.fixed.len()));
    }
    l
}

/// A journey of `steps` in the training room with the controller `spec`, built by `reg`.
fn journey(
    cfg: &Config,
    reg: &Registry,
    spec: ControllerSpec,
    steps: u64,
    seed: u64,
) -> Result<Summary, String> {
    let mut sc = envs::scenario(cfg);
    sc.distance_km = None;
    sc.seed = seed;
    sc.steps = steps;
    sc.controller = spec;
    let mut j = reg.journey(&sc).map_err(|e| e.to_string())?;
    j.run_to_stop(&mut ()).map_err(|e| e.to_string())?;
    Ok(j.summary())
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
    // The model under evaluation is `rl:model`; the scenario's own parts and walks resolve as
    // in training.
    let mut reg = envs::registry();
    let bytes = onnx.to_vec();
    rdw_policy::register(&mut reg, move |_| Ok(bytes.clone()));
    let (a, b) = rayon::join(
        || journey(cfg, &reg, c.with_heuristic("rl:model"), steps, seed),
        || journey(cfg, &reg, ControllerSpec::default(), steps, seed),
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

/// Reads a checkpoint for `--resume` and checks all of it against this run's configuration
/// and environment (`obs` observations, `actions` actions): the configuration, every
/// parameter's name, shape, length, Adam moments and finiteness, the observation statistics.
/// Every problem is an input error naming the file and the field; nothing here panics.
pub fn read_checkpoint(
    path: &Path,
    cfg: &Config,
    obs: usize,
    actions: usize,
) -> Result<State, Fail> {
    let s = load_checkpoint(path)?;
    let diff = cfg.differences(&s.config);
    if !diff.is_empty() {
        return Err(Fail::Input(format!(
            "--resume: {} was trained with another configuration: {}",
            path.display(),
            diff.join("; ")
        )));
    }
    check_state(&s, obs, actions)
        .map_err(|m| Fail::Input(format!("--resume: {}: {m}", path.display())))?;
    Ok(s)
}

/// Whether a state can be trained on and exported; the message names the field.
fn check_state(s: &State, obs: usize, actions: usize) -> Result<(), String> {
    let at = |m: String| format!("state.{m}");
    s.nets
        .check(obs, actions, s.config.hidden, s.config.layers)
        .map_err(at)?;
    s.norm.check(obs).map_err(at)?;
    if s.norm.enabled != s.config.normalize {
        return Err(format!(
            "state.norm.enabled: {}, the configuration says normalize = {}",
            s.norm.enabled, s.config.normalize
        ));
    }
    if !(s.wall_s.is_finite() && s.wall_s >= 0.0) {
        return Err(format!("state.wall_s: {} is not a duration", s.wall_s));
    }
    if let Some(i) = s.recent_episodes.iter().position(|x| !x.is_finite()) {
        return Err(format!("state.recent_episodes[{i}]: not finite"));
    }
    if s.update > s.steps {
        return Err(format!(
            "state.update: {} updates in {} steps",
            s.update, s.steps
        ));
    }
    Ok(())
}

const CHECKPOINT: &str = "--checkpoint";
const CHECKPOINT_CURVE: &str = "the checkpoint's curve";

/// The outputs of a run, with the names the messages give them.
fn outputs(job: &Job) -> Vec<(&'static str, PathBuf)> {
    vec![
        ("--out", job.out.clone()),
        ("the curve", sibling(&job.out, "csv")),
        ("the plot", sibling(&job.out, "svg")),
        ("the card", sibling(&job.out, "json")),
        (CHECKPOINT, job.checkpoint.clone()),
        (CHECKPOINT_CURVE, sibling(&job.checkpoint, "csv")),
    ]
}

/// The checks before any training: no two outputs (or their locks) are one file, every
/// output's folder exists (it is created) and accepts a new file, no output is a folder or a
/// device. Existing files are looked at later, under the lock.
fn check_outputs(job: &Job) -> Result<(), Fail> {
    let files = outputs(job);
    // The checkpoint and its curve first, then the model's files and the locks.
    let mut all: Vec<_> = files
        .iter()
        .filter(|f| f.0 == CHECKPOINT)
        .cloned()
        .collect();
    all.extend(files.iter().filter(|f| f.0 == CHECKPOINT_CURVE).cloned());
    all.extend(
        files
            .iter()
            .filter(|f| ![CHECKPOINT, CHECKPOINT_CURVE].contains(&f.0))
            .cloned(),
    );
    all.push(("the lock", lock_path(&job.out)));
    all.push(("the checkpoint's lock", lock_path(&job.checkpoint)));
    // The checkpoint against the model's files first, so the message names what it clashes
    // with; its own curve (the same file when it ends in .csv) last.
    let n = all.len();
    let pairs = (2..n)
        .map(|j| (0, j))
        .chain((1..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))))
        .chain([(0, 1)]);
    for (i, j) in pairs {
        let ((a, pa), (b, pb)) = (&all[i], &all[j]);
        if rdw_io::same_path(pa, pb) {
            return Err(Fail::Input(format!(
                "{a} {} and {b} {} are the same file: give --checkpoint another name",
                pa.display(),
                pb.display()
            )));
        }
    }
    for (what, p) in &files {
        rdw_io::create_parent(p)
            .and_then(|()| rdw_io::check_writable(p, true))
            .map_err(|e| Fail::Input(format!("{what} {e}")))?;
    }
    Ok(())
}

/// Under the lock: existing outputs are replaced only with `--overwrite` (the checkpoint and
/// its curve with `--resume` too).
fn check_existing(job: &Job) -> Result<(), Fail> {
    if !job.resume && !job.overwrite && job.checkpoint.exists() {
        return Err(Fail::Input(format!(
            "checkpoint {} exists: pass --resume to continue it or --overwrite to start afresh",
            job.checkpoint.display()
        )));
    }
    for (what, p) in outputs(job) {
        let may = job.overwrite || (job.resume && [CHECKPOINT, CHECKPOINT_CURVE].contains(&what));
        rdw_io::check_writable(&p, may).map_err(|e| Fail::Input(format!("{what} {e}")))?;
    }
    Ok(())
}

/// Trains as `job` says and writes the model, its card, the learning curve (CSV + SVG) and
/// checkpoints. Before training: the configuration, the output paths (distinct, writable, not
/// replacing anything without `--overwrite`) and the lock beside `--out`. The outputs are
/// written as one set, the card last, once everything succeeded; a run that diverges stops
/// before its state reaches a checkpoint.
pub fn run(job: &Job) -> Result<serde_json::Value, Fail> {
    let cfg = &job.config;
    cfg.check().map_err(Fail::Input)?;
    if job.out.extension().and_then(|e| e.to_str()) != Some("onnx") {
        return Err(Fail::Input(format!(
            "--out {}: the model file must end in .onnx",
            job.out.display()
        )));
    }
    check_outputs(job)?;
    // One run per set of outputs: a second one is refused here, with the first one's pid.
    let _locks = [lock_path(&job.out), lock_path(&job.checkpoint)]
        .iter()
        .map(|p| rdw_io::RunLock::acquire(p))
        .collect::<Result<Vec<_>, _>>()
        .map_err(io_input)?;
    // Building one environment checks the scenario (path name, obstacle placement).
    let mut probe = make_env(cfg).map_err(|e| Fail::Input(format!("scenario: {e}")))?;
    probe
        .reset(cfg.seed)
        .map_err(|e| Fail::Input(format!("scenario: {e}")))?;
    let (obs_n, k) = (probe.obs_size(), probe.actions());
    drop(probe);

    let mut state = if job.resume {
        read_checkpoint(&job.checkpoint, cfg, obs_n, k)?
    } else {
        State::new(cfg.clone(), obs_n, k)
    };
    check_existing(job)?;

    let mut slots: Vec<Slot> = (0..cfg.envs)
        .map(|i| {
            Slot::new(
                make_env(cfg)?,
                i as u64,
                state.update.wrapping_mul(1_000_000),
                cfg.seed,
            )
        })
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
    // The update of the checkpoint on disk that this run may continue from.
    let mut saved = job.resume.then_some(state.update);
    while state.steps < cfg.steps {
        let update = state.update + 1;
        let row = match ppo::iterate(&mut state, &mut slots) {
            Ok(row) => row,
            Err(stop) => {
                bar.finish_and_clear();
                return Err(stopped(update, &stop, &job.checkpoint, saved));
            }
        };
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
            save_checkpoint(&job.checkpoint, &progress_csv, &state)
                .inspect_err(|_| bar.finish_and_clear())?;
            saved = Some(state.update);
        }
    }
    bar.finish_and_clear();
    let train_wall = started.elapsed().as_secs_f64();

    // Export, check, evaluate; only then replace the files.
    let policy = state.nets.to_policy(&state.norm);
    // The part goes into the file itself, so a loader can refuse it for another part.
    let onnx = policy
        .to_onnx_for(component(cfg).map(|c| c.name()))
        .map_err(Fail::Run)?;
    let sc = envs::scenario(cfg);
    let mut card = serde_json::json!({
        "component": cfg.component,
        "room": room_label(&sc),
        "obstacles": sc.obstacles.random,
        "path": sc.path,
        "scenario": sc,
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
    // The set belongs together: all written to temporary files, then renamed, the card last.
    let svg = plot::learning_curve(&state.history, &cfg.component).map_err(Fail::Run)?;
    let card_text = serde_json::to_string_pretty(&card).map_err(|e| Fail::Run(e.to_string()))?;
    let mut set = rdw_io::OutputSet::new();
    set.stage(&job.out, onnx)
        .stage(sibling(&job.out, "csv"), curve_csv(&state))
        .stage(sibling(&job.out, "svg"), svg)
        .marker(sibling(&job.out, "json"), card_text);
    set.commit().map_err(io_input)?;
    Ok(card)
}

/// The message of a run stopped in update `update`: which update, why, and which checkpoint
/// is left to resume from.
fn stopped(update: u64, stop: &ppo::Stop, checkpoint: &Path, saved: Option<u64>) -> Fail {
    let kept = match saved {
        Some(u) => format!("{} (update {u}) is kept", checkpoint.display()),
        None => "no checkpoint of this run was written".into(),
    };
    Fail::Run(match stop {
        ppo::Stop::Diverged(m) => {
            format!("update {update} diverged: {m}; training stopped, {kept}")
        }
        ppo::Stop::Failed(m) => format!("update {update} failed: {m}; {kept}"),
    })
}

fn curve_csv(state: &State) -> String {
    let mut s = String::from(ppo::Row::CSV_HEADER);
    s.push('\n');
    for r in &state.history {
        s.push_str(&r.csv());
        s.push('\n');
    }
    s
}
