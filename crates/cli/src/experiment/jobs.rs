//! What every experiment does with its journeys: run them over the cores, average a cell,
//! write the CSV of every run and save the outputs as one set.

use super::args::ExperimentArgs;
use crate::{output, progress};
use rayon::prelude::*;
use rdw_core::{Error, Registry, Scenario, Summary};
use std::fmt::Write as _;

/// One journey of an experiment.
pub struct Job {
    /// Row label, e.g. "(ACTG, T2F, S2C)".
    pub controller: String,
    /// What to walk.
    pub scenario: Scenario,
}

/// A finished journey.
pub struct Run {
    /// The job's row label.
    pub controller: String,
    /// What was walked.
    pub scenario: Scenario,
    /// Its measures.
    pub summary: Summary,
}

/// Runs the jobs over the cores with one progress bar counting steps.
pub fn run_jobs(reg: &Registry, jobs: Vec<Job>) -> Result<Vec<Run>, Error> {
    let total: u64 = jobs.iter().map(|j| j.scenario.steps).sum();
    let bar = progress::bar(total, "journeys");
    let out: Result<Vec<Run>, Error> = jobs
        .into_par_iter()
        .map(|j| {
            let mut journey = reg.journey(&j.scenario)?;
            while !journey.done() {
                bar.inc(journey.advance(50_000, &mut ())?);
            }
            Ok(Run {
                controller: j.controller,
                scenario: j.scenario,
                summary: journey.summary(),
            })
        })
        .collect();
    bar.finish_and_clear();
    out
}

/// The outputs of experiment `name` in `a.out`: NAME.svg, NAME.csv, then NAME.md, written
/// as one set through `rdw-io` (the table renamed last marks a complete set).
pub fn save(a: &ExperimentArgs, name: &str, md: &str, csv: &str, svg: String) -> Result<(), Error> {
    let mut set = rdw_io::OutputSet::new();
    set.stage(a.out().join(format!("{name}.svg")), svg)
        .stage(a.out().join(format!("{name}.csv")), csv.as_bytes())
        .marker(a.out().join(format!("{name}.md")), md.as_bytes());
    set.commit().map_err(output::io_err("out"))
}

/// Saves the outputs (`save`, with the CSV of `runs`), prints the table and says where they
/// went.
pub fn finish(a: &ExperimentArgs, md: &str, runs: &[Run], svg: String) -> Result<(), Error> {
    let name = a.which().name();
    save(a, name, md, &runs_csv(runs), svg)?;
    rdw_io::console::out(md)?;
    rdw_io::errln!("wrote {}/{name}.{{md,csv,svg}}", a.out().display())?;
    Ok(())
}

/// A Markdown table's head: the column names, then the separator row.
pub fn table_head(md: &mut String, columns: &[&str]) {
    let _ = writeln!(md, "| {} |", columns.join(" | "));
    let _ = writeln!(md, "|{}", "---|".repeat(columns.len()));
}

/// The CSV of every run.
pub fn runs_csv(runs: &[Run]) -> String {
    let mut s = String::from(
        "controller,translation,reset,curvature,path,obstacles,seed,steps,resets,physical_m,virtual_m,mean_virtual_m_between_resets,median_virtual_m_between_resets,reset_angle_mean_deg,reset_angle_sd_deg,mean_abs_delta_curvature,mean_abs_delta_translation\n",
    );
    let o = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.4}"));
    for r in runs {
        let (sc, m) = (&r.scenario, &r.summary);
        let _ = writeln!(
            s,
            "\"{}\",{},{},{},{},{},{},{},{},{:.2},{:.2},{},{},{},{},{:.7},{:.7}",
            r.controller,
            sc.controller.translation,
            sc.controller.reset,
            sc.controller.curvature,
            sc.path,
            sc.obstacles.random,
            sc.seed,
            m.steps,
            m.resets,
            m.physical_m,
            m.virtual_m,
            o(m.mean_virtual_m_between_resets),
            o(m.median_virtual_m_between_resets),
            o(m.reset_angle_mean_deg),
            o(m.reset_angle_sd_deg),
            m.mean_abs_delta_curvature,
            m.mean_abs_delta_translation
        );
    }
    s
}

/// Mean and sample SD of the resets of the runs matching `f`, and mean |dg_C|, |dg_T|.
pub fn cell(runs: &[Run], f: impl Fn(&Run) -> bool) -> (f64, f64, f64, f64) {
    let v: Vec<&Run> = runs.iter().filter(|r| f(r)).collect();
    let n = v.len().max(1) as f64;
    let mean = v.iter().map(|r| r.summary.resets as f64).sum::<f64>() / n;
    let sd = if v.len() > 1 {
        (v.iter()
            .map(|r| (r.summary.resets as f64 - mean).powi(2))
            .sum::<f64>()
            / (n - 1.0))
            .sqrt()
    } else {
        0.0
    };
    let dc = v
        .iter()
        .map(|r| r.summary.mean_abs_delta_curvature)
        .sum::<f64>()
        / n;
    let dt = v
        .iter()
        .map(|r| r.summary.mean_abs_delta_translation)
        .sum::<f64>()
        / n;
    (mean, sd, dc, dt)
}
