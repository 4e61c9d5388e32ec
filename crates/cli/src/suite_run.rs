//! `rdw suite run` and `rdw suite compare`: every row of a suite over every cell (rayon, one
//! progress bar), resumable through a journal of completed runs in the output folder, the
//! field's metrics per run through an observer, then the statistics and the outputs
//! (results.json, LEADERBOARD.md, SVG charts) written as one set.

use crate::stats;
use clap::{Args, Subcommand};
use rayon::prelude::*;
use rdw_core::{Error, Registry};
use rdw_suite::Plan;
pub use rdw_suite::{
    CellInfo, CellStat, METRICS, MeanCi, Overall, Provenance, Results, RunMetrics, RunRecord,
    STEINICKE_CURVATURE, STEINICKE_TRANSLATION, walk,
};
use rdw_suite::{Suite, sha256_hex};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

#[derive(Subcommand)]
pub enum SuiteCommand {
    /// Run every row of the suite over every cell (or the quick subset); resumable.
    Run(RunArgs),
    /// Which differences between two results.json are significant (paired by replicate).
    Compare(CompareArgs),
    /// Re-walk the runs of a results.json with this build: does every number reproduce?
    Verify(crate::suite_verify::VerifyArgs),
    /// Write LEADERBOARD.md, the charts and leaderboard.json again from a results.json.
    Report(ReportArgs),
}

#[derive(Args)]
pub struct SuiteArgs {
    #[command(subcommand)]
    pub command: SuiteCommand,
}

#[derive(Args)]
pub struct RunArgs {
    /// The suite file.
    #[arg(long, default_value = "suites/rdw-2027.2.toml")]
    suite: PathBuf,
    /// Rows to run: names and @groups (@heuristic, @field, @learned), comma separated; the
    /// baseline always runs. Default: every row.
    #[arg(long)]
    controllers: Option<String>,
    /// Only the cells the file lists under [quick].
    #[arg(long)]
    quick: bool,
    /// Only these cells (ids as in results.json, e.g. sq10/random/b0.2), comma separated.
    #[arg(long)]
    cells: Option<String>,
    /// Output folder: journal.jsonl (completed runs; a rerun skips them), results.json,
    /// LEADERBOARD.md, charts.
    #[arg(long)]
    out: PathBuf,
    /// Replace results of an earlier run in --out (and start a journal of another suite or
    /// binary afresh).
    #[arg(long)]
    overwrite: bool,
}

#[derive(Args)]
pub struct ReportArgs {
    /// The results.json to report.
    results: PathBuf,
    /// The suite file it was run on (default: the path the result names).
    #[arg(long)]
    suite: Option<PathBuf>,
    /// Output folder for LEADERBOARD.md, the charts and leaderboard.json.
    #[arg(long)]
    out: PathBuf,
    /// Replace those files if they exist.
    #[arg(long)]
    overwrite: bool,
}

#[derive(Args)]
pub struct CompareArgs {
    /// The results before.
    a: PathBuf,
    /// The results after.
    b: PathBuf,
    /// The metric compared (a field of a run's metrics; lower is better for resets).
    #[arg(long, default_value = "resets_per_100m")]
    metric: String,
}

pub fn run(reg: &Registry, a: &SuiteArgs) -> Result<(), Error> {
    match &a.command {
        SuiteCommand::Run(r) => run_suite(reg, r),
        SuiteCommand::Compare(c) => compare(c),
        SuiteCommand::Verify(v) => crate::suite_verify::verify(reg, v),
        SuiteCommand::Report(r) => report(reg, r),
    }
}

// ---------------------------------------------------------------------------------------
// Journal and provenance.

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct JournalHeader {
    journal: String,
    suite_version: String,
    suite_sha256: String,
    binary_sha256: String,
}

/// The running binary's SHA-256 (traced into results.json).
pub fn binary_sha256() -> String {
    std::env::current_exe()
        .and_then(std::fs::read)
        .map(|b| sha256_hex(&b))
        .unwrap_or_else(|_| "unknown".into())
}

fn io(field: &str) -> impl Fn(rdw_io::IoError) -> Error + '_ {
    move |e| Error::invalid(field, e.to_string())
}

/// Reads the journal: its records, or none (absent). A journal of another suite file or
/// binary is refused unless `overwrite` (then it starts afresh).
fn read_journal(
    path: &Path,
    header: &JournalHeader,
    overwrite: bool,
) -> Result<Vec<RunRecord>, Error> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => {
            return Err(Error::invalid(
                "out",
                format!("cannot read {}: {e}", path.display()),
            ));
        }
    };
    let mut lines = text.lines();
    let bad = |what: &str| Error::invalid("out", format!("{}: {what}", path.display()));
    let h: JournalHeader = lines
        .next()
        .and_then(|l| serde_json::from_str(l).ok())
        .ok_or_else(|| bad("not a suite journal (first line)"))?;
    if h != *header {
        if overwrite {
            return Ok(Vec::new());
        }
        let what = if h.suite_sha256 != header.suite_sha256 {
            format!(
                "another suite file ({} {})",
                h.suite_version,
                &h.suite_sha256[..12.min(h.suite_sha256.len())]
            )
        } else {
            "another build of rdw".to_string()
        };
        return Err(bad(&format!(
            "journal of {what}; pass --overwrite to start afresh or use another --out"
        )));
    }
    lines
        .enumerate()
        .map(|(i, l)| serde_json::from_str(l).map_err(|e| bad(&format!("line {}: {e}", i + 2))))
        .collect()
}

fn journal_text(header: &JournalHeader, records: &[RunRecord]) -> String {
    let mut s = serde_json::to_string(header).expect("serialises");
    s.push('\n');
    for r in records {
        s.push_str(&serde_json::to_string(r).expect("serialises"));
        s.push('\n');
    }
    s
}

// ---------------------------------------------------------------------------------------
// The run.

/// The output files of a run, in the folder (with the charts). leaderboard.json is
/// results.json without its runs: what the page's leaderboard view loads.
pub const OUTPUTS: [&str; 3] = ["results.json", "LEADERBOARD.md", "leaderboard.json"];

/// Stages LEADERBOARD.md, the charts and leaderboard.json of `results` in `out`.
fn stage_report(
    set: &mut rdw_io::OutputSet,
    out: &Path,
    suite: &Suite,
    results: &Results,
) -> Result<(), Error> {
    let (md, charts) = crate::suite_report::render(suite, results)?;
    for (name, svg) in charts {
        set.stage(out.join(name), svg);
    }
    set.stage(out.join("LEADERBOARD.md"), md.as_bytes());
    let compact = Results {
        runs: Vec::new(),
        ..results.clone()
    };
    set.stage(
        out.join("leaderboard.json"),
        serde_json::to_string(&compact).expect("serialises"),
    );
    Ok(())
}

/// `rdw suite report`: the report files of a results.json, without walking.
fn report(reg: &Registry, a: &ReportArgs) -> Result<(), Error> {
    let r = read_results(&a.results)?;
    let suite = crate::suite_verify::suite_of(reg, &r, a.suite.as_deref())?;
    let ids: Vec<usize> = r
        .cells
        .iter()
        .map(|c| {
            suite
                .cells
                .iter()
                .position(|x| x.id == c.id)
                .ok_or_else(|| {
                    Error::invalid("results", format!("cell {} is not in the suite", c.id))
                })
        })
        .collect::<Result<_, _>>()?;
    std::fs::create_dir_all(&a.out)
        .map_err(|e| Error::invalid("out", format!("cannot create {}: {e}", a.out.display())))?;
    for f in OUTPUTS[1..]
        .iter()
        .map(|s| s.to_string())
        .chain(crate::suite_report::chart_names(&suite, &ids))
    {
        rdw_io::check_writable(&a.out.join(f), a.overwrite).map_err(io("out"))?;
    }
    let mut set = rdw_io::OutputSet::new();
    stage_report(&mut set, &a.out, &suite, &r)?;
    set.commit().map_err(io("out"))?;
    eprintln!("wrote {}", a.out.join("LEADERBOARD.md").display());
    Ok(())
}

fn run_suite(reg: &Registry, a: &RunArgs) -> Result<(), Error> {
    let suite = Suite::load(&a.suite, reg)?;
    let plan = Plan::new(
        reg,
        &suite,
        a.controllers.as_deref(),
        a.quick,
        a.cells.as_deref(),
    )?;
    let cells = plan.cells.clone();
    let out = &a.out;
    std::fs::create_dir_all(out)
        .map_err(|e| Error::invalid("out", format!("cannot create {}: {e}", out.display())))?;
    let _lock = rdw_io::RunLock::acquire(&out.join("suite.lock")).map_err(io("out"))?;
    let chart_names = crate::suite_report::chart_names(&suite, &cells);
    for f in OUTPUTS
        .iter()
        .map(|s| s.to_string())
        .chain(chart_names.iter().cloned())
    {
        rdw_io::check_writable(&out.join(f), a.overwrite).map_err(io("out"))?;
    }
    let header = JournalHeader {
        journal: "rdw-suite".into(),
        suite_version: suite.file.version.clone(),
        suite_sha256: suite.sha256.clone(),
        binary_sha256: binary_sha256(),
    };
    let jpath = out.join("journal.jsonl");
    let mut done = read_journal(&jpath, &header, a.overwrite)?;
    let have: HashSet<_> = done.iter().map(RunRecord::key).collect();
    let jobs: Vec<_> = plan
        .jobs
        .iter()
        .copied()
        .filter(|&j| !have.contains(&Plan::key(&suite, j)))
        .collect();
    let total = jobs.len() + have.len();
    eprintln!(
        "suite {} ({}): {} rows x {} cells, {} runs ({} in the journal)",
        suite.file.version,
        a.suite.display(),
        plan.rows.len(),
        cells.len(),
        total,
        have.len()
    );
    let t0 = std::time::Instant::now();
    let bar = crate::experiment::bar(jobs.len() as u64, "suite runs");
    // Batches: the journal is rewritten (atomically, through rdw-io) after each; about 40
    // batches in all so the rewrites stay a small part of the work.
    let batch = (jobs.len() / 40).max(64);
    for chunk in jobs.chunks(batch) {
        let new: Result<Vec<RunRecord>, Error> = chunk
            .par_iter()
            .map(|&j| {
                let rec = Plan::walk(reg, &suite, j);
                bar.inc(1);
                rec
            })
            .collect();
        done.extend(new?);
        rdw_io::write_atomic(&jpath, journal_text(&header, &done).as_bytes()).map_err(io("out"))?;
    }
    bar.finish_and_clear();
    let secs = t0.elapsed().as_secs_f64();
    let command = format!(
        "rdw suite run --suite {}{}{}{} --out {}",
        a.suite.display(),
        a.controllers
            .as_ref()
            .map_or(String::new(), |c| format!(" --controllers {c}")),
        if a.quick { " --quick" } else { "" },
        a.cells
            .as_ref()
            .map_or(String::new(), |c| format!(" --cells {c}")),
        out.display()
    );
    let results = plan.results(&suite, done, header.binary_sha256.clone(), command, secs);
    let mut set = rdw_io::OutputSet::new();
    stage_report(&mut set, out, &suite, &results)?;
    set.marker(
        out.join("results.json"),
        serde_json::to_string_pretty(&results).expect("serialises"),
    );
    set.commit().map_err(io("out"))?;
    eprintln!(
        "{} runs in {secs:.1} s; wrote {}",
        results.runs.len(),
        out.join("LEADERBOARD.md").display()
    );
    Ok(())
}

// ---------------------------------------------------------------------------------------
// compare

fn read_results(p: &Path) -> Result<Results, Error> {
    let text = std::fs::read_to_string(p)
        .map_err(|e| Error::invalid("results", format!("cannot read {}: {e}", p.display())))?;
    serde_json::from_str(&text)
        .map_err(|e| Error::invalid("results", format!("{}: {e}", p.display())))
}

fn compare(c: &CompareArgs) -> Result<(), Error> {
    let (a, b) = (read_results(&c.a)?, read_results(&c.b)?);
    if !crate::suite_run::METRICS
        .iter()
        .any(|(m, _, _)| *m == c.metric)
    {
        return Err(Error::invalid(
            "metric",
            format!(
                "'{}' (allowed: {})",
                c.metric,
                METRICS.iter().map(|m| m.0).collect::<Vec<_>>().join(", ")
            ),
        ));
    }
    let pa = &a.provenance;
    let pb = &b.provenance;
    println!(
        "A: {} (suite {} {}, binary {})",
        c.a.display(),
        pa.suite_version,
        &pa.suite_sha256[..12],
        &pa.binary_sha256[..12.min(pa.binary_sha256.len())]
    );
    println!(
        "B: {} (suite {} {}, binary {})",
        c.b.display(),
        pb.suite_version,
        &pb.suite_sha256[..12],
        &pb.binary_sha256[..12.min(pb.binary_sha256.len())]
    );
    if pa.suite_sha256 != pb.suite_sha256 {
        println!(
            "note: the suite files differ; only cells and replicates present in both are compared"
        );
    }
    let index = |r: &Results| -> HashMap<(String, String, String), f64> {
        r.runs
            .iter()
            .filter_map(|x| x.metrics.get(&c.metric).map(|v| (x.key(), v)))
            .collect()
    };
    let (ia, ib) = (index(&a), index(&b));
    // Pairs (controller, cell) with every replicate in both.
    let mut groups: BTreeMap<(String, String), Vec<(f64, f64)>> = BTreeMap::new();
    for (k, va) in &ia {
        if let Some(vb) = ib.get(k) {
            groups
                .entry((k.0.clone(), k.1.clone()))
                .or_default()
                .push((*va, *vb));
        }
    }
    let keys: Vec<_> = groups.keys().cloned().collect();
    let tests: Vec<stats::Wilcoxon> = keys
        .iter()
        .map(|k| stats::wilcoxon(&groups[k].iter().map(|(x, y)| y - x).collect::<Vec<_>>()))
        .collect();
    let adj = stats::holm(&tests.iter().map(|t| t.p).collect::<Vec<_>>());
    let alpha = pb.alpha;
    let mut sig = 0;
    println!(
        "\n{} (B - A), paired by replicate, Wilcoxon signed-rank, Holm over all {} controller x cell pairs, alpha {alpha}:",
        c.metric,
        keys.len()
    );
    println!("| controller | cell | n | mean A | mean B | B - A | p (Holm) |");
    println!("|---|---|---|---|---|---|---|");
    for ((k, t), p) in keys.iter().zip(&tests).zip(&adj) {
        let v = &groups[k];
        let ma = v.iter().map(|x| x.0).sum::<f64>() / v.len() as f64;
        let mb = v.iter().map(|x| x.1).sum::<f64>() / v.len() as f64;
        if *p < alpha {
            sig += 1;
            println!(
                "| {} | {} | {} | {ma:.3} | {mb:.3} | {:+.3} | {p:.2e} |",
                k.0,
                k.1,
                t.n.max(v.len()),
                mb - ma
            );
        }
    }
    let identical = keys
        .iter()
        .filter(|k| groups[*k].iter().all(|(x, y)| x == y))
        .count();
    println!(
        "\n{sig} of {} differences significant; {identical} pairs identical in every replicate.",
        keys.len()
    );
    Ok(())
}
