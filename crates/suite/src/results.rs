//! results.json: the statistics of a set of runs (per cell and row: every metric's mean with
//! its bootstrap interval, the paired test against the baseline, ranks; overall and per room
//! family: mean rank with its interval) and the runs themselves, with their provenance.
//!
//! What is ranked and how is the suite's rules' (`crate::Rules`): rdw-2027.1/2 rank and test
//! by resets per physical 100 m, exact Wilcoxon up to 25 pairs, the rank interval a bootstrap
//! over cells; rdw-2027.3 by resets per virtual 100 m, exact up to 50 pairs, the interval a
//! cluster bootstrap over rooms (none over fewer than five rooms). A frozen suite's numbers
//! are the ones it was published with, bit for bit.

use crate::run::RunRecord;
use crate::{Suite, stats};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};

/// Reads a number that may be `null`: JSON has no NaN, so serde_json writes NaN (the mean of
/// no values, e.g. "virtual m before the first reset" in a cell without resets) as `null`, and
/// a results.json must read back what it wrote.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// `nan_if_null` for a field that may be absent (None, with `default`): present as `null`
/// is NaN, so a NaN written reads back as the same value.
fn some_nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    nan_if_null(d).map(Some)
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Provenance {
    pub suite_version: String,
    pub suite_file: String,
    pub suite_sha256: String,
    pub rdw_version: String,
    pub binary_sha256: String,
    pub command: String,
    /// Wall time of walking the journal's runs, summed over every invocation that walked some
    /// (a resumed run's earlier invocations included).
    pub wall_seconds: f64,
    pub walking_speed_mps: f64,
    pub baseline: String,
    pub bootstrap_resamples: usize,
    pub alpha: f64,
    /// SHA-256 of what each row's numbers depend on besides the suite file and the binary:
    /// its model files (`rl:FILE`), or a user controller's source (row name -> hash; rows
    /// without such inputs are absent). A journal or result whose hashes differ is refused.
    #[serde(default)]
    pub inputs: BTreeMap<String, String>,
    /// The run metric ranks, paired tests and `vs_baseline` are computed on
    /// (`Rules::rank_metric`); absent: `resets_per_100m` (rdw-2027.1/2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank_metric: Option<String>,
}

/// One metric of one row in one cell: mean and 95 % bootstrap interval over replicates.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MeanCi {
    pub n: usize,
    #[serde(deserialize_with = "nan_if_null")]
    pub mean: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub lo: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub hi: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CellStat {
    pub controller: String,
    pub cell: String,
    pub metrics: BTreeMap<String, MeanCi>,
    /// Paired Wilcoxon against the baseline on the rank metric (`Provenance::rank_metric`),
    /// by replicate (None for the baseline).
    pub wilcoxon: Option<stats::Wilcoxon>,
    /// Holm-adjusted p over the rows in this cell.
    pub p_holm: Option<f64>,
    /// -1 fewer resets than the baseline (significant after Holm), +1 more, 0 neither; by the
    /// rank metric.
    pub vs_baseline: i8,
    /// Rank in the cell by the mean of the rank metric (1 = fewest resets; ties averaged).
    #[serde(deserialize_with = "nan_if_null")]
    pub rank: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Overall {
    pub controller: String,
    pub group: String,
    #[serde(deserialize_with = "nan_if_null")]
    pub mean_rank: f64,
    /// The mean rank's 95 % percentile interval: a bootstrap over cells (rdw-2027.1/2) or a
    /// cluster bootstrap over rooms (rdw-2027.3), NaN (`null`) over fewer than five rooms.
    #[serde(deserialize_with = "nan_if_null")]
    pub rank_lo: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub rank_hi: f64,
    /// Mean over cells of the cell means of resets per 100 m of physical walking.
    #[serde(deserialize_with = "nan_if_null")]
    pub resets_per_100m: f64,
    /// Mean over cells of the cell means of resets per 100 m of virtual walking (rdw-2027.3's
    /// ranking metric; absent under rdw-2027.1/2, whose runs do not hold it).
    #[serde(
        default,
        deserialize_with = "some_nan_if_null",
        skip_serializing_if = "Option::is_none"
    )]
    pub resets_per_100m_virtual: Option<f64>,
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
    /// Users walking at once in a crowd cell (rdw-2027.4; absent in a one-user cell).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub users: Option<usize>,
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
    /// The statistics of `runs` (this plan's, in its order) over `rows` x `cells`, with the
    /// provenance: `inputs` are the rows' input hashes (`Plan::inputs`).
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        suite: &Suite,
        rows: &[usize],
        cells: &[usize],
        runs: Vec<RunRecord>,
        binary_sha256: String,
        command: String,
        secs: f64,
        inputs: BTreeMap<String, String>,
    ) -> Results {
        let st = &suite.file.stats;
        let rules = suite.rules;
        let rank = rules.rank_metric();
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
            let base = value(&baseline, rank);
            let mut here: Vec<CellStat> = names
                .iter()
                .map(|name| {
                    let mut metrics = BTreeMap::new();
                    for (m, _, _) in rules.cell_metrics(cell.is_crowd()) {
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
                    let mine = value(name, rank);
                    let wilcoxon = (name != &baseline
                        && mine.len() == base.len()
                        && !base.is_empty())
                    .then(|| {
                        let d: Vec<f64> = mine
                            .iter()
                            .zip(&base)
                            .map(|(a, b)| a.unwrap_or(0.0) - b.unwrap_or(0.0))
                            .collect();
                        stats::wilcoxon_with(&d, rules.wilcoxon_exact_max())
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
                    let d = here[i].metrics[rank].mean
                        - stats::mean(&base.iter().flatten().copied().collect::<Vec<_>>());
                    here[i].vs_baseline = if d < 0.0 { -1 } else { 1 };
                }
            }
            let means: Vec<f64> = here.iter().map(|s| s.metrics[rank].mean).collect();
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
            let seed = stats::seed_for(st.seed, key);
            let ci = match rules.rank_clusters() {
                None => stats::mean_rank_ci(&per_cell, st.bootstrap, seed),
                Some(min_rooms) => {
                    let rooms: Vec<&str> = cell_ids
                        .iter()
                        .map(|id| {
                            suite
                                .cells
                                .iter()
                                .find(|c| c.id == *id)
                                .map_or(*id, |c| c.room.as_str())
                        })
                        .collect();
                    stats::mean_rank_cluster_ci(&per_cell, &rooms, min_rooms, st.bootstrap, seed)
                }
            };
            let mean_of = |mine: &[&CellStat], m: &str| {
                stats::mean(&mine.iter().map(|s| s.metrics[m].mean).collect::<Vec<_>>())
            };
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
                        resets_per_100m: mean_of(&mine, "resets_per_100m"),
                        resets_per_100m_virtual: rules
                            .v3_metrics()
                            .then(|| mean_of(&mine, "resets_per_100m_virtual")),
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
                inputs,
                rank_metric: rules.v3_metrics().then(|| rank.to_string()),
            },
            controllers: rows
                .iter()
                .map(|&r| {
                    (
                        suite.rows[r].0.name.clone(),
                        suite.rows[r].0.group.clone(),
                        rules.written_spec(&suite.rows[r].1).label(),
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
                        users: cell.is_crowd().then_some(cell.users),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// JSON has no NaN: serde_json writes it as `null`, and a results.json must read back.
    #[test]
    fn a_nan_statistic_reads_back_from_null() {
        let m = MeanCi {
            n: 0,
            mean: f64::NAN,
            lo: f64::NAN,
            hi: 1.5,
        };
        let text = serde_json::to_string(&m).unwrap();
        assert_eq!(text, r#"{"n":0,"mean":null,"lo":null,"hi":1.5}"#);
        let back: MeanCi = serde_json::from_str(&text).unwrap();
        assert!(back.mean.is_nan() && back.lo.is_nan() && back.hi == 1.5);
    }
}
