//! `rdw suite compare A B`: which differences between two results are significant (paired
//! by replicate, Wilcoxon signed-rank, Holm over every controller x cell pair).

use super::files::{checked_results, short};
use clap::Args;
use rdw_core::{Error, Registry};
use rdw_suite::{METRICS_V4_CROWD, Results, stats};
use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;

/// The flags of `rdw suite compare`.
#[derive(Args)]
pub struct CompareArgs {
    /// The results before.
    a: PathBuf,
    /// The results after.
    b: PathBuf,
    /// The metric compared (a field of a run's metrics; lower is better for resets; default:
    /// the one B's suite ranks by, resets per 100 m virtual from rdw-2027.3).
    #[arg(long)]
    metric: Option<String>,
    /// The suite file A was run on (default: the path A names).
    #[arg(long)]
    suite_a: Option<PathBuf>,
    /// The suite file B was run on (default: the path B names).
    #[arg(long)]
    suite_b: Option<PathBuf>,
}

/// `rdw suite compare`: the significant differences between two results.json, paired by
/// replicate. Both must be whole and true to their runs (`files::checked_results`).
pub fn compare(reg: &Registry, c: &CompareArgs) -> Result<(), Error> {
    let (a, _, _) = checked_results(reg, &c.a, c.suite_a.as_deref())?;
    let (b, suite_b, _) = checked_results(reg, &c.b, c.suite_b.as_deref())?;
    // B's rules: its ranking metric and its exact limit of the test (50 pairs from rdw-2027.3).
    let rules = suite_b.rules;
    let metric = c
        .metric
        .clone()
        .unwrap_or_else(|| rules.rank_metric().to_string());
    // Every metric a run can hold: rdw-2027.3's, and rdw-2027.4's crowd cells' own.
    if !METRICS_V4_CROWD.iter().any(|(m, _, _)| *m == metric) {
        return Err(Error::invalid(
            "metric",
            format!(
                "'{}' (allowed: {})",
                metric,
                METRICS_V4_CROWD
                    .iter()
                    .map(|m| m.0)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    let pa = &a.provenance;
    let pb = &b.provenance;
    for (tag, path, p) in [("A", &c.a, pa), ("B", &c.b, pb)] {
        rdw_io::outln!(
            "{tag}: {} (suite {} {}, binary {})",
            path.display(),
            p.suite_version,
            short(&p.suite_sha256, 12),
            short(&p.binary_sha256, 12)
        )?;
    }
    if pa.suite_sha256 != pb.suite_sha256 {
        rdw_io::outln!(
            "note: the suite files differ; only cells and replicates present in both are compared"
        )?;
    }
    let index = |r: &Results| -> HashMap<(String, String, String), f64> {
        r.runs
            .iter()
            .filter_map(|x| x.metrics.get(&metric).map(|v| (x.key(), v)))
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
    if keys.is_empty() {
        return Err(Error::invalid(
            "b",
            format!(
                "{} and {} share no run (controller, cell, replicate): nothing to compare",
                c.a.display(),
                c.b.display()
            ),
        ));
    }
    let tests: Vec<stats::Wilcoxon> = keys
        .iter()
        .map(|k| {
            let d: Vec<f64> = groups[k].iter().map(|(x, y)| y - x).collect();
            stats::wilcoxon_with(&d, rules.wilcoxon_exact_max())
        })
        .collect();
    let adj = stats::holm(&tests.iter().map(|t| t.p).collect::<Vec<_>>());
    let alpha = pb.alpha;
    let mut sig = 0;
    rdw_io::outln!(
        "\n{} (B - A), paired by replicate, Wilcoxon signed-rank, Holm over all {} controller x cell pairs, alpha {alpha}:",
        metric,
        keys.len()
    )?;
    rdw_io::outln!("| controller | cell | n | mean A | mean B | B - A | p (Holm) |")?;
    rdw_io::outln!("|---|---|---|---|---|---|---|")?;
    for ((k, t), p) in keys.iter().zip(&tests).zip(&adj) {
        let v = &groups[k];
        let ma = v.iter().map(|x| x.0).sum::<f64>() / v.len() as f64;
        let mb = v.iter().map(|x| x.1).sum::<f64>() / v.len() as f64;
        if *p < alpha {
            sig += 1;
            rdw_io::outln!(
                "| {} | {} | {} | {ma:.3} | {mb:.3} | {:+.3} | {p:.2e} |",
                k.0,
                k.1,
                t.n.max(v.len()),
                mb - ma
            )?;
        }
    }
    let identical = keys
        .iter()
        .filter(|k| groups[*k].iter().all(|(x, y)| x == y))
        .count();
    rdw_io::outln!(
        "\n{sig} of {} differences significant; {identical} pairs identical in every replicate.",
        keys.len()
    )?;
    Ok(())
}
