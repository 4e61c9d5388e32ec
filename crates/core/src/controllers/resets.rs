//! Reset policies of the field, as OpenRDW2 (`Assets/OpenRDW/Scripts/Redirection/Resetters`)
//! implements them. Each returns the physical heading the user ends the reset at. OpenRDW2's
//! resetters turn the user the long way round (360 degrees minus the angle to the target
//! heading) while the virtual world turns a full circle, or freeze the virtual view; here
//! every reset is a turn to the heading while the virtual heading stays, so only the end
//! heading is theirs.
//!
//! - [`ResetToCentre`] (`r2c`): face the centre of the room's bounding box.
//! - [`ModifiedResetToCentre`] (`mr2c`): R2C, but if the centre lies behind the wall or
//!   obstacle that triggered the reset, turn 70 degrees off its normal toward the centre's side
//!   (Thomas & Rosenberg 2019; OpenRDW2 `MR2C_Resetter.cs`).
//! - [`ResetToGradient`] (`r2g`): face the APF negative gradient, or the wall's normal if the
//!   gradient points into it (Thomas & Rosenberg 2019; `R2G_Resetter.cs`).
//! - [`StepForwardR2G`] (`sfr2g`): R2G with the gradient taken 5 steps of 0.1 m down the
//!   field (Thomas & Rosenberg 2019; `SFR2G_Resetter.cs`).
//! - [`FreezeTurn`] (`freeze-turn`): turn 180 degrees with the virtual view frozen
//!   (`FreezeTurnResetter.cs`).

use crate::controllers::apf::{Falloff, thomas_gradient};
use crate::error::Error;
use crate::geom::math::{angle_of, rotate};
use crate::geom::nearest::nearest_surface;
use crate::registry::{Info, Part, Registry, Slot};
use crate::sim::{Context, ResetPolicy};
use glam::Vec2;
use std::f32::consts::PI;

/// MR2C's turn off the wall normal, degrees (OpenRDW2 `MR2C_Resetter.cs`,
/// `RotateVector(normal, +-70)`).
pub const MR2C_OFF_NORMAL_DEG: f32 = 70.0;
/// SFR2G's look-ahead: steps along the gradient (OpenRDW2 `SFR2G_Resetter.cs`, `STEPS = 5`).
pub const SFR2G_STEPS: usize = 5;
/// SFR2G's step length, m (OpenRDW2 `SFR2G_Resetter.cs`, `STEP_LENGTH = 0.1`).
pub const SFR2G_STEP_LENGTH: f32 = 0.1;

/// The centre OpenRDW2 resets toward: the middle of the tracking space's bounding box
/// (`MR2C_Resetter.cs`: `((minX + maxX) / 2, (minY + maxY) / 2)`). In the room presets, all
/// drawn around the origin, it is the origin: the middle of a rectangle, the reflex corner of
/// the L (our T2C faces the area centroid instead).
pub fn box_centre(ctx: &Context) -> Vec2 {
    let (lo, hi) = ctx.space().bounds();
    (lo + hi) / 2.0
}

/// Reset to centre (R2C): face the middle of the room's bounding box; 180 degrees when the
/// user stands on it. OpenRDW2 has no R2C resetter of its own; its MR2C starts from this
/// heading (`MR2C_Resetter.cs`), and F-RDW's `R2C_Resetter.cs` faces the tracking space's
/// origin, the same point in every room preset. Cited to Thomas & Rosenberg 2019, who
/// compare it.
#[derive(Clone, Copy, Debug, Default)]
pub struct ResetToCentre;

impl ResetPolicy for ResetToCentre {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        let to = box_centre(ctx) - ctx.user().phys_pos;
        Ok(if to.length_squared() < 1e-12 {
            ctx.user().phys_heading + PI
        } else {
            angle_of(to)
        })
    }
}

/// Modified reset to centre (MR2C; Thomas & Rosenberg 2019, OpenRDW2 `MR2C_Resetter.cs`):
/// the direction to the centre `c`, unless it does not point away from the nearest wall or
/// obstacle (`dot(n, c) <= 0`, `n` the unit vector from the nearest surface point to the
/// user); then `n` turned 70 degrees toward `c`'s side (clockwise when `c` is straight
/// behind, as OpenRDW2's signed angle of 180 degrees does).
#[derive(Clone, Copy, Debug, Default)]
pub struct ModifiedResetToCentre;

impl ResetPolicy for ModifiedResetToCentre {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        let p = ctx.user().phys_pos;
        let (_, _, n) = nearest_surface(ctx.space(), p);
        let to = (box_centre(ctx) - p).normalize_or_zero();
        if to == Vec2::ZERO {
            return Ok(angle_of(n));
        }
        if n.dot(to) > 0.0 {
            return Ok(angle_of(to));
        }
        let off = MR2C_OFF_NORMAL_DEG.to_radians();
        let side = if n.perp_dot(to) > 0.0 { off } else { -off };
        Ok(angle_of(rotate(n, side)))
    }
}

/// The R2G rule on a gradient `g`: `g` if it points away from the nearest surface, else the
/// surface's normal `n` (OpenRDW2 `R2G_Resetter.cs` / `SFR2G_Resetter.cs`:
/// `if dot(normal, targetDir) <= 0 { targetDir = normal }`).
fn away_from_surface(ctx: &Context, g: Vec2) -> f32 {
    let (_, _, n) = nearest_surface(ctx.space(), ctx.user().phys_pos);
    angle_of(if n.dot(g) > 0.0 { g } else { n })
}

/// Reset to gradient (R2G; Thomas & Rosenberg 2019, OpenRDW2 `R2G_Resetter.cs`): face the
/// negative gradient of the APF at the user (OpenRDW2's `getGradientForceByThomasAPF`,
/// terms `d / |d|^2`), or the normal of the nearest wall or obstacle when the gradient does
/// not point away from it.
#[derive(Clone, Copy, Debug, Default)]
pub struct ResetToGradient;

impl ResetPolicy for ResetToGradient {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        let g = thomas_gradient(ctx.space(), ctx.user().phys_pos, Falloff::OpenRdw2);
        Ok(away_from_surface(ctx, g))
    }
}

/// Step-forward reset to gradient (SFR2G; Thomas & Rosenberg 2019, OpenRDW2
/// `SFR2G_Resetter.cs`): walk a probe 5 steps of 0.1 m down the gradient from the user, face
/// the gradient there; the same normal rule as R2G at the user.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepForwardR2G;

/// Where SFR2G's probe ends: `SFR2G_STEPS` steps of `SFR2G_STEP_LENGTH` along the gradient.
pub fn sfr2g_probe(space: &crate::geom::space::Space, p: Vec2) -> Vec2 {
    let mut q = p;
    for _ in 0..SFR2G_STEPS {
        q += SFR2G_STEP_LENGTH * thomas_gradient(space, q, Falloff::OpenRdw2);
    }
    q
}

impl ResetPolicy for StepForwardR2G {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        let q = sfr2g_probe(ctx.space(), ctx.user().phys_pos);
        let g = thomas_gradient(ctx.space(), q, Falloff::OpenRdw2);
        Ok(away_from_surface(ctx, g))
    }
}

/// Freeze-turn (OpenRDW2 `FreezeTurnResetter.cs`; Williams et al. 2007's "freeze-turn"):
/// the user turns 180 degrees while the virtual view is frozen, ending at the opposite
/// heading (`targetDir = -currDir`). The physical heading is the 2:1 turn's; the two differ
/// only in what the user sees, which this simulation does not model.
#[derive(Clone, Copy, Debug, Default)]
pub struct FreezeTurn;

impl ResetPolicy for FreezeTurn {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(ctx.user().phys_heading + PI)
    }
    fn style(&self) -> crate::sim::ResetStyle {
        crate::sim::ResetStyle::Freeze
    }
}

pub(crate) fn register(r: &mut Registry) {
    type Entry = (&'static str, &'static str, &'static str, fn() -> Part);
    let entries: [Entry; 5] = [
        (
            "r2c",
            "reset to centre: face the middle of the room's bounding box (OpenRDW2)",
            "Thomas & Rosenberg 2019 (IEEE VR); OpenRDW2",
            || Part::Reset(Box::new(ResetToCentre)),
        ),
        (
            "mr2c",
            "modified R2C: the centre, or 70 degrees off the wall's normal if the centre is behind it",
            "Thomas & Rosenberg 2019 (IEEE VR)",
            || Part::Reset(Box::new(ModifiedResetToCentre)),
        ),
        (
            "r2g",
            "reset to gradient: face the APF negative gradient (the wall normal if it points into the wall)",
            "Thomas & Rosenberg 2019 (IEEE VR)",
            || Part::Reset(Box::new(ResetToGradient)),
        ),
        (
            "sfr2g",
            "step-forward R2G: the gradient 0.5 m down the field",
            "Thomas & Rosenberg 2019 (IEEE VR)",
            || Part::Reset(Box::new(StepForwardR2G)),
        ),
        (
            "freeze-turn",
            "turn 180 degrees with the virtual view frozen",
            "Williams et al. 2007; OpenRDW2",
            || Part::Reset(Box::new(FreezeTurn)),
        ),
    ];
    for (name, description, citation, make) in entries {
        r.register_part(Slot::Reset, Info::new(name, description, citation), make);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::math::wrap_angle;
    use crate::geom::space::{Obstacle, RoomShape, Space};
    use crate::sim::{Pose, User};
    use std::collections::VecDeque;

    const NO_HISTORY: &VecDeque<Pose> = &VecDeque::new();

    fn rect(w: f32, obstacles: Vec<Obstacle>) -> Space {
        let mut s = Space::new(&RoomShape::Rect { width: w, depth: w }).unwrap();
        s.set_obstacles(obstacles).unwrap();
        s
    }

    fn heading_deg(part: &mut dyn ResetPolicy, s: &Space, pos: Vec2, heading_deg: f32) -> f32 {
        let u = User::at(pos, heading_deg.to_radians());
        let c = Context::new(&u, s, 0.0, 0, (1.0, 0.0), NO_HISTORY);
        wrap_angle(part.heading(&c).unwrap()).to_degrees()
    }

    fn obstacle() -> Vec<Obstacle> {
        vec![Obstacle::square(Vec2::new(2.0, 0.0), 2.0)]
    }

    #[test]
    fn r2c_faces_the_box_centre() {
        // 10 x 10 room, user at the east wall (4.95, 2): atan2(-2, -4.95) = -157.9993 degrees.
        let s = rect(10.0, obstacle());
        let h = heading_deg(&mut ResetToCentre, &s, Vec2::new(4.95, 2.0), 0.0);
        assert!((h + 157.9993).abs() < 1e-3, "{h}");
        // The 15 m L: the box centre is (0, 0) (the reflex corner), not T2C's centroid
        // (-1.25, -1.25). From (-7.4, 3): atan2(-3, 7.4) = -22.0679 degrees (T2C: atan2(-4.25,
        // 6.15) = -34.6467).
        let l = Space::new(&RoomShape::L { size: 15.0 }).unwrap();
        let h = heading_deg(&mut ResetToCentre, &l, Vec2::new(-7.4, 3.0), 90.0);
        assert!((h + 22.0679).abs() < 1e-3, "{h}");
        // On the centre itself: 180 degrees from the heading.
        let h = heading_deg(&mut ResetToCentre, &s, Vec2::ZERO, 30.0);
        assert!((h + 150.0).abs() < 1e-3, "{h}");
    }

    #[test]
    fn mr2c_keeps_the_centre_or_turns_70_off_the_normal() {
        let s = rect(10.0, obstacle());
        // At the east wall the centre lies away from the wall (dot((-1,0), to) > 0): R2C's
        // heading, -157.9993 degrees.
        let h = heading_deg(&mut ModifiedResetToCentre, &s, Vec2::new(4.95, 2.0), 0.0);
        assert!((h + 157.9993).abs() < 1e-3, "{h}");
        // An obstacle at x -3..-1, user at (-3.05, 0.5) facing it: normal n = (-1, 0) (180
        // degrees), centre direction (3.05, -0.5) behind the obstacle (dot = -3.05 <= 0);
        // cross(n, to) = (-1)(-0.5) - 0 = 0.5 > 0, so n turns 70 degrees counter-clockwise:
        // 250 = -110 degrees, along the obstacle's face.
        let s = rect(10.0, vec![Obstacle::square(Vec2::new(-2.0, 0.0), 2.0)]);
        let h = heading_deg(&mut ModifiedResetToCentre, &s, Vec2::new(-3.05, 0.5), 0.0);
        assert!((h + 110.0).abs() < 1e-3, "{h}");
        // Mirrored (user at (-3.05, -0.5)): clockwise, 110 degrees.
        let h = heading_deg(&mut ModifiedResetToCentre, &s, Vec2::new(-3.05, -0.5), 0.0);
        assert!((h - 110.0).abs() < 1e-3, "{h}");
    }

    #[test]
    fn r2g_heading_by_hand() {
        // 10 x 10 room with the obstacle at x 1..3, z -1..1; user at (4.95, 2). Terms d/|d|^2:
        // east wall d = (-0.05, 0) -> (-20, 0); west (9.95, 0) -> (0.100503, 0); north
        // (0, -3) -> (0, -0.333333); south (0, 7) -> (0, 0.142857); obstacle corner (3, 1):
        // d = (1.95, 1), |d|^2 = 4.8025 -> (0.406039, 0.208225). Sum (-19.493458, 0.017749):
        // atan2 = 179.9478 degrees; it points away from the wall (normal (-1, 0)): kept.
        let s = rect(10.0, obstacle());
        let h = heading_deg(&mut ResetToGradient, &s, Vec2::new(4.95, 2.0), 0.0);
        assert!((h - 179.9478).abs() < 2e-3, "{h}");
        // Empty room, (4.95, 3): (-20 + 0.100503, -0.5 + 0.125) = (-19.899497, -0.375):
        // -178.9204 degrees.
        let e = rect(10.0, vec![]);
        let h = heading_deg(&mut ResetToGradient, &e, Vec2::new(4.95, 3.0), 0.0);
        assert!((h + 178.9204).abs() < 2e-3, "{h}");
    }

    #[test]
    fn r2g_falls_back_to_the_normal() {
        // A gradient into the wall is replaced by the wall's normal.
        let s = rect(10.0, vec![]);
        let u = User::at(Vec2::new(4.95, 3.0), 0.0);
        let c = Context::new(&u, &s, 0.0, 0, (1.0, 0.0), NO_HISTORY);
        let h = away_from_surface(&c, Vec2::new(1.0, 0.2).normalize());
        assert!((wrap_angle(h) - PI).abs() < 1e-6, "{h}");
        let h = away_from_surface(&c, Vec2::ZERO);
        assert!((wrap_angle(h) - PI).abs() < 1e-6, "{h}");
    }

    #[test]
    fn sfr2g_heading_by_hand() {
        // Empty 10 x 10 room from (4.95, 3): the probe walks 0.1 m down the (OpenRDW2)
        // gradient five times: (4.850018, 2.998116), (4.750180, 2.992421), (4.650634,
        // 2.982902), (4.551524, 2.969591), (4.452983, 2.952572); there the terms are
        // (-1/0.547017, 0) + (1/9.452983, 0) + (0, -1/2.047428) + (0, 1/7.952572):
        // (-1.722358, -0.362665), atan2 = -168.1088 degrees (R2G at the user: -178.92).
        let s = rect(10.0, vec![]);
        let q = sfr2g_probe(&s, Vec2::new(4.95, 3.0));
        assert!((q - Vec2::new(4.452983, 2.952572)).length() < 1e-4, "{q}");
        let h = heading_deg(&mut StepForwardR2G, &s, Vec2::new(4.95, 3.0), 0.0);
        assert!((h + 168.1088).abs() < 5e-3, "{h}");
    }

    #[test]
    fn freeze_turn_ends_opposite() {
        let s = rect(10.0, vec![]);
        let h = heading_deg(&mut FreezeTurn, &s, Vec2::new(4.95, 3.0), 30.0);
        assert!((h + 150.0).abs() < 1e-3, "{h}");
    }
}
