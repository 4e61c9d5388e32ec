//! ARC, the alignment-based redirection controller of Williams, Bera & Manocha, "ARC:
//! Alignment-based Redirection Controller for Redirected Walking in Complex Environments"
//! (IEEE TVCG 27(5), 2021; arXiv 2101.04912), and its reset.
//!
//! ARC compares the distance to the nearest obstacle straight ahead, to the left and to the
//! right of the user in the physical space with the same three distances in the virtual
//! space (section 4.1): `north = d_phys(h) - d_virt(h)`, `west` at h + 90 degrees, `east` at
//! h - 90 degrees; the misalignment is `|north| + |east| + |west|` (ARC's loss). Constants
//! the paper leaves open are those of the authors' simulator (files `arc.cpp`, `arc.h`,
//! `reset_to_forward_distance.cpp`, the same constants in the F-RDW fork's
//! `ARC_Redirector.cs` / `ARC_Resetter.cs` and OpenRDW2's port).
//!
//! Gains are given in this project's convention: `g_T` and `g_R` are virtual over physical
//! motion. The authors' simulator applies its gains as physical over virtual motion (its
//! `g_T = d_phys / d_virt` "makes them walk faster in the real world" when there is more
//! physical room ahead), so its ratios appear here inverted: `g_T = d_virt / d_phys`, and its
//! maximum rotation gain (turn more physically) is our minimum.
//!
//! With no virtual layout (the open plane) virtual distances are `OPEN_DISTANCE`: ARC then
//! curves toward the side with more physical room and keeps `g_T` at its maximum, and its
//! reset faces the longest physical line away from the wall.

use crate::sim::{Context, ResetPolicy};

use crate::error::Error;
use crate::geom::math::{dir, wrap_angle};
use crate::geom::space::Space;
use crate::registry::{Info, Registry, Slot};
use crate::sim::redirector::{Gains, Redirector};
use crate::units::STEP;
use crate::units::{MAX_CURVATURE, MAX_ROTATION, MAX_TRANSLATION, MIN_ROTATION, MIN_TRANSLATION};
use glam::Vec2;
use std::f32::consts::{FRAC_PI_2, TAU};

/// Virtual distance (m) in a direction with no virtual wall (the open plane, or a ray that
/// leaves the layout): F-RDW's ray length (`Physics.Raycast(.., 1000.0f, ..)` in
/// `ARC_Redirector.Calc_NWay_Distances`).
pub const OPEN_DISTANCE: f32 = 1000.0;
/// Misalignment (m) under which ARC applies no gain (`REDIRECTION_LOSS_THRESHOLD = 0.1f`,
/// authors' `arc.h`).
pub const LOSS_THRESHOLD: f32 = 0.1;
/// Differences (m) of misalignment under which two are taken as equal: a turn that changes
/// the loss by less does not worsen it, sides that differ by less get no curvature (float
/// noise of the ray casts; our choice, the authors compare exactly).
pub const ROTATION_TIE: f32 = 1e-3;
/// Directions the reset samples, evenly over the circle (`SAMPLE_RATE = 20`, authors'
/// `reset_to_forward_distance`; F-RDW's 20 rays 18 degrees apart).
pub const RESET_SAMPLES: usize = 20;

/// ARC's alignment at one pair of poses: physical minus virtual distance to the nearest
/// obstacle ahead (`north`), to the right (`east`) and to the left (`west`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Alignment {
    pub north: f32,
    pub east: f32,
    pub west: f32,
    /// The forward distances themselves (for the translation gain).
    pub phys_north: f32,
    pub virt_north: f32,
}

impl Alignment {
    /// ARC's misalignment, `|north| + |east| + |west|` (0: perfectly aligned).
    pub fn loss(&self) -> f32 {
        self.north.abs() + self.east.abs() + self.west.abs()
    }
}

/// Distance from `p` along `heading` to the nearest wall or obstacle of `space`, at most
/// `max`; `max` where `space` is `None` or nothing is hit.
fn distance(space: Option<&Space>, p: Vec2, heading: f32, max: f32) -> f32 {
    match space {
        Some(s) if p.is_finite() && heading.is_finite() => {
            let d = s.ray(p, heading, max);
            if d.is_finite() { d.max(0.0) } else { max }
        }
        _ => max,
    }
}

/// ARC's alignment of the physical pose (`space`, `phys_pos`, `phys_heading`) with the
/// virtual one (`virt` = None: the open plane).
pub fn alignment(
    space: &Space,
    phys_pos: Vec2,
    phys_heading: f32,
    virt: Option<&Space>,
    virt_pos: Vec2,
    virt_heading: f32,
) -> Alignment {
    let pmax = (space.diagonal() * 2.0).max(1.0);
    let p = |a: f32| distance(Some(space), phys_pos, phys_heading + a, pmax);
    let v = |a: f32| distance(virt, virt_pos, virt_heading + a, OPEN_DISTANCE);
    let (pn, vn) = (p(0.0), v(0.0));
    Alignment {
        north: pn - vn,
        east: p(-FRAC_PI_2) - v(-FRAC_PI_2),
        west: p(FRAC_PI_2) - v(FRAC_PI_2),
        phys_north: pn,
        virt_north: vn,
    }
}

/// The alignment at the context's poses.
pub fn alignment_of(ctx: &Context) -> Alignment {
    let u = ctx.user();
    alignment(
        ctx.space(),
        u.phys_pos,
        u.phys_heading,
        ctx.virtual_layout(),
        u.virt_pos,
        u.virt_heading,
    )
}

/// ARC's gains for an alignment (section 4.2; authors' `arc::set_gains`):
/// - misalignment under `LOSS_THRESHOLD`: no gain;
/// - translation: `g_T = d_virt(ahead) / d_phys(ahead)`, clamped to [0.86, 1.26], so that
///   the user reaches the physical obstacle ahead as they reach the virtual one;
/// - curvature toward the side whose physical room exceeds the virtual room more (west > east:
///   left, counter-clockwise, negative here), of magnitude `min(1, |min(1, loss_side)|)` times
///   1/7.5 m (`arc::set_curvature_gain`); equal sides (within `ROTATION_TIE`): none.
pub fn arc_gains(a: &Alignment) -> Gains {
    let loss = a.loss();
    if loss.is_nan() || loss < LOSS_THRESHOLD {
        return Gains {
            translation: 1.0,
            curvature: 0.0,
        };
    }
    let scale = |loss: f32| loss.min(1.0).abs().min(1.0);
    let curvature = if a.west > a.east + ROTATION_TIE {
        -MAX_CURVATURE * scale(a.west)
    } else if a.east > a.west + ROTATION_TIE {
        MAX_CURVATURE * scale(a.east)
    } else {
        0.0
    };
    let ratio = a.virt_north / a.phys_north.max(1e-3);
    let translation = if ratio.is_finite() {
        ratio.clamp(MIN_TRANSLATION, MAX_TRANSLATION)
    } else {
        1.0
    };
    Gains {
        translation,
        curvature,
    }
}

/// ARC's rotation gain while the user turns in place (section 4.2; authors' `arc::set_gains`:
/// a turn that worsens the alignment is slowed, one that improves it sped up). Our turns are
/// known ahead (`ctx.turning()`, the virtual turn still to go), so instead of the frame-to-
/// frame change of the misalignment we compare it now and after the rest of the turn taken
/// without gain: worse -> less physical turn (`g_R` = 1.24), else more (`g_R` = 0.67).
/// Under `LOSS_THRESHOLD` now: 1. The authors' smoothing (0.875 of a previous gain that their
/// code never updates) is left out, as in OpenRDW2's port.
pub fn arc_rotation_gain(ctx: &Context) -> f32 {
    let Some(turn) = ctx.turning().filter(|t| t.is_finite() && t.abs() > 1e-6) else {
        return 1.0;
    };
    let now = alignment_of(ctx).loss();
    if now.is_nan() || now < LOSS_THRESHOLD {
        return 1.0;
    }
    let u = ctx.user();
    let after = alignment(
        ctx.space(),
        u.phys_pos,
        u.phys_heading + turn,
        ctx.virtual_layout(),
        u.virt_pos,
        u.virt_heading + turn,
    )
    .loss();
    if after > now + ROTATION_TIE {
        MAX_ROTATION
    } else {
        MIN_ROTATION
    }
}

/// The unit normal pointing from the nearest wall or obstacle edge to `p` (None when `p` lies
/// on it): `apf::nearest_surface`'s, the one rule the resets share.
pub fn nearest_normal(space: &Space, p: Vec2) -> Option<Vec2> {
    let (_, d, n) = crate::geom::nearest::nearest_surface(space, p);
    (d * d >= crate::geom::nearest::ON_SURFACE2).then_some(n)
}

/// ARC's reset (section 4.3; authors' `reset_to_forward_distance::reset`): of 20 headings
/// evenly around the circle (from +x), keep those facing away from the nearest obstacle
/// (positive dot product with its normal) and not blocked; face the one whose physical
/// distance ahead is at least the virtual distance ahead and nearest it; if none is that
/// long, the one nearest it from below. Nothing usable: T2F.
#[derive(Clone, Copy, Debug, Default)]
pub struct ArcReset;

impl ResetPolicy for ArcReset {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        let u = ctx.user();
        let space = ctx.space();
        let virt_north = distance(
            ctx.virtual_layout(),
            u.virt_pos,
            u.virt_heading,
            OPEN_DISTANCE,
        );
        // Facing into the wall is what triggered the reset: without a normal, away from it.
        let normal = nearest_normal(space, u.phys_pos).unwrap_or(-u.phys_dir());
        let pmax = (space.diagonal() * 2.0).max(1.0);
        let mut over: Option<(f32, f32)> = None;
        let mut under: Option<(f32, f32)> = None;
        for k in 0..RESET_SAMPLES {
            let a = TAU * k as f32 / RESET_SAMPLES as f32;
            let d = dir(a);
            if d.dot(normal) < 1e-6 {
                continue;
            }
            if space.free_length(u.phys_pos, d, ctx.reset_buffer(), STEP + 1e-3) < STEP + 1e-3 {
                continue;
            }
            let phys = distance(Some(space), u.phys_pos, a, pmax);
            let diff = (phys - virt_north).abs();
            let slot = if phys >= virt_north {
                &mut over
            } else {
                &mut under
            };
            if slot.is_none_or(|(_, best)| diff < best) {
                *slot = Some((a, diff));
            }
        }
        Ok(match over.or(under) {
            Some((a, _)) => wrap_angle(a),
            None => space.furthest_free(u.phys_pos, ctx.reset_buffer()).0,
        })
    }
}

/// ARC as one redirector: `arc_gains` while walking, `arc_rotation_gain` while turning in
/// place, `ArcReset` at a reset.
#[derive(Clone, Copy, Debug, Default)]
pub struct ArcRedirector;

impl Redirector for ArcRedirector {
    fn translation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(arc_gains(&alignment_of(ctx)).translation)
    }
    fn curvature_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(arc_gains(&alignment_of(ctx)).curvature)
    }
    fn gains(&mut self, ctx: &Context) -> Result<Gains, Error> {
        Ok(arc_gains(&alignment_of(ctx)))
    }
    fn rotation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(arc_rotation_gain(ctx))
    }
    fn reset_heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        ArcReset.heading(ctx)
    }
}

pub(crate) fn register(r: &mut Registry) {
    const CITE: &str = "Williams, Bera & Manocha 2021 (IEEE TVCG 27(5), arXiv 2101.04912)";
    r.register_redirector(
        Info::new(
            "arc",
            "align physical with virtual distances ahead, left and right (gains and reset)",
            CITE,
        ),
        || Box::new(ArcRedirector),
    );
    r.register_part(
        Slot::Reset,
        Info::new(
            "arc",
            "face the direction whose physical distance best matches the virtual one ahead",
            CITE,
        ),
        || crate::registry::Part::Reset(Box::new(ArcReset)),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::space::RoomShape;
    use crate::sim::{Pose, User};
    use std::collections::VecDeque;

    fn room(w: f32, d: f32) -> Space {
        Space::new(&RoomShape::Rect { width: w, depth: d }).unwrap()
    }

    fn user(phys: Vec2, ph_deg: f32, virt: Vec2, vh_deg: f32) -> User {
        let mut u = User::at(phys, ph_deg.to_radians());
        u.virt_pos = virt;
        u.virt_heading = vh_deg.to_radians();
        u
    }

    const H: &VecDeque<Pose> = &VecDeque::new();

    #[test]
    fn alignment_room_vs_corridor() {
        // Physical: 10 x 10 room, user at (0,0) facing +x: 5 m ahead, 5 m left, 5 m right.
        // Virtual: 20 x 4 corridor, user at (4.5, 1) facing +x: 10 - 4.5 = 5.5 m ahead,
        // 2 - 1 = 1 m left, 1 + 2 = 3 m right.
        // north = 5 - 5.5 = -0.5, west = 5 - 1 = 4, east = 5 - 3 = 2; loss 6.5.
        let (p, v) = (room(10.0, 10.0), room(20.0, 4.0));
        let u = user(Vec2::ZERO, 0.0, Vec2::new(4.5, 1.0), 0.0);
        let ctx = Context::new(&u, &p, 0.0, 0, (1.0, 0.0), H).with_virtual(Some(&v));
        let a = alignment_of(&ctx);
        assert!((a.north + 0.5).abs() < 1e-4, "{a:?}");
        assert!(
            (a.west - 4.0).abs() < 1e-4 && (a.east - 2.0).abs() < 1e-4,
            "{a:?}"
        );
        assert!((a.loss() - 6.5).abs() < 1e-4);
        // g_T = 5.5 / 5 = 1.1 (inside [0.86, 1.26]); west > east: curve left at full
        // strength (min(1, 4) = 1): g_C = -1/7.5.
        let g = arc_gains(&a);
        assert!((g.translation - 1.1).abs() < 1e-4, "{g:?}");
        assert!((g.curvature + MAX_CURVATURE).abs() < 1e-7, "{g:?}");
        // Virtual at (0, 0) in the corridor: ahead 10 vs 5 -> 10 / 5 = 2, clamped to 1.26;
        // left and right both 2 m: west = east = 3, no curvature.
        let u = user(Vec2::ZERO, 0.0, Vec2::ZERO, 0.0);
        let ctx = Context::new(&u, &p, 0.0, 0, (1.0, 0.0), H).with_virtual(Some(&v));
        let g = arc_gains(&alignment_of(&ctx));
        assert_eq!(g.translation, MAX_TRANSLATION);
        assert_eq!(g.curvature, 0.0);
    }

    #[test]
    fn curvature_scales_with_small_misalignment() {
        // Both 10 x 10; virtual user at (0, 0.5): ahead 5 vs 5, left 5 vs 4.5 (west 0.5),
        // right 5 vs 5.5 (east -0.5). Loss 1. Left at half strength: -0.5/7.5; g_T = 1.
        let s = room(10.0, 10.0);
        let u = user(Vec2::ZERO, 0.0, Vec2::new(0.0, 0.5), 0.0);
        let ctx = Context::new(&u, &s, 0.0, 0, (1.0, 0.0), H).with_virtual(Some(&s));
        let g = arc_gains(&alignment_of(&ctx));
        assert!((g.curvature + 0.5 * MAX_CURVATURE).abs() < 1e-5, "{g:?}");
        assert!((g.translation - 1.0).abs() < 1e-5, "{g:?}");
        // Perfectly aligned (same pose, same room): loss 0 < 0.1, no gains at all.
        let u = user(Vec2::new(1.0, 2.0), 30.0, Vec2::new(1.0, 2.0), 30.0);
        let ctx = Context::new(&u, &s, 0.0, 0, (1.0, 0.0), H).with_virtual(Some(&s));
        assert_eq!(
            arc_gains(&alignment_of(&ctx)),
            Gains {
                translation: 1.0,
                curvature: 0.0
            }
        );
    }

    #[test]
    fn open_plane_curves_to_the_roomier_side() {
        // No virtual layout: virtual distances 1000 m. At (0, 3) facing +x in 10 x 10, the
        // left has 2 m, the right 8 m: east = 8 - 1000 > west = 2 - 1000 -> curve right,
        // |min(1, -992)| = 992 -> capped at 1: g_C = +1/7.5; g_T = 1000 / 5 -> 1.26.
        let s = room(10.0, 10.0);
        let u = user(Vec2::new(0.0, 3.0), 0.0, Vec2::ZERO, 0.0);
        let ctx = Context::new(&u, &s, 0.0, 0, (1.0, 0.0), H);
        let g = arc_gains(&alignment_of(&ctx));
        assert_eq!(g.curvature, MAX_CURVATURE);
        assert_eq!(g.translation, MAX_TRANSLATION);
    }

    #[test]
    fn reset_by_hand() {
        // Physical user at (4.9, 0.5) in 10 x 10, at the east wall (normal -x); virtual: 8 m
        // free ahead (20 x 4 corridor, user at (2, 0) facing +x). Headings facing away from
        // the wall (cos < 0): 108 ... 252 degrees in steps of 18. Physical distances:
        // 180: 9.9; 162 and 198: 9.9 / cos 18 = 10.41 (z stays within +-5); 144: up to
        // z = 5 at 4.5 / sin 36 = 7.66; 216: down to z = -5 at 5.5 / sin 36 = 9.36; 126,
        // 108, 234, 252 are shorter than 8 (5.56, 4.73, 6.80, 5.78).
        // At least 8 and nearest 8: 216 degrees (9.36 - 8 = 1.36), wrapped to -144 degrees.
        let (p, v) = (room(10.0, 10.0), room(20.0, 4.0));
        let u = user(Vec2::new(4.9, 0.5), 0.0, Vec2::new(2.0, 0.0), 0.0);
        let ctx = Context::new(&u, &p, 0.0, 0, (1.0, 0.0), H).with_virtual(Some(&v));
        let h = ArcReset.heading(&ctx).unwrap();
        assert!(
            (h - (-144f32).to_radians()).abs() < 1e-4,
            "{}",
            h.to_degrees()
        );
        // Virtual 19.5 m ahead: nothing reaches it; the nearest from below is the longest,
        // 162 degrees (10.41, the first of the tie with 198 in sampling order).
        let u = user(Vec2::new(4.9, 0.5), 0.0, Vec2::new(-9.5, 0.0), 0.0);
        let ctx = Context::new(&u, &p, 0.0, 0, (1.0, 0.0), H).with_virtual(Some(&v));
        let h = ArcReset.heading(&ctx).unwrap();
        let d = p.ray(u.phys_pos, h, 100.0);
        assert!((d - 9.9 / 18f32.to_radians().cos()).abs() < 1e-2, "{d}");
    }

    #[test]
    fn rotation_gain_follows_the_alignment() {
        // Same room both sides, physical user at (0, 3) facing +x, virtual at (0, 3) facing
        // -x: misaligned (left/right swapped: west = 2 - 8 = -6, east = 6, north = 0), loss
        // 12. A virtual turn of +180 degrees taken as is brings the physical heading to -x
        // and the virtual to +x: still swapped, loss 12, not worse -> turn more physically
        // (0.67).
        let s = room(10.0, 10.0);
        let u = user(Vec2::new(0.0, 3.0), 0.0, Vec2::new(0.0, 3.0), 180.0);
        let ctx = Context::new(&u, &s, 0.0, 0, (1.0, 0.0), H)
            .with_virtual(Some(&s))
            .with_turn(Some(std::f32::consts::PI));
        assert_eq!(arc_rotation_gain(&ctx), MIN_ROTATION);
        // Aligned now (loss 0): no rotation gain.
        let u = user(Vec2::new(0.0, 3.0), 0.0, Vec2::new(0.0, 3.0), 0.0);
        let ctx = Context::new(&u, &s, 0.0, 0, (1.0, 0.0), H)
            .with_virtual(Some(&s))
            .with_turn(Some(1.0));
        assert_eq!(arc_rotation_gain(&ctx), 1.0);
        // Physical (0,3) facing +x, virtual (0,2) facing +x: north 5 vs 5, west 2 vs 3,
        // east 8 vs 7: loss 2. Turning both by +90 degrees: north 2 vs 3, west 5 vs 5, east 5
        // vs 5 (the 10 x 10 room seen from x = 0): loss 1, better -> 0.67. By -90: north 8
        // vs 7, west 5 vs 5, east 5 vs 5: loss 1, better too. Turning by 180: north 5 vs 5,
        // west 8 vs 7, east 2 vs 3: loss 2, not worse -> 0.67.
        let u = user(Vec2::new(0.0, 3.0), 0.0, Vec2::new(0.0, 2.0), 0.0);
        for turn in [90f32, -90.0, 180.0] {
            let ctx = Context::new(&u, &s, 0.0, 0, (1.0, 0.0), H)
                .with_virtual(Some(&s))
                .with_turn(Some(turn.to_radians()));
            assert_eq!(arc_rotation_gain(&ctx), MIN_ROTATION, "{turn}");
        }
        // Physical (0,3) facing +y: north 2, west 5, east 5; virtual (0,2) facing +y: north
        // 3, west 5, east 5: loss 1. Turning by -90 (to +x): north 5 vs 5, west 2 vs 3,
        // east 8 vs 7: loss 2, worse -> slowed: 1.24.
        let u = user(Vec2::new(0.0, 3.0), 90.0, Vec2::new(0.0, 2.0), 90.0);
        let ctx = Context::new(&u, &s, 0.0, 0, (1.0, 0.0), H)
            .with_virtual(Some(&s))
            .with_turn(Some(-FRAC_PI_2));
        assert_eq!(arc_rotation_gain(&ctx), MAX_ROTATION);
    }

    #[test]
    fn degenerate_poses_give_finite_gains() {
        let s = room(10.0, 10.0);
        for (p, v) in [
            (Vec2::new(5.0, 5.0), Vec2::new(5.0, 5.0)),
            (Vec2::new(5.0, 0.0), Vec2::new(50.0, 0.0)),
            (Vec2::ZERO, Vec2::NAN),
        ] {
            let u = user(p, 45.0, v, 0.0);
            let ctx = Context::new(&u, &s, 0.0, 0, (1.0, 0.0), H)
                .with_virtual(Some(&s))
                .with_turn(Some(1.0));
            let g = arc_gains(&alignment_of(&ctx));
            assert!(
                g.translation.is_finite() && g.curvature.is_finite(),
                "{g:?}"
            );
            assert!(arc_rotation_gain(&ctx).is_finite());
            assert!(ArcReset.heading(&ctx).unwrap().is_finite());
        }
    }

    const NAME: &str = "arc";

    /// Steps per second, release build: `cargo test --release -p rdw-core --lib NAME_speed
    /// -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn speed() {
        let s =
            crate::testing::paper_room(&crate::scenario::ControllerSpec::whole(NAME), 1_000_000);
        let (rate, j) = crate::testing::steps_per_second(&s, 0, 100_000);
        println!("{NAME}: {rate:.0} steps/s, {:?}", j.summary());
    }
}
