//! Perceptual detection thresholds: the gains users could not reliably tell from 1, as the
//! field's papers measured them. One place for the suite's "beyond thresholds" metric and the
//! page's threshold bands.

use crate::error::Error;
use crate::sim::Context;
use crate::sim::redirector::{Gains, Redirector, ResetStyle};
use serde::Serialize;

/// One paper's thresholds. A range the paper did not measure is `None`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Thresholds {
    /// A short name (`steinicke-2010`).
    pub name: &'static str,
    /// The paper, as the registry cites.
    pub citation: &'static str,
    /// Translation gains in this range go unnoticed.
    pub translation: Option<(f32, f32)>,
    /// Rotation gains in this range go unnoticed.
    pub rotation: Option<(f32, f32)>,
    /// Curvature radii of at least this many metres go unnoticed (|g_C| <= 1 / radius).
    pub curvature_radius_m: f32,
}

/// Steinicke et al. 2010 (IEEE TVCG 16(1), "Estimation of detection thresholds for
/// redirected walking techniques"): 75 % correct in 2AFC. Translation 0.86 to 1.26, rotation
/// 0.67 to 1.24, a curvature radius of at least 22 m.
pub const STEINICKE_2010: Thresholds = Thresholds {
    name: "steinicke-2010",
    citation: "Steinicke et al. 2010, IEEE TVCG 16(1)",
    translation: Some((0.86, 1.26)),
    rotation: Some((0.67, 1.24)),
    curvature_radius_m: 22.0,
};

/// Grechkin et al. 2016 (ACM SAP, "Revisiting detection thresholds for redirected walking:
/// combining translation and curvature gains"): a curvature radius of 11.6 m (no translation
/// or rotation range of their own).
pub const GRECHKIN_2016: Thresholds = Thresholds {
    name: "grechkin-2016",
    citation: "Grechkin et al. 2016, ACM SAP",
    translation: None,
    rotation: None,
    curvature_radius_m: 11.6,
};

/// Every threshold set, the first the default.
pub const SETS: [Thresholds; 2] = [STEINICKE_2010, GRECHKIN_2016];

impl Thresholds {
    /// The set named `name`.
    pub fn named(name: &str) -> Option<Thresholds> {
        SETS.into_iter().find(|t| t.name == name)
    }
    /// The largest unnoticed |g_C|, per metre.
    pub fn curvature(&self) -> f32 {
        1.0 / self.curvature_radius_m
    }
    /// Whether a translation gain is beyond the range (never, when the paper has none).
    pub fn translation_beyond(&self, g: f32) -> bool {
        self.translation.is_some_and(|(lo, hi)| g < lo || g > hi)
    }
    /// Whether a curvature gain is beyond the radius.
    pub fn curvature_beyond(&self, g: f32) -> bool {
        g.abs() > self.curvature()
    }
    /// Whether a step's gains are beyond the thresholds: curvature or translation (the suite's
    /// share of steps beyond; rotation gains are clamped to Steinicke's range by the step).
    pub fn beyond(&self, g: &Gains) -> bool {
        self.curvature_beyond(g.curvature) || self.translation_beyond(g.translation)
    }
}

/// A redirector whose gains are clamped into a threshold set (a scenario's `thresholds`); a
/// range the set does not give is left as the redirector asked. The step's own clamps apply
/// after it, as to any redirector.
pub struct Clamped {
    inner: Box<dyn Redirector>,
    t: Thresholds,
}

impl Clamped {
    pub fn new(inner: Box<dyn Redirector>, t: Thresholds) -> Self {
        Clamped { inner, t }
    }
    fn translation(&self, g: f32) -> f32 {
        self.t.translation.map_or(g, |(lo, hi)| g.clamp(lo, hi))
    }
    fn curvature(&self, g: f32) -> f32 {
        let m = self.t.curvature();
        g.clamp(-m, m)
    }
}

impl Redirector for Clamped {
    fn translation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        let g = self.inner.translation_gain(ctx)?;
        Ok(self.translation(g))
    }
    fn curvature_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        let g = self.inner.curvature_gain(ctx)?;
        Ok(self.curvature(g))
    }
    fn gains(&mut self, ctx: &Context) -> Result<Gains, Error> {
        let g = self.inner.gains(ctx)?;
        Ok(Gains {
            translation: self.translation(g.translation),
            curvature: self.curvature(g.curvature),
        })
    }
    fn rotation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        let g = self.inner.rotation_gain(ctx)?;
        Ok(self.t.rotation.map_or(g, |(lo, hi)| g.clamp(lo, hi)))
    }
    fn reset_heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        self.inner.reset_heading(ctx)
    }
    fn max_curvature(&self) -> f32 {
        self.t.curvature().min(self.inner.max_curvature())
    }
    fn reset_style(&self) -> ResetStyle {
        self.inner.reset_style()
    }
    fn priority(&mut self, ctx: &Context) -> Result<Option<f32>, Error> {
        self.inner.priority(ctx)
    }
    fn restart(&mut self) {
        self.inner.restart()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn s2c_clamp_is_beyond_both_curvature_thresholds() {
        let clamp = crate::units::MAX_CURVATURE;
        assert!(
            SETS.iter()
                .all(|t| t.curvature_beyond(clamp) && t.curvature_beyond(-clamp))
        );
        assert!(!STEINICKE_2010.curvature_beyond(1.0 / 22.5));
        assert!(
            STEINICKE_2010.curvature_beyond(1.0 / 20.0)
                && !GRECHKIN_2016.curvature_beyond(1.0 / 20.0)
        );
        assert!(STEINICKE_2010.translation_beyond(1.3) && !GRECHKIN_2016.translation_beyond(1.3));
        assert_eq!(Thresholds::named("grechkin-2016"), Some(GRECHKIN_2016));
    }
}
