//! One run of the suite and the field's metrics of it: an observer watching the journey's
//! steps and resets, and the figures it yields (`RunMetrics`), the same natively, in the
//! page's workers and from Python.

use crate::{Suite, stats};
use rdw_core::sim::metrics::per_100m;
use rdw_core::{Error, Observer, Registry, ResetEvent, StepEvent};
use serde::{Deserialize, Serialize};

/// The thresholds of the share of steps "beyond perceptual thresholds": Steinicke et al.
/// 2010's (`rdw_core::sim::thresholds`). The simulation clamps g_T to exactly their translation
/// range and g_R to their rotation range (so those shares are 0 by construction and rotation
/// gains are not counted), but g_C only to 1/7.5 m (Grechkin et al. 2016's practical bound):
/// the curvature share is the one the clamps leave to the controller.
pub use rdw_core::sim::thresholds::STEINICKE_2010 as BEYOND_THRESHOLDS;

/// Watches one journey and computes the field's metrics.
#[derive(Default)]
pub struct SuiteObserver {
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
    storms: rdw_core::sim::metrics::Storms,
}

impl Observer for SuiteObserver {
    fn on_reset(&mut self, _e: &ResetEvent) {
        self.resets += 1;
        self.between_v.push(self.virt_since_reset);
        self.between_t.push(self.last_time_s - self.time_at_reset);
        self.virt_since_reset = 0.0;
        self.time_at_reset = self.last_time_s;
        self.first_reset_virtual_m.get_or_insert(self.virtual_m);
        self.storms.on_reset(self.physical_m);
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
        if BEYOND_THRESHOLDS.beyond(&e.gains) {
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
    /// Resets per 100 m of virtual walking: the field's count and rdw-2027.3's ranking
    /// metric (absent in rdw-2027.1/2's runs, which were written without it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resets_per_100m_virtual: Option<f64>,
    /// Reset storms (`rdw_core::sim::metrics::Storms`; rdw-2027.3 on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reset_storms: Option<u64>,
    /// A crowd run's figures (rdw-2027.4's cells of several users, separate rooms or moving
    /// obstacles; absent in a one-user run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crowd: Option<CrowdMetrics>,
}

/// What a crowd run adds (issue 25, `rdw_core::sim::crowd::CrowdSummary`): every figure of
/// `RunMetrics` is then over all users at once (all resets over all users' metres, so
/// `resets_per_100m_virtual` is the resets per user per 100 virtual m), and these give the
/// causes and how evenly the resets fall on the users.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrowdMetrics {
    pub users: usize,
    /// Resets per user per 100 virtual m by cause: a wall, an obstacle (fixed or moving: the
    /// core's `ResetCause::Obstacle`; rdw-2027.4's crowd cells have moving ones only), another
    /// user in the room, another room's reset (separate rooms, synchronised).
    pub wall_per_100m_virtual: f64,
    pub obstacle_per_100m_virtual: f64,
    pub user_per_100m_virtual: f64,
    pub sync_per_100m_virtual: f64,
    /// Fairness: the coefficient of variation (population SD over mean) of the users'
    /// resets; 0 when all reset equally often or none resets.
    pub resets_cv: f64,
    /// Fairness: the most resets of a user over the fewest (absent when one user has none and
    /// another some; 1 when none has any).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resets_max_over_min: Option<f64>,
}

/// One metric a report shows: (field, label, lower is better).
pub type Metric = (&'static str, &'static str, bool);

/// The metrics of rdw-2027.1/2 in the order the reports show them (`Rules::metrics`).
pub const METRICS: [Metric; 10] = [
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

/// The metrics of rdw-2027.3: the ranking metric (resets per virtual 100 m) first, the
/// physical rate beside it, the storms last before the distance; the rest as `METRICS`.
pub const METRICS_V3: [Metric; 12] = [
    ("resets_per_100m_virtual", "resets per 100 m virtual", true),
    ("resets_per_100m", "resets per 100 m physical", true),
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
    (
        "reset_storms",
        "reset storms (3+ resets, each within 1 m)",
        true,
    ),
    ("physical_m", "physical m", false),
];

/// What a crowd cell's runs add (rdw-2027.4): resets per user per 100 virtual m by cause and
/// the fairness of the users' resets.
pub const METRICS_CROWD: [Metric; 6] = [
    (
        "wall_per_100m_virtual",
        "wall resets per user per 100 m virtual",
        true,
    ),
    (
        "obstacle_per_100m_virtual",
        "obstacle resets per user per 100 m virtual (fixed or moving)",
        true,
    ),
    (
        "user_per_100m_virtual",
        "user-user resets per user per 100 m virtual",
        true,
    ),
    (
        "sync_per_100m_virtual",
        "synchronised resets per user per 100 m virtual",
        true,
    ),
    ("resets_cv", "fairness: CV of the users' resets", true),
    (
        "resets_max_over_min",
        "fairness: most over fewest resets of a user",
        true,
    ),
];

/// The metrics of an rdw-2027.4 crowd cell: `METRICS_V3` (over all users), then
/// `METRICS_CROWD`.
pub const METRICS_V4_CROWD: [Metric; 18] = {
    let mut out = [METRICS_V3[0]; 18];
    let mut i = 0;
    while i < 12 {
        out[i] = METRICS_V3[i];
        i += 1;
    }
    while i < 18 {
        out[i] = METRICS_CROWD[i - 12];
        i += 1;
    }
    out
};

impl crate::Rules {
    /// The metrics results.json gives per cell and row under these rules (their runs carry
    /// exactly these; `METRICS_V3` is also every metric any suite's one-user runs can hold).
    pub fn metrics(self) -> &'static [Metric] {
        if self.v3_metrics() {
            &METRICS_V3
        } else {
            &METRICS
        }
    }

    /// The metrics of one cell: `metrics()`, and for a crowd cell under rdw-2027.4
    /// `METRICS_V4_CROWD`.
    pub fn cell_metrics(self, crowd: bool) -> &'static [Metric] {
        if crowd && self.crowd_cells() {
            &METRICS_V4_CROWD
        } else {
            self.metrics()
        }
    }
}

impl RunMetrics {
    pub fn of(o: &SuiteObserver) -> Self {
        let per_step = |x: f64| x / o.steps.max(1) as f64;
        RunMetrics {
            steps: o.steps,
            physical_m: o.physical_m,
            virtual_m: o.virtual_m,
            resets: o.resets,
            resets_per_100m: per_100m(o.resets, o.physical_m),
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
            resets_per_100m_virtual: Some(per_100m(o.resets, o.virtual_m)),
            reset_storms: Some(o.storms.count),
            crowd: None,
        }
    }

    /// A crowd run's metrics from each user's observer (`users[i]` watched user i) and the
    /// crowd's summary: every `RunMetrics` figure over all users pooled (sums of steps,
    /// metres, resets, turns and gain changes; the gaps between resets of every user; the
    /// storms of every user; the virtual metres before the first reset the fewest of any
    /// user's), and the causes and fairness from the summary.
    pub fn of_crowd(users: &[SuiteObserver], summary: &rdw_core::sim::crowd::CrowdSummary) -> Self {
        let mut all = SuiteObserver::default();
        let mut storms = 0;
        for o in users {
            all.steps += o.steps;
            all.physical_m += o.physical_m;
            all.virtual_m += o.virtual_m;
            all.resets += o.resets;
            all.between_v.extend_from_slice(&o.between_v);
            all.between_t.extend_from_slice(&o.between_t);
            all.first_reset_virtual_m = match (all.first_reset_virtual_m, o.first_reset_virtual_m) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
            all.injected_rad += o.injected_rad;
            all.abs_dgc += o.abs_dgc;
            all.abs_dgt += o.abs_dgt;
            all.beyond += o.beyond;
            storms += o.storms.count;
        }
        let mut m = RunMetrics::of(&all);
        m.reset_storms = Some(storms);
        m.crowd = Some(CrowdMetrics {
            users: summary.users,
            wall_per_100m_virtual: summary.wall_per_100m_virtual,
            obstacle_per_100m_virtual: summary.obstacle_per_100m_virtual,
            user_per_100m_virtual: summary.user_per_100m_virtual,
            sync_per_100m_virtual: summary.sync_per_100m_virtual,
            resets_cv: summary.resets_cv,
            resets_max_over_min: summary.resets_max_over_min,
        });
        m
    }

    /// The metrics as a suite under `rules` records them: a legacy suite's runs keep the
    /// fields they were written with, so they verify with this binary.
    pub fn under(mut self, rules: crate::Rules) -> Self {
        if !rules.v3_metrics() {
            self.resets_per_100m_virtual = None;
            self.reset_storms = None;
        }
        self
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
            "resets_per_100m_virtual" => self.resets_per_100m_virtual,
            "reset_storms" => self.reset_storms.map(|n| n as f64),
            _ => {
                let c = self.crowd.as_ref()?;
                match name {
                    "users" => Some(c.users as f64),
                    "wall_per_100m_virtual" => Some(c.wall_per_100m_virtual),
                    "obstacle_per_100m_virtual" => Some(c.obstacle_per_100m_virtual),
                    "user_per_100m_virtual" => Some(c.user_per_100m_virtual),
                    "sync_per_100m_virtual" => Some(c.sync_per_100m_virtual),
                    "resets_cv" => Some(c.resets_cv),
                    "resets_max_over_min" => c.resets_max_over_min,
                    _ => None,
                }
            }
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
    pub fn key(&self) -> (String, String, String) {
        (
            self.controller.clone(),
            self.cell.clone(),
            self.replicate.clone(),
        )
    }
}

/// Watches a crowd: one `SuiteObserver` per user.
pub struct CrowdSuiteObserver(pub Vec<SuiteObserver>);

impl CrowdSuiteObserver {
    pub fn new(users: usize) -> Self {
        CrowdSuiteObserver((0..users).map(|_| SuiteObserver::default()).collect())
    }
}

impl rdw_core::sim::crowd::CrowdObserver for CrowdSuiteObserver {
    fn on_reset(&mut self, user: usize, e: &ResetEvent) {
        if let Some(o) = self.0.get_mut(user) {
            o.on_reset(e);
        }
    }
    fn on_step(&mut self, user: usize, e: &StepEvent) {
        if let Some(o) = self.0.get_mut(user) {
            o.on_step(e);
        }
    }
}

/// Walks a crowd scenario to its stop (`Registry::crowd`) and measures it
/// (`RunMetrics::of_crowd`).
pub fn walk_crowd(reg: &Registry, s: &rdw_core::Scenario) -> Result<RunMetrics, Error> {
    let mut j = reg.crowd(s)?;
    let mut obs = CrowdSuiteObserver::new(j.crowd.len());
    j.run_to_stop(&mut obs)?;
    let m = RunMetrics::of_crowd(&obs.0, &j.crowd.summary());
    debug_assert_eq!(m.resets, j.crowd.summary().resets);
    Ok(m)
}

/// Walks one run of the suite: a one-user cell's journey (`Registry::journey`), or a crowd
/// cell's users at once (`walk_crowd`).
pub fn walk(
    reg: &Registry,
    suite: &Suite,
    row: usize,
    cell: usize,
    rep: usize,
) -> Result<RunRecord, Error> {
    let s = suite.scenario(row, cell, rep);
    let m = if s.is_crowd() {
        walk_crowd(reg, &s)?
    } else {
        let mut journey = reg.journey(&s)?;
        let mut obs = SuiteObserver::default();
        journey.run_to_stop(&mut obs)?;
        let m = RunMetrics::of(&obs).under(suite.rules);
        debug_assert_eq!(m.resets, journey.summary().resets);
        m
    };
    Ok(RunRecord {
        controller: suite.rows[row].0.name.clone(),
        cell: suite.cells[cell].id.clone(),
        replicate: suite.cells[cell].replicates[rep].id.clone(),
        seed: s.seed,
        metrics: m,
    })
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
            cause: rdw_core::sim::observe::ResetCause::Wall,
        });
        o.virt_since_reset = 5.0;
        o.virtual_m = 8.0;
        o.last_time_s = 7.5;
        o.on_reset(&ResetEvent {
            step: 75,
            pos: rdw_core::Vec2::ZERO,
            angle_deg: 90.0,
            fallback: false,
            cause: rdw_core::sim::observe::ResetCause::Wall,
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
