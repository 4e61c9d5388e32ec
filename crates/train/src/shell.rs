//! The trainer's command-line shell (feature `native`): output files checked, locked and
//! written as one set, checkpoints on disk, the progress bar, the SVG plot.

use crate::config::Config;
use crate::ppo::{self, State};
use crate::session::Session;
use crate::{Fail, check_state, checkpoint_text, curve_csv, parse_checkpoint, plot};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What the command line asked for, after merging the config file.
#[derive(Clone, Debug)]
pub struct Job {
    /// The files the command line read (`--config`, `--scenario`, `--room-file`): no output
    /// may be one of them, `--overwrite` or not (`rdw_io::Inputs`). The scenario's own
    /// recorded walks are added by [`run`].
    pub inputs: rdw_io::Inputs,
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

/// Writes the checkpoint and the curve so far (`curve`, beside it) as one set, the checkpoint
/// last; refuses a state that could not be resumed (it would replace a good checkpoint).
fn save_checkpoint(path: &Path, curve: &Path, state: &State) -> Result<(), Fail> {
    let text = checkpoint_text(state).map_err(Fail::Run)?;
    let mut set = rdw_io::OutputSet::new();
    set.stage(curve, curve_csv(state)).marker(path, text);
    set.commit().map_err(io_input)
}

fn load_checkpoint(path: &Path) -> Result<State, Fail> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Fail::Input(format!("--resume: {}: {e}", path.display())))?;
    parse_checkpoint(&text).map_err(|e| Fail::Input(format!("--resume: {}: {e}", path.display())))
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

/// The files the run reads: the command line's ([`Job::inputs`]) and the training
/// scenario's recorded walks (`replay:DIR`).
fn inputs(job: &Job) -> rdw_io::Inputs {
    let mut inputs = job.inputs.clone();
    let path = crate::envs::scenario(&job.config).path;
    if let Some(dir) = path.strip_prefix("replay:")
        && Path::new(dir).exists()
    {
        inputs.add(format!("(the path {path})"), dir);
    }
    inputs
}

/// The checks before any training: no output (or lock) is an input, no two outputs (or their
/// locks) are one file, every output's folder exists (it is created) and accepts a new file,
/// no output is a folder or a device. Existing files are looked at later, under the lock.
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
    // No output (nor lock) replaces an input, whatever --overwrite says.
    let inputs = inputs(job);
    for (what, p) in &all {
        inputs
            .check(p)
            .map_err(|e| Fail::Input(format!("{what} {e}")))?;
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
    let (obs_n, k) = crate::session::env_shape(cfg)?;
    let state = if job.resume {
        read_checkpoint(&job.checkpoint, cfg, obs_n, k)?
    } else {
        State::new(cfg.clone(), obs_n, k)
    };
    check_existing(job)?;
    let mut session = Session::resume(state)?;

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
    bar.set_position(session.state.steps.min(cfg.steps));
    let plain = !job.quiet && !std::io::stderr().is_terminal();
    // The curve so far lives beside the checkpoint; NAME.csv is replaced only at the end.
    let progress_csv = sibling(&job.checkpoint, "csv");
    let started = Instant::now();
    // The update of the checkpoint on disk that this run may continue from.
    let mut saved = job.resume.then_some(session.state.update);
    while !session.done() {
        let update = session.state.update + 1;
        let row = match session.iterate() {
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
        let state = &session.state;
        bar.set_position(state.steps.min(cfg.steps));
        bar.set_message(msg.clone());
        if plain {
            rdw_io::errln!(
                "update {} steps {} {msg} | rollout {:.2}s (env {:.2}s act {:.2}s cpu) forward {:.2}s backward {:.2}s adam {:.2}s",
                row.update,
                row.steps,
                row.t_rollout,
                row.t_env,
                row.t_act,
                row.t_forward,
                row.t_backward,
                row.t_optimizer
            )
            .inspect_err(|_| bar.finish_and_clear())?;
        }
        if state.update % cfg.checkpoint_every == 0 || state.steps >= cfg.steps {
            save_checkpoint(&job.checkpoint, &progress_csv, state)
                .inspect_err(|_| bar.finish_and_clear())?;
            saved = Some(state.update);
        }
    }
    bar.finish_and_clear();
    let train_wall = started.elapsed().as_secs_f64();

    // Export, check, evaluate; only then replace the files.
    let crate::session::Exported { onnx, card } = session.finish(train_wall)?;
    let state = &session.state;
    // The set belongs together: all written to temporary files, then renamed, the card last.
    let svg = plot::learning_curve(&state.history, &cfg.component).map_err(Fail::Run)?;
    let card_text = serde_json::to_string_pretty(&card).map_err(|e| Fail::Run(e.to_string()))?;
    let mut set = rdw_io::OutputSet::new();
    set.stage(&job.out, onnx)
        .stage(sibling(&job.out, "csv"), curve_csv(state))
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
