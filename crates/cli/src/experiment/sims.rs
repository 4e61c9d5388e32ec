//! The paper's Simulations 1-3 (SPEC section 7): RL controllers against the heuristic, with
//! the paper's numbers beside ours and the oscillation figure beside every reset count.

use super::args::ExperimentArgs;
use super::jobs::{Job, Run, cell, finish, run_jobs, table_head};
use crate::plot;
use rdw_core::{Component, ControllerSpec, Error, Registry, Scenario};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The model files Simulations 1-3 read from `--models`.
pub const MODELS: [&str; 6] = [
    "rl-curvature.onnx",
    "rl-reset.onnx",
    "rl-translation.onnx",
    "rl-curvature-obs1.onnx",
    "rl-curvature-obs2.onnx",
    "rl-curvature-obs3.onnx",
];

/// A controller of the paper's Table "Algorithm used", as part names.
struct Ctl {
    label: &'static str,
    parts: ControllerSpec,
}

fn model(a: &ExperimentArgs, name: &str, train: &str) -> Result<String, Error> {
    let p: PathBuf = a.models.join(name);
    if !p.is_file() {
        return Err(Error::invalid(
            "models",
            format!(
                "{} is missing (train it: cargo run --release -p train -- {train} --out {})",
                p.display(),
                p.display()
            ),
        ));
    }
    Ok(format!("rl:{}", p.display()))
}

fn heuristic() -> Ctl {
    Ctl {
        label: "heuristic",
        parts: ControllerSpec::default(),
    }
}

fn rl_curvature(
    a: &ExperimentArgs,
    file: &str,
    label: &'static str,
    obstacles: usize,
) -> Result<Ctl, Error> {
    let m = model(
        a,
        file,
        &format!("--component curvature --obstacles {obstacles} --steps 16000000"),
    )?;
    Ok(Ctl {
        label,
        parts: Component::Curvature.with_heuristic(&m),
    })
}

fn jobs(a: &ExperimentArgs, ctls: &[&Ctl], obstacles: &[usize], paths: &[&str]) -> Vec<Job> {
    let mut v = Vec::new();
    for c in ctls {
        for &n in obstacles {
            for p in paths {
                for k in 0..a.seeds() {
                    let mut s = Scenario {
                        steps: a.steps(),
                        seed: a.first_seed() + k,
                        path: (*p).into(),
                        ..Scenario::default()
                    };
                    s.obstacles.random = n;
                    s.controller = c.parts.clone();
                    v.push(Job {
                        controller: c.label.into(),
                        scenario: s,
                    });
                }
            }
        }
    }
    v
}

fn per_100km(a: &ExperimentArgs, resets: f64) -> f64 {
    resets * 1_000_000.0 / a.steps() as f64
}

fn header(md: &mut String, title: &str, a: &ExperimentArgs, secs: f64) {
    let _ = writeln!(md, "# {title}\n");
    let _ = writeln!(
        md,
        "Command: `{} --models {}` ({:.0} km per journey, 15 x 15 m, obstacles (where any) re-placed every 100 m, {} seed(s) per cell, {secs:.1} s). Resets are scaled to 100 km.\n",
        a.command(),
        a.models.display(),
        a.km(),
        a.seeds()
    );
}

fn angle_stats(runs: &[Run], label: &str) -> (f64, f64) {
    let v: Vec<&Run> = runs.iter().filter(|r| r.controller == label).collect();
    let n = v.len().max(1) as f64;
    (
        v.iter()
            .filter_map(|r| r.summary.reset_angle_mean_deg)
            .sum::<f64>()
            / n,
        v.iter()
            .filter_map(|r| r.summary.reset_angle_sd_deg)
            .sum::<f64>()
            / n,
    )
}

/// Simulation 1: which part is RL suited to? No obstacles, random paths.
pub fn sim1(reg: &Registry, a: &ExperimentArgs) -> Result<(), Error> {
    let h = heuristic();
    let c = rl_curvature(a, "rl-curvature.onnx", "RL-curvature", 0)?;
    let r = Ctl {
        label: "RL-reset",
        parts: Component::Reset.with_heuristic(&model(
            a,
            "rl-reset.onnx",
            "--component reset --obstacles 0 --steps 16000000",
        )?),
    };
    let t = Ctl {
        label: "RL-translation",
        parts: Component::Translation.with_heuristic(&model(
            a,
            "rl-translation.onnx",
            "--component translation --obstacles 0 --steps 16000000",
        )?),
    };
    let ctls = [(&h, 3994.0), (&c, 3996.0), (&r, 4226.0), (&t, 4152.0)];
    let t0 = std::time::Instant::now();
    let runs = run_jobs(
        reg,
        jobs(
            a,
            &ctls.iter().map(|x| x.0).collect::<Vec<_>>(),
            &[0],
            &["random"],
        ),
    )?;
    let mut md = String::new();
    header(
        &mut md,
        "Simulation 1: one part replaced by RL, no obstacles",
        a,
        t0.elapsed().as_secs_f64(),
    );
    table_head(
        &mut md,
        &[
            "controller",
            "parts (translation, reset, curvature)",
            "resets / 100 km",
            "paper",
            "ours vs paper",
            "reset angle mean +- SD (deg)",
            "mean abs delta g_C",
            "mean abs delta g_T",
        ],
    );
    let mut series = Vec::new();
    for (ctl, paper) in ctls {
        let cl = cell(&runs, |x| x.controller == ctl.label);
        let ours = per_100km(a, cl.0);
        let (am, asd) = angle_stats(&runs, ctl.label);
        let _ = writeln!(
            md,
            "| {} | {}, {}, {} | {ours:.0} | {paper:.0} | {:+.1} % | {am:.1} +- {asd:.1} | {:.6} | {:.6} |",
            ctl.label,
            short(&ctl.parts.translation),
            short(&ctl.parts.reset),
            short(&ctl.parts.curvature),
            100.0 * (ours / paper - 1.0),
            cl.2,
            cl.3
        );
        series.push((ctl.label.to_string(), vec![ours, paper]));
    }
    let _ = writeln!(
        md,
        "\nChart: `sim1.svg` (ours, then the paper's, per controller)."
    );
    let svg = plot::grouped_bars(
        &a.out().join("sim1.svg"),
        "Simulation 1: resets per 100 km, no obstacles",
        &["ours", "paper"],
        "",
        &series,
    )?;
    finish(a, &md, &runs, svg)
}

fn short(part: &str) -> String {
    match part.strip_prefix("rl:") {
        Some(f) => format!(
            "RL ({})",
            Path::new(f)
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        ),
        None => part.to_uppercase(),
    }
}

/// Simulation 2: obstacles. Increase of resets over the same controller with no obstacles.
pub fn sim2(reg: &Registry, a: &ExperimentArgs) -> Result<(), Error> {
    let h = heuristic();
    let rl0 = rl_curvature(a, "rl-curvature.onnx", "RL (no obstacles)", 0)?;
    let re: Vec<Ctl> = (1..=3)
        .map(|n| {
            let label: &'static str = ["RL retrained 1", "RL retrained 2", "RL retrained 3"][n - 1];
            rl_curvature(a, &format!("rl-curvature-obs{n}.onnx"), label, n)
        })
        .collect::<Result<_, _>>()?;
    let t0 = std::time::Instant::now();
    let mut all = jobs(a, &[&h, &rl0], &[0, 1, 2, 3], &["random"]);
    for (i, c) in re.iter().enumerate() {
        all.extend(jobs(a, &[c], &[i + 1], &["random"]));
    }
    let runs = run_jobs(reg, all)?;
    let get = |label: &str, n: usize| {
        cell(&runs, |x| {
            x.controller == label && x.scenario.obstacles.random == n
        })
    };
    let (h0, r0) = (get(h.label, 0).0, get(rl0.label, 0).0);
    let paper = [[39.4, 33.9, 23.3], [73.4, 60.3, 46.6], [110.0, 91.7, 67.4]];
    let mut md = String::new();
    header(
        &mut md,
        "Simulation 2: obstacles",
        a,
        t0.elapsed().as_secs_f64(),
    );
    let _ = writeln!(
        md,
        "Increase of resets over the same controller with no obstacles (both RL columns over the no-obstacle model at 0 obstacles: {:.0} resets / 100 km; heuristic: {:.0}).\n",
        per_100km(a, r0),
        per_100km(a, h0)
    );
    table_head(
        &mut md,
        &[
            "obstacles",
            "heuristic",
            "paper",
            "RL trained without obstacles",
            "paper",
            "RL retrained with n obstacles",
            "paper",
        ],
    );
    let mut series = vec![
        ("heuristic".to_string(), vec![]),
        ("RL trained without obstacles".to_string(), vec![]),
        ("RL retrained with n".to_string(), vec![]),
    ];
    for n in 1..=3 {
        let (hh, rr, rt) = (get(h.label, n), get(rl0.label, n), get(re[n - 1].label, n));
        let inc = |x: f64, base: f64| 100.0 * (x / base - 1.0);
        let p = paper[n - 1];
        let _ = writeln!(
            md,
            "| {n} | {:+.1} % ({:.0}) | +{} % | {:+.1} % ({:.0}) | +{} % | {:+.1} % ({:.0}) | +{} % |",
            inc(hh.0, h0),
            per_100km(a, hh.0),
            p[0],
            inc(rr.0, r0),
            per_100km(a, rr.0),
            p[1],
            inc(rt.0, r0),
            per_100km(a, rt.0),
            p[2]
        );
        series[0].1.push(per_100km(a, hh.0));
        series[1].1.push(per_100km(a, rr.0));
        series[2].1.push(per_100km(a, rt.0));
    }
    let _ = writeln!(md, "\n## Gain oscillation, same runs\n");
    table_head(
        &mut md,
        &[
            "controller",
            "obstacles",
            "resets / 100 km",
            "mean abs delta g_C",
            "mean abs delta g_T",
        ],
    );
    for label in [h.label, rl0.label, re[0].label, re[1].label, re[2].label] {
        for n in 0..=3 {
            let c = get(label, n);
            if runs
                .iter()
                .any(|x| x.controller == label && x.scenario.obstacles.random == n)
            {
                let _ = writeln!(
                    md,
                    "| {label} | {n} | {:.0} | {:.6} | {:.6} |",
                    per_100km(a, c.0),
                    c.2,
                    c.3
                );
            }
        }
    }
    let _ = writeln!(md, "\nChart: `sim2.svg`.");
    let svg = plot::grouped_bars(
        &a.out().join("sim2.svg"),
        "Simulation 2: resets per 100 km with obstacles",
        &["1", "2", "3"],
        "obstacles",
        &series,
    )?;
    finish(a, &md, &runs, svg)
}

/// Simulation 3: path types, no obstacles.
pub fn sim3(reg: &Registry, a: &ExperimentArgs) -> Result<(), Error> {
    let h = heuristic();
    let c = rl_curvature(a, "rl-curvature.onnx", "RL-curvature", 0)?;
    let paths = [
        "office",
        "exploration-small",
        "exploration-large",
        "long-walk",
        "random",
    ];
    let verdict = [
        "RL worse",
        "RL worse",
        "RL slightly better",
        "RL better",
        "equal (Simulation 1)",
    ];
    let t0 = std::time::Instant::now();
    let runs = run_jobs(reg, jobs(a, &[&h, &c], &[0], &paths))?;
    let get = |label: &str, p: &str| cell(&runs, |x| x.controller == label && x.scenario.path == p);
    let mut md = String::new();
    header(
        &mut md,
        "Simulation 3: path types, no obstacles",
        a,
        t0.elapsed().as_secs_f64(),
    );
    table_head(
        &mut md,
        &[
            "path",
            "heuristic resets / 100 km",
            "RL-curvature",
            "RL vs heuristic",
            "paper",
            "heuristic mean abs delta g_C",
            "RL mean abs delta g_C",
        ],
    );
    let mut series = vec![
        ("heuristic".to_string(), vec![]),
        ("RL-curvature".to_string(), vec![]),
    ];
    for (p, v) in paths.iter().zip(verdict) {
        let (hh, rr) = (get(h.label, p), get(c.label, p));
        let _ = writeln!(
            md,
            "| {p} | {:.0} | {:.0} | {:+.1} % | {v} | {:.6} | {:.6} |",
            per_100km(a, hh.0),
            per_100km(a, rr.0),
            100.0 * (rr.0 / hh.0 - 1.0),
            hh.2,
            rr.2
        );
        series[0].1.push(per_100km(a, hh.0));
        series[1].1.push(per_100km(a, rr.0));
    }
    let _ = writeln!(md, "\nChart: `sim3.svg`.");
    let svg = plot::grouped_bars(
        &a.out().join("sim3.svg"),
        "Simulation 3: resets per 100 km by path",
        &paths,
        "path",
        &series,
    )?;
    finish(a, &md, &runs, svg)
}
