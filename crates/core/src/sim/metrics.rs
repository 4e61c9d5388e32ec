//! What a journey is judged by: resets (the paper's headline metric), distances, reset
//! angles, and the step-to-step change of the gains (the paper's "oscillation").

use crate::sim::observe::{Observer, ResetCause, ResetEvent, StepEvent};
use serde::{Deserialize, Serialize};

/// `count` per 100 m of `metres` (0 before any walking): resets per 100 m, physical or virtual.
pub fn per_100m(count: u64, metres: f64) -> f64 {
    if metres > 0.0 {
        count as f64 * 100.0 / metres
    } else {
        0.0
    }
}

/// Running totals, updated by the simulation each step and at each reset.
#[derive(Clone, Debug, Default)]
pub struct Metrics {
    pub resets: u64,
    pub steps: u64,
    pub physical_m: f64,
    pub virtual_m: f64,
    virtual_since_reset: f64,
    /// Virtual metres walked between consecutive resets (the first from the start).
    pub intervals: Vec<f32>,
    angle_sum: f64,
    angle_sq_sum: f64,
    abs_dgc_sum: f64,
    abs_dgt_sum: f64,
    pub fallbacks: u64,
    pub storms: Storms,
    /// Resets by what called for them.
    pub by_cause: ByCause,
}

/// Resets split by cause (issue 25; OSP's `ResultData`: total = wall + shutter + user).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ByCause {
    pub wall: u64,
    pub obstacle: u64,
    pub user: u64,
    /// The driven core's resets with the head already inside the buffer.
    pub inside: u64,
    /// Separate spaces' resets with another room's user.
    pub sync: u64,
}

impl ByCause {
    /// Counts one reset of `cause`.
    pub fn add(&mut self, cause: ResetCause) {
        *match cause {
            ResetCause::Wall => &mut self.wall,
            ResetCause::Obstacle => &mut self.obstacle,
            ResetCause::User => &mut self.user,
            ResetCause::Inside => &mut self.inside,
            ResetCause::Sync => &mut self.sync,
        } += 1;
    }
    /// All of them.
    pub fn total(&self) -> u64 {
        self.wall + self.obstacle + self.user + self.inside + self.sync
    }
}

/// Reset storms (issue 24): a storm is a maximal run of three or more resets, each within
/// `STORM_GAP_M` of physical walking of the last. A sound reset rule has none: a user
/// ping-ponging between walls (the 180-degree turn in a corner) has many.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Storms {
    last_m: Option<f64>,
    run: u32,
    /// Storms so far.
    pub count: u64,
}

/// The physical metres within which a reset continues the run of the last (issue 24's 1 m).
pub const STORM_GAP_M: f64 = 1.0;
/// The resets a run needs to be a storm.
pub const STORM_MIN_RESETS: u32 = 3;

impl Storms {
    /// Records a reset after `walked_m` physical metres in all.
    pub fn on_reset(&mut self, walked_m: f64) {
        self.run = match self.last_m {
            Some(l) if walked_m - l <= STORM_GAP_M => self.run + 1,
            _ => 1,
        };
        if self.run == STORM_MIN_RESETS {
            self.count += 1;
        }
        self.last_m = Some(walked_m);
    }
}

impl Metrics {
    /// Records one step.
    pub fn record_step(&mut self, physical: f32, virtual_: f32, dgt: f32, dgc: f32) {
        self.steps += 1;
        self.physical_m += physical as f64;
        self.virtual_m += virtual_ as f64;
        self.virtual_since_reset += virtual_ as f64;
        self.abs_dgt_sum += dgt.abs() as f64;
        self.abs_dgc_sum += dgc.abs() as f64;
    }

    /// Records one reset that turned the user by `angle_deg` in [0, 360).
    pub fn record_reset(&mut self, angle_deg: f32, fallback: bool) {
        self.resets += 1;
        self.intervals.push(self.virtual_since_reset as f32);
        self.virtual_since_reset = 0.0;
        self.angle_sum += angle_deg as f64;
        self.angle_sq_sum += (angle_deg as f64) * (angle_deg as f64);
        self.fallbacks += fallback as u64;
        self.storms.on_reset(self.physical_m);
    }

    /// The figures reported for a journey.
    pub fn summary(&self) -> Summary {
        let n = self.resets as f64;
        let (mean_i, median_i) = if self.intervals.is_empty() {
            (None, None)
        } else {
            let mut v = self.intervals.clone();
            v.sort_by(f32::total_cmp);
            let m = v.len();
            let median = if m % 2 == 1 {
                v[m / 2] as f64
            } else {
                (v[m / 2 - 1] as f64 + v[m / 2] as f64) / 2.0
            };
            (
                Some(v.iter().map(|x| *x as f64).sum::<f64>() / m as f64),
                Some(median),
            )
        };
        let (amean, asd) = if self.resets == 0 {
            (None, None)
        } else {
            let mean = self.angle_sum / n;
            let var = (self.angle_sq_sum / n - mean * mean).max(0.0);
            (Some(mean), Some(var.sqrt()))
        };
        let s = self.steps.max(1) as f64;
        Summary {
            resets: self.resets,
            steps: self.steps,
            physical_m: self.physical_m,
            virtual_m: self.virtual_m,
            resets_per_100m: per_100m(self.resets, self.physical_m),
            mean_virtual_m_between_resets: mean_i,
            median_virtual_m_between_resets: median_i,
            reset_angle_mean_deg: amean,
            reset_angle_sd_deg: asd,
            mean_abs_delta_curvature: self.abs_dgc_sum / s,
            mean_abs_delta_translation: self.abs_dgt_sum / s,
            fallback_resets: self.fallbacks,
            resets_per_100m_virtual: per_100m(self.resets, self.virtual_m),
            reset_storms: self.storms.count,
            resets_wall: self.by_cause.wall,
            resets_obstacle: self.by_cause.obstacle,
            resets_user: self.by_cause.user,
            resets_sync: self.by_cause.sync,
        }
    }
}

/// The metrics watch the journey like any observer (the simulation holds one).
impl Observer for Metrics {
    fn on_reset(&mut self, e: &ResetEvent) {
        self.record_reset(e.angle_deg, e.fallback);
        self.by_cause.add(e.cause);
    }
    fn on_step(&mut self, e: &StepEvent) {
        self.record_step(
            e.physical_m,
            e.virtual_m,
            e.delta.translation,
            e.delta.curvature,
        );
    }
}

/// A journey's results, as `rdw eval --json` prints them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub resets: u64,
    pub steps: u64,
    pub physical_m: f64,
    pub virtual_m: f64,
    /// Resets per 100 m walked physically.
    pub resets_per_100m: f64,
    pub mean_virtual_m_between_resets: Option<f64>,
    pub median_virtual_m_between_resets: Option<f64>,
    pub reset_angle_mean_deg: Option<f64>,
    pub reset_angle_sd_deg: Option<f64>,
    /// Mean |delta g_C| per step (per metre units of g_C): the oscillation figure.
    pub mean_abs_delta_curvature: f64,
    /// Mean |delta g_T| per step.
    pub mean_abs_delta_translation: f64,
    /// Resets whose chosen heading was blocked, so T2F's heading was used instead.
    pub fallback_resets: u64,
    /// Resets per 100 m walked virtually: the field's count (Azmandian et al. 2015, OpenRDW).
    #[serde(default)]
    pub resets_per_100m_virtual: f64,
    /// Reset storms (`Storms`).
    #[serde(default)]
    pub reset_storms: u64,
    /// Resets by cause (`ByCause`): walls, obstacles (fixed and moving), other users, and
    /// another room's user in separate spaces; they sum to `resets`.
    #[serde(default)]
    pub resets_wall: u64,
    #[serde(default)]
    pub resets_obstacle: u64,
    #[serde(default)]
    pub resets_user: u64,
    #[serde(default)]
    pub resets_sync: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_by_hand() {
        let mut m = Metrics::default();
        for _ in 0..10 {
            m.record_step(0.1, 0.12, 0.01, -0.02);
        }
        m.record_reset(90.0, false);
        for _ in 0..20 {
            m.record_step(0.1, 0.1, 0.0, 0.0);
        }
        m.record_reset(270.0, true);
        let s = m.summary();
        assert_eq!((s.resets, s.steps, s.fallback_resets), (2, 30, 1));
        assert!((s.physical_m - 3.0).abs() < 1e-6);
        assert!((s.mean_virtual_m_between_resets.unwrap() - 1.6).abs() < 1e-5);
        assert!((s.median_virtual_m_between_resets.unwrap() - 1.6).abs() < 1e-5);
        assert!((s.reset_angle_mean_deg.unwrap() - 180.0).abs() < 1e-9);
        assert!((s.reset_angle_sd_deg.unwrap() - 90.0).abs() < 1e-9);
        assert!((s.mean_abs_delta_curvature - 0.2 / 30.0).abs() < 1e-7);
        // 3.2 virtual m: 2 resets per 3.2 m.
        assert!((s.resets_per_100m_virtual - 200.0 / 3.2).abs() < 1e-4);
        assert_eq!(s.reset_storms, 0);
    }

    #[test]
    fn storms_are_maximal_runs_of_three_close_resets() {
        let mut st = Storms::default();
        // Two close resets: no storm; a third within 1 m: one storm; more: the same storm.
        for m in [0.0, 0.5, 1.5, 2.4, 3.0] {
            st.on_reset(m);
        }
        assert_eq!(st.count, 1);
        // A gap of more than 1 m ends it; two close ones after it are not a storm.
        for m in [4.1, 4.6] {
            st.on_reset(m);
        }
        assert_eq!(st.count, 1);
        st.on_reset(5.6);
        assert_eq!(st.count, 2);
        // Exactly 1 m apart still counts as within.
        let mut e = Storms::default();
        for m in [10.0, 11.0, 12.0] {
            e.on_reset(m);
        }
        assert_eq!(e.count, 1);
    }
}
