//! The steer-to family: S2C (Razzaque 2005; Hodgson et al. 2011) and S2O (Hodgson & Bachmann
//! 2013), with the shared fading and smoothing rule, and no curvature.

use crate::error::Error;
use crate::geom::math::{rotate, signed_angle};
use crate::registry::{Info, Part, Registry};
use crate::scenario::Slot;
use crate::sim::{Context, CurvatureGain};
use crate::units::MAX_CURVATURE;
use glam::Vec2;
use std::f32::consts::{FRAC_PI_2, PI};

/// No curvature gain.
pub struct NoCurvature;
impl CurvatureGain for NoCurvature {
    fn gain(&mut self, _: &Context) -> Result<f32, Error> {
        Ok(0.0)
    }
}

/// Bearing (degrees) under which steering fades: multiply by sin(90 deg x bearing / 45 deg).
pub const STEER_BEARING_DAMPEN_DEG: f32 = 45.0;
/// Distance (m) to the steering target under which steering fades linearly.
pub const STEER_DISTANCE_DAMPEN: f32 = 1.25;
/// S2C uses a temporary target once the centre is this far behind (degrees).
pub const S2C_TEMP_BEARING_DEG: f32 = 160.0;
/// cos(160 degrees).
const S2C_TEMP_COS: f32 = -0.939_692_6;
/// Distance (m) of S2C's temporary target.
pub const S2C_TEMP_DISTANCE: f32 = 4.0;
/// Per-step smoothing weight of a new steering value: the toolkits' 0.875/0.125 per frame at
/// 60 fps, over the 6 frames of a 0.1 m step at 1 m/s: 1 - 0.875^6.
pub const STEER_SMOOTHING: f32 = 1.0 - 0.875 * 0.875 * 0.875 * 0.875 * 0.875 * 0.875;

/// The shared rule of the steer-to family (Hodgson & Bachmann's S2C/S2O as the redirected-
/// walking toolkits code them): full gain toward `target`, faded at small bearings and near
/// the target, then smoothed.
#[derive(Clone, Copy, Debug, Default)]
pub struct Steering {
    last: f32,
}

impl Steering {
    /// The curvature gain steering a user at `pos` heading `heading_dir` toward `target`.
    pub fn toward(&mut self, pos: Vec2, heading_dir: Vec2, target: Vec2) -> f32 {
        let want = target - pos;
        let dist = want.length();
        let raw = if dist < 1e-6 {
            0.0
        } else {
            let cross = heading_dir.perp_dot(want);
            let mut g = MAX_CURVATURE;
            // Bearing <= 45 degrees; only then is the angle itself needed.
            if heading_dir.dot(want) >= dist * core::f32::consts::FRAC_1_SQRT_2 {
                let bearing_deg = libm::atan2f(cross.abs(), heading_dir.dot(want)).to_degrees();
                g *= libm::sinf(FRAC_PI_2 * bearing_deg / STEER_BEARING_DAMPEN_DEG);
            }
            if dist < STEER_DISTANCE_DAMPEN {
                g *= dist / STEER_DISTANCE_DAMPEN;
            }
            // Counter-clockwise turns are negative (positive g_C is clockwise).
            if cross > 0.0 { -g } else { g }
        };
        self.last = (1.0 - STEER_SMOOTHING) * self.last + STEER_SMOOTHING * raw;
        self.last
    }
}

/// Steer-to-centre (S2C; Razzaque 2005, Hodgson et al. 2011): steer the heading toward the
/// room centre; when the centre is 160 degrees or more behind, steer toward a temporary
/// target 4 m away at 90 degrees to the centre's side, kept until the bearing drops below 160.
#[derive(Default)]
pub struct SteerToCentre {
    steering: Steering,
    pub(crate) temp_target: Option<Vec2>,
}

impl CurvatureGain for SteerToCentre {
    fn gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        let (p, h) = (ctx.user().phys_pos, ctx.user().phys_dir());
        let to_c = ctx.to_centre();
        let len = to_c.length();
        // Bearing < 160 degrees, i.e. cos(bearing) > cos(160 deg), without an atan2.
        if h.dot(to_c) > len * S2C_TEMP_COS {
            self.temp_target = None;
        } else if self.temp_target.is_none() {
            let side = if h.perp_dot(to_c) >= 0.0 {
                FRAC_PI_2
            } else {
                -FRAC_PI_2
            };
            self.temp_target = Some(p + S2C_TEMP_DISTANCE * rotate(h, side));
        }
        let target = self.temp_target.unwrap_or(ctx.space().centre());
        Ok(self.steering.toward(p, h, target))
    }
    fn restart(&mut self) {
        *self = Self::default();
    }
}

/// Steer-to-orbit (S2O; Hodgson & Bachmann 2013): steer toward the nearer (smaller bearing)
/// tangent point of a circle around the centre, or from inside it, toward the points 60
/// degrees ahead on it. The radius is a third of the room's smaller side (5 m in 15 x 15 m).
#[derive(Default)]
pub struct SteerToOrbit {
    steering: Steering,
}

impl CurvatureGain for SteerToOrbit {
    fn gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        let (p, h) = (ctx.user().phys_pos, ctx.user().phys_dir());
        let c = ctx.space().centre();
        let ext = ctx.space().extent();
        let r = ext.x.min(ext.y) / 3.0;
        let off = p - c;
        let d = off.length();
        let (a, b) = if d > r {
            // Tangent points: at angle +-acos(r/d) from the direction centre -> user.
            let t = libm::acosf(r / d);
            let u = off / d;
            (c + r * rotate(u, t), c + r * rotate(u, -t))
        } else {
            let base = if d < 1e-6 { h } else { off / d };
            let sixty = PI / 3.0;
            (c + r * rotate(base, sixty), c + r * rotate(base, -sixty))
        };
        let bearing = |q: Vec2| signed_angle(h, q - p).abs();
        let target = if bearing(a) <= bearing(b) { a } else { b };
        Ok(self.steering.toward(p, h, target))
    }
    fn restart(&mut self) {
        *self = Self::default();
    }
}

/// Registers `none`, `s2c` and `s2o` in the curvature slot.
pub fn register(r: &mut Registry) {
    let c = Slot::Curvature;
    r.register_part(c, Info::new("none", "no curvature gain", "-"), || {
        Part::Curvature(Box::new(NoCurvature))
    });
    r.register_part(
        c,
        Info::new(
            "s2c",
            "steer to centre, with a temporary target when the centre is behind",
            "Razzaque 2005; Hodgson et al. 2011",
        ),
        || Part::Curvature(Box::new(SteerToCentre::default())),
    );
    r.register_part(
        c,
        Info::new(
            "s2o",
            "steer to orbit: toward a tangent point of a circle around the centre",
            "Hodgson & Bachmann 2013",
        ),
        || Part::Curvature(Box::new(SteerToOrbit::default())),
    );
}
