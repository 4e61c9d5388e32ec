//! `rdw suite run` and `rdw suite compare`: every row of a suite over every cell (rayon, one
//! progress bar), resumable through a journal of completed runs in the output folder, the
//! field's metrics per run through an observer, then the statistics and the outputs
//! (results.json, LEADERBOARD.md, SVG charts) written as one set.

use crate::stats;
use crate::suite::{Suite, sha256_hex};
use clap::{Args, Subcommand};
use rayon::prelude::*;
use rdw_core::{Error, Observer, Registry, ResetEvent, StepEvent};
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
}

#[derive(Args)]
pub struct SuiteArgs {
    #[command(subcommand)]
    pub command: SuiteCommand,
}

#[derive(Args)]
pub struct RunArgs {
    /// The suite file.
    #[arg(long, default_value = "suites/rdw-2027.toml")]
    suite: PathBuf,
    /// Rows to run: names and @groups (@heuristic, @field, @learned), comma separated; the
    /// baseline always runs. Default: every row.
    #[arg(long)]
    controllers: Option<String>,
    /// Only the cells the file lists under [quick].
    #[arg(long)]
    quick: bool,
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
    }
}

// ---------------------------------------------------------------------------------------
// The metrics of one run.

/// Steinicke et al. 2010 (IEEE TVCG 16(1), "Estimation of detection thresholds for
/// redirected walking techniques"): the detection thresholds, i.e. the gains users could not
/// reliably tell from 1 (75 % correct in 2AFC). Translation 0.86 to 1.26; a curvature radius of
/// at least 22 m (|g_C| <= 1/22 per metre); rotation 0.67 to 1.24. The simulation clamps g_T
/// to exactly [0.86, 1.26] and g_R to [0.67, 1.24] (so those shares are 0 by construction and
/// rotation gains are not counted), but g_C only to 1/7.5 m (Grechkin et al. 2016's practical
/// bound): the curvature share is the one the clamps leave to the controller.
pub const STEINICKE_TRANSLATION: (f32, f32) = (0.86, 1.26);
pub const STEINICKE_CURVATURE: f32 = 1.0 / 22.0;

/// Watches one journey and computes the field's metrics.
#[derive(Default)]
struct SuiteObserver {
    steps: u64,
    physical_m: f64,
    virtual_m: f64,
    resets: u64,
    virt_since_reset: f64,
    last_time_s: f64,
    time_at_reset: f64,
    between_v: Vec<f64>,
    between_t: Vec<f64>,
    first_reset_virtual_m: Option<f64>,
    injected_rad: f64,
    abs_dgc: f64,
    abs_dgt: f64,
    beyond: u64,
}

impl Observer for SuiteObserver {
    fn on_reset(&mut self, _e: &ResetEvent) {
        self.resets += 1;
        self.between_v.push(self.virt_since_reset);
        self.between_t.push(self.last_time_s - self.time_at_reset);
        self.virt_since_reset = 0.0;
        self.time_at_reset = self.last_time_s;
        self.first_reset_virtual_m.get_or_insert(self.virtual_m);
    }
    fn on_step(&mut self, e: &StepEvent) {
        self.steps += 1;
        self.physical_m += e.physical_m as f64;
        self.virtual_m += e.virtual_m as f64;
        self.virt_since_reset += e.virtual_m as f64;
        self.last_time_s = e.time_s;
        // The field's "gain cost": curvature turns |g_C| x metres plus rotation-gain turns.
        self.injected_rad +=
            (e.gains.curvature.abs() * e.physical_m) as f64 + e.rotation_injected as f64;
        self.abs_dgc += e.delta.curvature.abs() as f64;
        self.abs_dgt += e.delta.translation.abs() as f64;
        let (lo, hi) = STEINICKE_TRANSLATION;
        if e.gains.curvature.abs() > STEINICKE_CURVATURE
            || e.gains.translation < lo
            || e.gains.translation > hi
        {
            self.beyond += 1;
        }
    }
}

/// The figures of one run (every metric the suite reports).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    pub steps: u64,
    pub physical_m: f64,
    pub virtual_m: f64,
    pub resets: u64,
    pub resets_per_100m: f64,
    /// Virtual metres between consecutive resets (the first counted from the start).
    pub mean_virtual_m_between_resets: Option<f64>,
    pub sd_virtual_m_between_resets: Option<f64>,
    /// Seconds between resets at the stated walking speed (1 m/s), turns included.
    pub mean_s_between_resets: Option<f64>,
    /// Virtual metres before the first reset (None: no reset in the run).
    pub virtual_m_before_first_reset: Option<f64>,
    /// Degrees of injected rotation (|g_C| x physical metres + rotation-gain turns) per
    /// physical metre.
    pub injected_deg_per_m: f64,
    pub mean_abs_delta_curvature: f64,
    pub mean_abs_delta_translation: f64,
    /// Share of steps beyond Steinicke et al. 2010's detection thresholds.
    pub share_beyond_thresholds: f64,
}

/// The metrics in the order the reports show them: (field, label, lower is better).
pub const METRICS: [(&str, &str, bool); 10] = [
    ("resets_per_100m", "resets per 100 m", true),
    (
        "mean_virtual_m_between_resets",
        "virtual m between resets (mean)",
        false,
    ),
    (
        "sd_virtual_m_between_resets",
        "virtual m between resets (SD)",
        true,
    ),
    ("mean_s_between_resets", "s between resets (1 m/s)", false),
    (
        "virtual_m_before_first_reset",
        "virtual m before the first reset",
        false,
    ),
    ("injected_deg_per_m", "injected rotation (deg/m)", true),
    (
        "mean_abs_delta_curvature",
        "mean |delta g_C| per step",
        true,
    ),
    (
        "mean_abs_delta_translation",
        "mean |delta g_T| per step",
        true,
    ),
    (
        "share_beyond_thresholds",
        "share of steps beyond Steinicke 2010",
        true,
    ),
    ("physical_m", "physical m", false),
];

impl RunMetrics {
    fn of(o: &SuiteObserver) -> Self {
        let per_step = |x: f64| x / o.steps.max(1) as f64;
        RunMetrics {
            steps: o.steps,
            physical_m: o.physical_m,
            virtual_m: o.virtual_m,
            resets: o.resets,
            resets_per_100m: if o.physical_m > 0.0 {
                o.resets as f64 * 100.0 / o.physical_m
            } else {
                0.0
            },
            mean_virtual_m_between_resets: (!o.between_v.is_empty())
                .then(|| stats::mean(&o.between_v)),
            sd_virtual_m_between_resets: stats::sd(&o.between_v),
            mean_s_between_resets: (!o.between_t.is_empty()).then(|| stats::mean(&o.between_t)),
            virtual_m_before_first_reset: o.first_reset_virtual_m,
            injected_deg_per_m: if o.physical_m > 0.0 {
                o.injected_rad.to_degrees() / o.physical_m
            } else {
                0.0
            },
            mean_abs_delta_curvature: per_step(o.abs_dgc),
            mean_abs_delta_translation: per_step(o.abs_dgt),
            share_beyond_thresholds: per_step(o.beyond as f64),
        }
    }

    /// A metric by its field name.
    pub fn get(&self, name: &str) -> Option<f64> {
        match name {
            "steps" => Some(self.steps as f64),
            "physical_m" => Some(self.physical_m),
            "virtual_m" => Some(self.virtual_m),
            "resets" => Some(self.resets as f64),
            "resets_per_100m" => Some(self.resets_per_100m),
            "mean_virtual_m_between_resets" => self.mean_virtual_m_between_resets,
            "sd_virtual_m_between_resets" => self.sd_virtual_m_between_resets,
            "mean_s_between_resets" => self.mean_s_between_resets,
            "virtual_m_before_first_reset" => self.virtual_m_before_first_reset,
            "injected_deg_per_m" => Some(self.injected_deg_per_m),
            "mean_abs_delta_curvature" => Some(self.mean_abs_delta_curvature),
            "mean_abs_delta_translation" => Some(self.mean_abs_delta_translation),
            "share_beyond_thresholds" => Some(self.share_beyond_thresholds),
            _ => None,
        }
    }
}

/// One completed run: a journal line and an entry of results.json.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub controller: String,
    pub cell: String,
    pub replicate: String,
    pub seed: u64,
    pub metrics: RunMetrics,
}

impl RunRecord {
    fn key(&self) -> (String, String, String) {
        (
            self.controller.clone(),
            self.cell.clone(),
            self.replicate.clone(),
        )
    }
}

/// Walks one run of the suite.
pub fn walk(
    reg: &Registry,
    suite: &Suite,
    row: usize,
    cell: usize,
    rep: usize,
) -> Result<RunRecord, Error> {
    let s = suite.scenario(row, cell, rep);
    let mut journey = reg.journey(&s)?;
    let mut obs = SuiteObserver::default();
    journey.run_to_stop(&mut obs)?;
    let m = RunMetrics::of(&obs);
    debug_assert_eq!(m.resets, journey.summary().resets);
    Ok(RunRecord {
        controller: suite.rows[row].0.name.clone(),
        cell: suite.cells[cell].id.clone(),
        replicate: suite.cells[cell].replicates[rep].id.clone(),
        seed: s.seed,
        metrics: m,
    })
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

/// The output files of a run, in the folder.
pub const OUTPUTS: [&str; 2] = ["results.json", "LEADERBOARD.md"];

/// The runs one invocation selects: rows, cells, and every (row, cell, replicate) in the
/// suite's order. `rdw suite run` and the Python package (in process or as Ray tasks) share it.
#[derive(Clone, Debug)]
pub struct Plan {
    pub rows: Vec<usize>,
    pub cells: Vec<usize>,
    pub quick: bool,
    pub jobs: Vec<(usize, usize, usize)>,
}

impl Plan {
    /// Selects rows (`--controllers`) and cells (`--quick`); every row must build here (an
    /// rl: file that is missing fails now, not after an hour).
    pub fn new(
        reg: &Registry,
        suite: &Suite,
        controllers: Option<&str>,
        quick: bool,
    ) -> Result<Plan, Error> {
        let rows = suite.select_rows(controllers)?;
        let cells = suite.select_cells(quick);
        for &r in &rows {
            reg.controller(&suite.rows[r].1).map_err(|e| {
                Error::invalid(
                    format!("controllers.{}", suite.rows[r].0.name),
                    e.to_string(),
                )
            })?;
        }
        let mut jobs = Vec::new();
        for &r in &rows {
            for &c in &cells {
                for k in suite.replicates(c, quick) {
                    jobs.push((r, c, k));
                }
            }
        }
        Ok(Plan {
            rows,
            cells,
            quick,
            jobs,
        })
    }

    /// The journal key of a job.
    pub fn key(suite: &Suite, (r, c, k): (usize, usize, usize)) -> (String, String, String) {
        (
            suite.rows[r].0.name.clone(),
            suite.cells[c].id.clone(),
            suite.cells[c].replicates[k].id.clone(),
        )
    }

    /// Walks one job; an error names the run.
    pub fn walk(
        reg: &Registry,
        suite: &Suite,
        (r, c, k): (usize, usize, usize),
    ) -> Result<RunRecord, Error> {
        walk(reg, suite, r, c, k).map_err(|e| {
            Error::invalid(
                format!(
                    "run {} {} {}",
                    suite.rows[r].0.name, suite.cells[c].id, suite.cells[c].replicates[k].id
                ),
                e.to_string(),
            )
        })
    }

    /// results.json from completed runs in any order: only this plan's runs, in the suite's
    /// order, then the statistics.
    pub fn results(
        &self,
        suite: &Suite,
        done: Vec<RunRecord>,
        binary_sha256: String,
        command: String,
        secs: f64,
    ) -> Results {
        let want: HashMap<(String, String, String), usize> = self
            .jobs
            .iter()
            .enumerate()
            .map(|(i, &j)| (Plan::key(suite, j), i))
            .collect();
        let mut runs: Vec<(usize, RunRecord)> = done
            .into_iter()
            .filter_map(|r| want.get(&r.key()).map(|&i| (i, r)))
            .collect();
        runs.sort_by_key(|(i, _)| *i);
        let runs = runs.into_iter().map(|(_, r)| r).collect();
        Results::build(
            suite,
            &self.rows,
            &self.cells,
            runs,
            binary_sha256,
            command,
            secs,
        )
    }
}

fn run_suite(reg: &Registry, a: &RunArgs) -> Result<(), Error> {
    let suite = Suite::load(&a.suite, reg)?;
    let plan = Plan::new(reg, &suite, a.controllers.as_deref(), a.quick)?;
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
        "rdw suite run --suite {}{}{} --out {}",
        a.suite.display(),
        a.controllers
            .as_ref()
            .map_or(String::new(), |c| format!(" --controllers {c}")),
        if a.quick { " --quick" } else { "" },
        out.display()
    );
    let results = plan.results(&suite, done, header.binary_sha256.clone(), command, secs);
    let (md, charts) = crate::suite_report::render(&suite, &results)?;
    let mut set = rdw_io::OutputSet::new();
    for (name, svg) in charts {
        set.stage(out.join(name), svg);
    }
    set.stage(out.join("LEADERBOARD.md"), md.as_bytes());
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
// results.json

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Provenance {
    pub suite_version: String,
    pub suite_file: String,
    pub suite_sha256: String,
    pub rdw_version: String,
    pub binary_sha256: String,
    pub command: String,
    /// Wall time of the runs this invocation walked (journal entries from before excluded).
    pub wall_seconds: f64,
    pub walking_speed_mps: f64,
    pub baseline: String,
    pub bootstrap_resamples: usize,
    pub alpha: f64,
}

/// One metric of one row in one cell: mean and 95 % bootstrap interval over replicates.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MeanCi {
    pub n: usize,
    pub mean: f64,
    pub lo: f64,
    pub hi: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CellStat {
    pub controller: String,
    pub cell: String,
    pub metrics: BTreeMap<String, MeanCi>,
    /// Paired Wilcoxon against the baseline on resets per 100 m (None for the baseline).
    pub wilcoxon: Option<stats::Wilcoxon>,
    /// Holm-adjusted p over the rows in this cell.
    pub p_holm: Option<f64>,
    /// -1 fewer resets than the baseline (significant after Holm), +1 more, 0 neither.
    pub vs_baseline: i8,
    /// Rank in the cell by mean resets per 100 m (1 = fewest; ties averaged).
    pub rank: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Overall {
    pub controller: String,
    pub group: String,
    pub mean_rank: f64,
    pub rank_lo: f64,
    pub rank_hi: f64,
    /// Mean over cells of the cell means of resets per 100 m.
    pub resets_per_100m: f64,
    pub better_cells: usize,
    pub worse_cells: usize,
    pub cells: usize,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CellInfo {
    pub id: String,
    pub room: String,
    pub family: String,
    pub path: String,
    pub buffer: f32,
    pub replicates: usize,
    pub distance_km: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Results {
    pub provenance: Provenance,
    pub controllers: Vec<(String, String, String)>,
    pub cells: Vec<CellInfo>,
    pub overall: Vec<Overall>,
    /// Overall tables per room family.
    pub families: BTreeMap<String, Vec<Overall>>,
    pub cell_stats: Vec<CellStat>,
    pub runs: Vec<RunRecord>,
}

impl Results {
    pub fn build(
        suite: &Suite,
        rows: &[usize],
        cells: &[usize],
        runs: Vec<RunRecord>,
        binary_sha256: String,
        command: String,
        secs: f64,
    ) -> Results {
        let st = &suite.file.stats;
        let baseline = suite.file.baseline.clone();
        let names: Vec<String> = rows.iter().map(|&r| suite.rows[r].0.name.clone()).collect();
        let mut by: HashMap<(&str, &str), Vec<&RunRecord>> = HashMap::new();
        for r in &runs {
            by.entry((r.controller.as_str(), r.cell.as_str()))
                .or_default()
                .push(r);
        }
        let mut cell_stats = Vec::new();
        for &c in cells {
            let cell = &suite.cells[c];
            let value = |name: &str, m: &str| -> Vec<Option<f64>> {
                by.get(&(name, cell.id.as_str()))
                    .map(|v| v.iter().map(|r| r.metrics.get(m)).collect())
                    .unwrap_or_default()
            };
            let base = value(&baseline, "resets_per_100m");
            let mut here: Vec<CellStat> = names
                .iter()
                .map(|name| {
                    let mut metrics = BTreeMap::new();
                    for (m, _, _) in METRICS {
                        let x: Vec<f64> = value(name, m).into_iter().flatten().collect();
                        let (lo, hi) = stats::bootstrap_mean_ci(
                            &x,
                            st.bootstrap,
                            stats::seed_for(st.seed, &format!("{name}|{}|{m}", cell.id)),
                        );
                        metrics.insert(
                            m.to_string(),
                            MeanCi {
                                n: x.len(),
                                mean: stats::mean(&x),
                                lo,
                                hi,
                            },
                        );
                    }
                    // Paired by replicate (both lists are in replicate order).
                    let mine = value(name, "resets_per_100m");
                    let wilcoxon = (name != &baseline
                        && mine.len() == base.len()
                        && !base.is_empty())
                    .then(|| {
                        let d: Vec<f64> = mine
                            .iter()
                            .zip(&base)
                            .map(|(a, b)| a.unwrap_or(0.0) - b.unwrap_or(0.0))
                            .collect();
                        stats::wilcoxon(&d)
                    });
                    CellStat {
                        controller: name.clone(),
                        cell: cell.id.clone(),
                        metrics,
                        wilcoxon,
                        p_holm: None,
                        vs_baseline: 0,
                        rank: f64::NAN,
                    }
                })
                .collect();
            let tested: Vec<usize> = (0..here.len())
                .filter(|&i| here[i].wilcoxon.is_some())
                .collect();
            let adj = stats::holm(
                &tested
                    .iter()
                    .map(|&i| here[i].wilcoxon.unwrap().p)
                    .collect::<Vec<_>>(),
            );
            for (&i, p) in tested.iter().zip(adj) {
                here[i].p_holm = Some(p);
                if p < st.alpha {
                    let d = here[i].metrics["resets_per_100m"].mean
                        - stats::mean(&base.iter().flatten().copied().collect::<Vec<_>>());
                    here[i].vs_baseline = if d < 0.0 { -1 } else { 1 };
                }
            }
            let means: Vec<f64> = here
                .iter()
                .map(|s| s.metrics["resets_per_100m"].mean)
                .collect();
            for (s, r) in here.iter_mut().zip(stats::ranks(&means)) {
                s.rank = r;
            }
            cell_stats.extend(here);
        }
        let overall_of = |cell_ids: &[&str], key: &str| -> Vec<Overall> {
            let per_cell: Vec<Vec<f64>> = cell_ids
                .iter()
                .map(|id| {
                    names
                        .iter()
                        .map(|n| {
                            cell_stats
                                .iter()
                                .find(|s| s.cell == *id && &s.controller == n)
                                .map_or(f64::NAN, |s| s.rank)
                        })
                        .collect()
                })
                .collect();
            let ci = stats::mean_rank_ci(&per_cell, st.bootstrap, stats::seed_for(st.seed, key));
            let mut v: Vec<Overall> = names
                .iter()
                .zip(ci)
                .map(|(n, (m, lo, hi))| {
                    let mine: Vec<&CellStat> = cell_stats
                        .iter()
                        .filter(|s| &s.controller == n && cell_ids.contains(&s.cell.as_str()))
                        .collect();
                    Overall {
                        controller: n.clone(),
                        group: suite
                            .rows
                            .iter()
                            .find(|(r, _)| &r.name == n)
                            .map(|(r, _)| r.group.clone())
                            .unwrap_or_default(),
                        mean_rank: m,
                        rank_lo: lo,
                        rank_hi: hi,
                        resets_per_100m: stats::mean(
                            &mine
                                .iter()
                                .map(|s| s.metrics["resets_per_100m"].mean)
                                .collect::<Vec<_>>(),
                        ),
                        better_cells: mine.iter().filter(|s| s.vs_baseline < 0).count(),
                        worse_cells: mine.iter().filter(|s| s.vs_baseline > 0).count(),
                        cells: mine.len(),
                    }
                })
                .collect();
            v.sort_by(|a, b| a.mean_rank.total_cmp(&b.mean_rank));
            v
        };
        let all_ids: Vec<&str> = cells.iter().map(|&c| suite.cells[c].id.as_str()).collect();
        let overall = overall_of(&all_ids, "overall");
        let mut families = BTreeMap::new();
        let mut fams: Vec<&str> = cells
            .iter()
            .map(|&c| suite.cells[c].family.as_str())
            .collect();
        fams.dedup();
        let fams: Vec<&str> = fams.into_iter().fold(Vec::new(), |mut v, f| {
            if !v.contains(&f) {
                v.push(f);
            }
            v
        });
        for f in fams {
            let ids: Vec<&str> = cells
                .iter()
                .filter(|&&c| suite.cells[c].family == f)
                .map(|&c| suite.cells[c].id.as_str())
                .collect();
            families.insert(f.to_string(), overall_of(&ids, &format!("family|{f}")));
        }
        Results {
            provenance: Provenance {
                suite_version: suite.file.version.clone(),
                suite_file: suite.path.display().to_string(),
                suite_sha256: suite.sha256.clone(),
                rdw_version: env!("CARGO_PKG_VERSION").into(),
                binary_sha256,
                command,
                wall_seconds: secs,
                walking_speed_mps: suite.file.walking_speed_mps,
                baseline,
                bootstrap_resamples: st.bootstrap,
                alpha: st.alpha,
            },
            controllers: rows
                .iter()
                .map(|&r| {
                    (
                        suite.rows[r].0.name.clone(),
                        suite.rows[r].0.group.clone(),
                        suite.rows[r].1.label(),
                    )
                })
                .collect(),
            cells: cells
                .iter()
                .map(|&c| {
                    let cell = &suite.cells[c];
                    CellInfo {
                        id: cell.id.clone(),
                        room: cell.room.clone(),
                        family: cell.family.clone(),
                        path: cell.path.clone(),
                        buffer: cell.buffer,
                        replicates: runs
                            .iter()
                            .filter(|r| r.cell == cell.id && r.controller == suite.file.baseline)
                            .count(),
                        distance_km: cell.scenario.distance_km.unwrap_or_default(),
                    }
                })
                .collect(),
            overall,
            families,
            cell_stats,
            runs,
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observer_by_hand() {
        let mut o = SuiteObserver {
            virtual_m: 3.0,
            virt_since_reset: 3.0,
            last_time_s: 2.5,
            ..SuiteObserver::default()
        };
        o.on_reset(&ResetEvent {
            step: 25,
            pos: rdw_core::Vec2::ZERO,
            angle_deg: 90.0,
            fallback: false,
        });
        o.virt_since_reset = 5.0;
        o.virtual_m = 8.0;
        o.last_time_s = 7.5;
        o.on_reset(&ResetEvent {
            step: 75,
            pos: rdw_core::Vec2::ZERO,
            angle_deg: 90.0,
            fallback: false,
        });
        o.physical_m = 10.0;
        o.steps = 100;
        let m = RunMetrics::of(&o);
        assert_eq!(m.resets, 2);
        assert!((m.resets_per_100m - 20.0).abs() < 1e-12);
        assert_eq!(m.mean_virtual_m_between_resets, Some(4.0));
        assert!((m.sd_virtual_m_between_resets.unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(m.mean_s_between_resets, Some(3.75));
        assert_eq!(m.virtual_m_before_first_reset, Some(3.0));
    }
}
