//! The paper's preliminary simulation: CTG/ACTG x T2C/T2F with S2C at 0-3 obstacles, the
//! paper's figures beside ours.

use super::args::ExperimentArgs;
use super::jobs::{Job, Run, cell, finish, run_jobs, table_head};
use crate::plot;
use rdw_core::{Error, Registry, Scenario};
use std::fmt::Write as _;

const PRELIM: [(&str, &str); 4] = [
    ("ctg", "t2c"),
    ("ctg", "t2f"),
    ("actg", "t2c"),
    ("actg", "t2f"),
];

/// The preliminary simulation: the four heuristic combinations with S2C at 0-3 obstacles.
pub fn preliminary(reg: &Registry, a: &ExperimentArgs) -> Result<(), Error> {
    let mut jobs = Vec::new();
    for (t, r) in PRELIM {
        for obstacles in 0..=3 {
            for k in 0..a.seeds() {
                let mut s = Scenario {
                    steps: a.steps(),
                    seed: a.first_seed() + k,
                    ..Scenario::default()
                };
                s.obstacles.random = obstacles;
                s.controller = rdw_core::ControllerSpec::parts(t, r, "s2c");
                jobs.push(Job {
                    controller: s.controller.label(),
                    scenario: s,
                });
            }
        }
    }
    let t0 = std::time::Instant::now();
    let runs = run_jobs(reg, jobs)?;
    let secs = t0.elapsed().as_secs_f64();

    let get = |t: &str, r: &str, n: usize| {
        cell(&runs, |x| {
            x.scenario.controller.translation == t
                && x.scenario.controller.reset == r
                && x.scenario.obstacles.random == n
        })
    };
    let km = a.km();
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Preliminary simulation: heuristic combinations with S2C\n"
    );
    let _ = writeln!(
        md,
        "Command: `{}` ({km:.0} km per journey, random path, 15 x 15 m, {} seed(s) per cell, {secs:.1} s wall time).\n",
        a.command(),
        a.seeds()
    );
    let _ = writeln!(
        md,
        "## Resets per journey (mean{} over seeds)\n",
        if a.seeds() > 1 { " +- SD" } else { "" }
    );
    table_head(
        &mut md,
        &["controller", "0 obstacles", "1", "2", "3", "0 -> 3"],
    );
    let mut series = Vec::new();
    for (t, r) in PRELIM {
        let cells: Vec<(f64, f64, f64, f64)> = (0..=3).map(|n| get(t, r, n)).collect();
        let fmt = |c: &(f64, f64, f64, f64)| {
            if a.seeds() > 1 {
                format!("{:.0} +- {:.0}", c.0, c.1)
            } else {
                format!("{:.0}", c.0)
            }
        };
        let _ = writeln!(
            md,
            "| ({}, {}, S2C) | {} | {} | {} | {} | {:+.1} % |",
            t.to_uppercase(),
            r.to_uppercase(),
            fmt(&cells[0]),
            fmt(&cells[1]),
            fmt(&cells[2]),
            fmt(&cells[3]),
            100.0 * (cells[3].0 / cells[0].0 - 1.0)
        );
        series.push((
            format!("({}, {}, S2C)", t.to_uppercase(), r.to_uppercase()),
            cells.iter().map(|c| c.0).collect::<Vec<f64>>(),
        ));
    }
    let _ = writeln!(
        md,
        "\n## Gain oscillation (mean |delta g| per step), same runs\n"
    );
    table_head(
        &mut md,
        &[
            "controller",
            "obstacles",
            "mean abs delta g_C (1/m)",
            "mean abs delta g_T",
        ],
    );
    for (t, r) in PRELIM {
        for n in 0..=3 {
            let c = get(t, r, n);
            let _ = writeln!(
                md,
                "| ({}, {}, S2C) | {n} | {:.6} | {:.6} |",
                t.to_uppercase(),
                r.to_uppercase(),
                c.2,
                c.3
            );
        }
    }
    let gain = |t: &str| {
        let (t2c, t2f) = (get(t, "t2c", 3).0, get(t, "t2f", 3).0);
        100.0 * (1.0 - t2f / t2c)
    };
    let fb = |t: &str, r: &str, n: usize| {
        fallbacks(&runs, |x| {
            x.scenario.controller.translation == t
                && x.scenario.controller.reset == r
                && x.scenario.obstacles.random == n
        })
    };
    // If a blocked chosen heading cost a second reset instead of falling back to T2F.
    let gain_twice = |t: &str| {
        let (t2c, t2f) = (
            get(t, "t2c", 3).0 + fb(t, "t2c", 3),
            get(t, "t2f", 3).0 + fb(t, "t2f", 3),
        );
        100.0 * (1.0 - t2f / t2c)
    };
    let heur0 = get("actg", "t2f", 0).0 * 1_000_000.0 / a.steps() as f64;
    let best_everywhere = (0..=3).all(|n| {
        PRELIM
            .iter()
            .all(|(t, r)| get("actg", "t2f", n).0 <= get(t, r, n).0)
    });
    let _ = writeln!(md, "\n## Against the paper\n");
    table_head(&mut md, &["claim", "paper", "ours"]);
    let _ = writeln!(
        md,
        "| (ACTG, T2F, S2C), 0 obstacles, resets per 100 km | 3994 | {heur0:.0} ({:+.1} %) |",
        100.0 * (heur0 / 3994.0 - 1.0)
    );
    for (t, r) in PRELIM {
        let inc = 100.0 * (get(t, r, 3).0 / get(t, r, 0).0 - 1.0);
        let _ = writeln!(
            md,
            "| ({}, {}, S2C) resets, 0 -> 3 obstacles | about double{} | {inc:+.1} % |",
            t.to_uppercase(),
            r.to_uppercase(),
            if (t, r) == ("actg", "t2f") {
                " (+110 % in Simulation 2)"
            } else {
                ""
            }
        );
    }
    // The paper's T2F-over-T2C gains with each translation gain, then the same counting a
    // blocked T2C heading as a second reset.
    let gains: [(&str, &str, &dyn Fn(&str) -> f64); 2] = [
        ("T2F fewer resets than T2C at 3 obstacles, with ", "", &gain),
        (
            "same, with ",
            ", counting a blocked T2C heading as a second reset",
            &gain_twice,
        ),
    ];
    for (before, after, f) in gains {
        for (t, paper) in [("ctg", "20.5"), ("actg", "26.8")] {
            let _ = writeln!(
                md,
                "| {before}{}{after} | {paper} % | {:.1} % |",
                t.to_uppercase(),
                f(t)
            );
        }
    }
    let _ = writeln!(
        md,
        "| (ACTG, T2F, S2C) fewest resets in every room | yes | {} |",
        if best_everywhere { "yes" } else { "no" }
    );
    let _ = writeln!(
        md,
        "\nResets whose chosen heading was blocked (the spec falls back to T2F's heading and counts one reset), at 3 obstacles: (CTG, T2C) {:.0}, (ACTG, T2C) {:.0}, (CTG, T2F) {:.0}, (ACTG, T2F) {:.0}.",
        fb("ctg", "t2c", 3),
        fb("actg", "t2c", 3),
        fb("ctg", "t2f", 3),
        fb("actg", "t2f", 3)
    );
    let _ = writeln!(
        md,
        "\nChart: `preliminary.svg`; every run: `preliminary.csv`."
    );

    let svg = plot::grouped_bars(
        &a.out().join("preliminary.svg"),
        "Resets per journey, S2C curvature (preliminary simulation)",
        &["0", "1", "2", "3"],
        "obstacles",
        &series,
    )?;
    finish(a, &md, &runs, svg)
}

/// Mean fallback resets (blocked chosen heading) of the runs matching `f`.
fn fallbacks(runs: &[Run], f: impl Fn(&Run) -> bool) -> f64 {
    let v: Vec<&Run> = runs.iter().filter(|r| f(r)).collect();
    v.iter()
        .map(|r| r.summary.fallback_resets as f64)
        .sum::<f64>()
        / v.len().max(1) as f64
}
