//! results.json under each suite's rules, from synthetic runs (no walking, so the statistics
//! alone are tested): a legacy suite's numbers are bit for bit the ones the code gave before
//! rdw-2027.3 (a snapshot), and rdw-2027.3 ranks and tests by virtual resets, stays exact up
//! to 50 pairs and gives a rank interval only over five rooms or more.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rdw_core::Registry;
use rdw_suite::{CellStat, Overall, Plan, Results, RunMetrics, RunRecord, Suite, stats};
use std::path::PathBuf;

/// Six square rooms (family "square"), two shaped rooms ("shape"); a 15-seed path in every
/// room at two buffers and a 30-seed path in one cell (above legacy's exact limit of 25).
fn suite_text(rules: Option<&str>) -> String {
    let mut t = String::new();
    if let Some(r) = rules {
        t.push_str(&format!("rules = \"{r}\"\n"));
    }
    t.push_str(
        r#"version = "test-rules"
baseline = "s2c"
walking_speed_mps = 1.0

[stats]
bootstrap = 200
seed = 3
alpha = 0.05

[[controllers]]
name = "s2c"
group = "heuristic"
translation = "none"
reset = "2to1"
curvature = "s2c"

[[controllers]]
name = "none"
group = "heuristic"
translation = "none"
reset = "2to1"
curvature = "none"

[[controllers]]
name = "heuristic"
group = "heuristic"
preset = "heuristic"

[[controllers]]
name = "arc"
group = "field"
redirector = "arc"
"#,
    );
    for w in [8, 9, 10, 11, 12, 13] {
        t.push_str(&format!(
            "\n[[rooms]]\nname = \"sq{w}\"\nfamily = \"square\"\nshape = \"rect\"\nwidth = {w}.0\ndepth = {w}.0\n"
        ));
    }
    t.push_str(
        r#"
[[rooms]]
name = "L"
family = "shape"
shape = "L"
size = 15.0

[[rooms]]
name = "L12"
family = "shape"
shape = "L"
size = 12.0

[[paths]]
name = "random"
model = "random"
seeds = 15
distance_km = 0.1

[[paths]]
name = "office"
model = "office"
seeds = 30
distance_km = 0.1

[[cells]]
rooms = ["sq8", "sq9", "sq10", "sq11", "sq12", "sq13", "L", "L12"]
paths = ["random"]
buffers = [0.2, 0.5]

[[cells]]
rooms = ["sq10"]
paths = ["office"]
buffers = [0.2]

[quick]
cells = ["sq10/random/b0.2"]
"#,
    );
    // rdw-2027.3 asks 20 legs of a replicate: 0.3 km of the random path (the runs here are
    // drawn, not walked, so only the text changes; the legacy snapshot keeps 0.1 km).
    if rules.is_some() {
        t = t.replace("distance_km = 0.1", "distance_km = 0.3");
    }
    t
}

fn load(name: &str, rules: Option<&str>) -> Suite {
    let dir = std::env::temp_dir().join(format!("rdw-suite-rules-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("suite.toml");
    std::fs::write(&p, suite_text(rules)).unwrap();
    Suite::load(&p, &Registry::builtin()).unwrap()
}

/// A run's metrics drawn from a PCG seeded by the run: rows differ by a shift, cells by their
/// index; values rounded to 0.1 so differences tie and some are zero.
fn metrics(row: usize, cell: usize, rep: usize) -> RunMetrics {
    let key = format!("{row}|{cell}|{rep}");
    let mut rng = Pcg64Mcg::seed_from_u64(stats::seed_for(11, &key));
    let mut u = || rng.random_range(0.0..1.0f64);
    let r1 = |x: f64| (x * 10.0).round() / 10.0;
    let physical = 5.0 + cell as f64 * 0.3 + [0.0, 0.6, -0.4, 0.2][row] + r1(2.0 * u());
    // The virtual rate reorders the rows: arc (row 3) gains virtual distance, more in some
    // cells than in others. (No draw added: the legacy runs' physical figures stay.)
    let gain = [1.0, 1.0, 0.95, 0.75 + 0.1 * (cell % 4) as f64][row];
    let virt = physical * gain + r1(u());
    let storms = (u() * 3.0) as u64;
    let resets = (physical * 1.5).round() as u64;
    RunMetrics {
        steps: 1500 + rep as u64,
        physical_m: 150.0,
        virtual_m: 150.0 * physical / virt,
        resets,
        resets_per_100m: physical,
        mean_virtual_m_between_resets: (resets > 0).then(|| r1(20.0 * u())),
        sd_virtual_m_between_resets: (resets > 1).then(|| r1(5.0 * u())),
        mean_s_between_resets: (resets > 0).then(|| 15.0 + u()),
        virtual_m_before_first_reset: (!rep.is_multiple_of(7)).then(|| 3.0 * u()),
        injected_deg_per_m: u(),
        mean_abs_delta_curvature: u() * 1e-3,
        mean_abs_delta_translation: u() * 1e-3,
        share_beyond_thresholds: u() * 0.1,
        resets_per_100m_virtual: Some(virt),
        reset_storms: Some(storms),
        crowd: None,
    }
}

/// The plan of every row and cell with synthetic runs, and its results.
fn results(suite: &Suite) -> (Plan, Results) {
    let reg = Registry::builtin();
    let plan = Plan::new(&reg, suite, None, false, None).unwrap();
    let runs: Vec<RunRecord> = plan
        .jobs
        .iter()
        .map(|&(r, c, k)| {
            let (controller, cell, replicate) = Plan::key(suite, (r, c, k));
            RunRecord {
                controller,
                cell,
                replicate,
                seed: suite.cells[c].replicates[k].seed,
                metrics: metrics(r, c, k).under(suite.rules),
            }
        })
        .collect();
    let r = plan.results(suite, runs, "bin".into(), "cmd".into(), 1.0);
    (plan, r)
}

/// The statistics of a result as JSON text (the parts `Plan::check_results` compares; the
/// provenance holds the temporary path).
fn statistics(r: &Results) -> String {
    serde_json::to_string(&serde_json::json!({
        "controllers": r.controllers, "cells": r.cells, "overall": r.overall,
        "families": r.families, "cell_stats": r.cell_stats,
    }))
    .unwrap()
}

fn snapshot_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/legacy_results.json")
}

/// The snapshot was written by the code before rdw-2027.3's statistics (commit "legacy
/// snapshot"); `RDW_WRITE_SNAPSHOT=1` rewrites it, which only a deliberate change of the
/// frozen suites' numbers may do.
#[test]
fn a_legacy_suite_gives_the_statistics_it_always_gave() {
    let suite = load("legacy", None);
    assert_eq!(suite.rules, rdw_suite::Rules::Legacy);
    let (plan, r) = results(&suite);
    let text = statistics(&r);
    if std::env::var_os("RDW_WRITE_SNAPSHOT").is_some() {
        std::fs::write(snapshot_path(), &text).unwrap();
    }
    let want = std::fs::read_to_string(snapshot_path()).unwrap();
    if text != want {
        let at = text
            .bytes()
            .zip(want.bytes())
            .position(|(a, b)| a != b)
            .unwrap_or(text.len().min(want.len()));
        let lo = at.saturating_sub(200);
        panic!(
            "legacy statistics changed at byte {at}:\n now: {}\nthen: {}",
            &text[lo..(at + 200).min(text.len())],
            &want[lo..(at + 200).min(want.len())]
        );
    }
    // The legacy 30-pair cell uses the normal approximation.
    let office = r
        .cell_stats
        .iter()
        .find(|s| s.cell.contains("office"))
        .unwrap();
    let w = r
        .cell_stats
        .iter()
        .filter(|s| s.cell == office.cell)
        .find_map(|s| s.wilcoxon)
        .unwrap();
    assert!(w.n > 25 && !w.exact);
    // No field of rdw-2027.3's is written, and a file without them reads.
    let full = serde_json::to_string(&r).unwrap();
    assert!(!full.contains("rank_metric") && !full.contains("resets_per_100m_virtual"));
    let old: serde_json::Value = serde_json::from_str(&want).unwrap();
    let overall: Vec<Overall> = serde_json::from_value(old["overall"].clone()).unwrap();
    assert!(overall.iter().all(|o| o.resets_per_100m_virtual.is_none()));
    // It reads back and verifies.
    let back: Results = serde_json::from_str(&full).unwrap();
    plan.check_results(&suite, &back).unwrap();
}

#[test]
fn rdw_2027_3_ranks_and_tests_by_virtual_resets() {
    let suite = load("v3", Some("rdw-2027.3"));
    let (_, r) = results(&suite);
    assert_eq!(
        r.provenance.rank_metric.as_deref(),
        Some("resets_per_100m_virtual")
    );
    let virt = |s: &CellStat| s.metrics["resets_per_100m_virtual"].mean;
    let phys = |s: &CellStat| s.metrics["resets_per_100m"].mean;
    let mut reordered = 0;
    for cell in &r.cells {
        let here: Vec<&CellStat> = r.cell_stats.iter().filter(|s| s.cell == cell.id).collect();
        assert!(here.iter().all(|s| s.metrics.contains_key("reset_storms")));
        let by_virtual = stats::ranks(&here.iter().map(|s| virt(s)).collect::<Vec<_>>());
        let by_physical = stats::ranks(&here.iter().map(|s| phys(s)).collect::<Vec<_>>());
        assert_eq!(here.iter().map(|s| s.rank).collect::<Vec<_>>(), by_virtual);
        reordered += usize::from(by_virtual != by_physical);
        // The paired test on the virtual rate, by replicate, exact up to 50 pairs.
        let of = |name: &str| -> Vec<f64> {
            r.runs
                .iter()
                .filter(|x| x.controller == name && x.cell == cell.id)
                .map(|x| x.metrics.resets_per_100m_virtual.unwrap())
                .collect()
        };
        let base = of("s2c");
        for s in here.iter().filter(|s| s.controller != "s2c") {
            let d: Vec<f64> = of(&s.controller)
                .iter()
                .zip(&base)
                .map(|(a, b)| a - b)
                .collect();
            assert_eq!(s.wilcoxon, Some(stats::wilcoxon_with(&d, 50)));
            assert!(s.wilcoxon.unwrap().exact, "{} pairs", d.len());
            if s.vs_baseline != 0 {
                let sign = virt(s) - stats::mean(&base);
                assert_eq!(s.vs_baseline, if sign < 0.0 { -1 } else { 1 });
            }
        }
    }
    // arc's virtual gain reorders it in some cells: the ranks are not the physical ones.
    assert!(reordered > 0);
    // The 30-pair cell is exact now (legacy: the approximation).
    assert!(
        r.cell_stats
            .iter()
            .filter(|s| s.cell.contains("office"))
            .filter_map(|s| s.wilcoxon)
            .all(|w| w.n > 25 && w.exact)
    );
    // Overall gives both distances' means over cells.
    for o in &r.overall {
        let mine: Vec<&CellStat> = r
            .cell_stats
            .iter()
            .filter(|s| s.controller == o.controller)
            .collect();
        let m = |f: &dyn Fn(&CellStat) -> f64| {
            stats::mean(&mine.iter().map(|s| f(s)).collect::<Vec<_>>())
        };
        assert_eq!(o.resets_per_100m_virtual, Some(m(&virt)));
        assert_eq!(o.resets_per_100m, m(&phys));
        assert_eq!(o.cells, 17);
    }
}

#[test]
fn rdw_2027_3_rank_intervals_resample_rooms_and_need_five() {
    let suite = load("v3-rooms", Some("rdw-2027.3"));
    let (plan, r) = results(&suite);
    // 8 rooms overall, 6 squares: intervals; 2 shaped rooms: ranks only.
    let finite = |v: &[Overall]| {
        v.iter()
            .all(|o| o.rank_lo.is_finite() && o.rank_hi.is_finite() && o.rank_lo <= o.rank_hi)
    };
    assert!(finite(&r.overall) && finite(&r.families["square"]));
    let shape = &r.families["shape"];
    assert!(
        shape
            .iter()
            .all(|o| o.rank_lo.is_nan() && o.rank_hi.is_nan())
    );
    assert!(
        shape
            .iter()
            .all(|o| o.mean_rank.is_finite() && o.cells == 4)
    );
    // The overall interval is the cluster bootstrap over the cells' rooms.
    let names: Vec<&str> = r.controllers.iter().map(|c| c.0.as_str()).collect();
    let per_cell: Vec<Vec<f64>> = r
        .cells
        .iter()
        .map(|c| {
            names
                .iter()
                .map(|n| {
                    r.cell_stats
                        .iter()
                        .find(|s| s.cell == c.id && s.controller == *n)
                        .unwrap()
                        .rank
                })
                .collect()
        })
        .collect();
    let rooms: Vec<&str> = r.cells.iter().map(|c| c.room.as_str()).collect();
    let seed = stats::seed_for(suite.file.stats.seed, "overall");
    let want = stats::mean_rank_cluster_ci(&per_cell, &rooms, 5, 200, seed);
    for (n, (m, lo, hi)) in names.iter().zip(&want) {
        let o = r.overall.iter().find(|o| o.controller == *n).unwrap();
        assert_eq!((o.mean_rank, o.rank_lo, o.rank_hi), (*m, *lo, *hi), "{n}");
    }
    // Cells as clusters would give another interval (the legacy one).
    let by_cell = stats::mean_rank_ci(&per_cell, 200, seed);
    assert_ne!(by_cell, want);
    // NaN intervals are written as null, read back, and verify; a changed bound does not.
    let text = serde_json::to_string(&r).unwrap();
    assert!(text.contains(r#""rank_lo":null"#));
    let back: Results = serde_json::from_str(&text).unwrap();
    assert!(back.families["shape"][0].rank_lo.is_nan());
    plan.check_results(&suite, &back).unwrap();
    let mut edited = back.clone();
    edited.families.get_mut("square").unwrap()[0].rank_hi += 0.01;
    let e = plan.check_results(&suite, &edited).unwrap_err().to_string();
    assert!(e.contains("families.square[0].rank_hi"), "{e}");
    let mut edited = back;
    edited.overall[0].resets_per_100m_virtual = Some(1.0);
    assert!(plan.check_results(&suite, &edited).is_err());
}
