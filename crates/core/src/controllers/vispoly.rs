//! The Vis-Poly redirector of Williams, Bera & Manocha, "Redirected Walking in Static and
//! Dynamic Scenes Using Visibility Polygons" (IEEE TVCG 27(11), 2021): the physical and the
//! virtual visibility polygons (`geom::visibility`) compared slice by slice.

use crate::sim::Context;

use crate::error::Error;
use crate::geom::math::{dir, signed_angle};
use crate::geom::visibility::{
    MAX_SWEEP_POINTS, OPEN_HALF_SIDE, Scene, Slice, active_slice, most_similar_slice, slices,
};
use crate::registry::{Info, Registry};
use crate::sim::redirector::{Gains, Redirector};
use crate::units::{MAX_CURVATURE, MAX_ROTATION, MAX_TRANSLATION, MIN_ROTATION, MIN_TRANSLATION};
use glam::Vec2;
/// What Vis-Poly decides at one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VisPolyDecision {
    pub gains: Gains,
    /// The physical steering target: the user's position plus the chosen slice's bisector.
    pub target: Vec2,
}

/// Vis-Poly (Williams, Bera & Manocha 2021, section 5): compute the visibility polygons of
/// the user in the physical and the virtual space, take the virtual slice the user walks into,
/// find the physical slice (ahead of the user) most like it by area, and steer toward that
/// slice's bisector at the full curvature gain (1/7.5 m), as the authors' simulator does
/// (`vis_poly_rdw::set_gains`); the translation gain is the ratio of the two active slices'
/// heights, as ARC's is of the forward distances; while the user turns, a turn toward the
/// target is sped up physically and a turn away slowed. The reset is ARC's
/// (`arc::ArcReset`, the same authors' alignment reset).
///
/// Conventions: the authors' simulator applies its gains as physical over virtual motion; ours
/// are virtual over physical (`g_T`, `g_R`), so its `phys / virt` translation gain is our
/// `virt / phys`, its maximum rotation gain (turn more physically) our minimum.
/// With no virtual layout the virtual polygon is a square of half side `OPEN_HALF_SIDE`
/// around the user.
#[derive(Default)]
pub struct VisPoly {
    phys: Scene,
    virt: Scene,
    poly: Vec<Vec2>,
    phys_slices: Vec<Slice>,
    virt_slices: Vec<Slice>,
    /// The physical position (bits) `phys_slices` are of, while `phys` is unchanged.
    phys_at: Option<[u32; 2]>,
    /// The virtual position (bits) `virt_angles` and `virt_clearance` are of, while `virt`
    /// is unchanged (and the open plane's square is centred there).
    virt_at: Option<[u32; 2]>,
    virt_angles: Vec<f32>,
    virt_clearance: f32,
    angles: Vec<f32>,
    seq: Vec<(Vec2, bool)>,
    reset: crate::controllers::arc::ArcReset,
}

fn bits(p: Vec2) -> [u32; 2] {
    [p.x.to_bits(), p.y.to_bits()]
}

impl VisPoly {
    /// Builds the scenes the context's spaces need, refusing one whose sweep would make a
    /// step slower than 1 ms (`MAX_SWEEP_POINTS`).
    fn scenes(&mut self, ctx: &Context) -> Result<(), Error> {
        let too_many = |field: &str, scene: &Scene| {
            let n = scene.sweep_points();
            (n > MAX_SWEEP_POINTS).then(|| {
                Error::invalid(
                    field,
                    format!(
                        "has {n} corners and edge crossings; vis-poly sweeps them all at each step, at most {MAX_SWEEP_POINTS}"
                    ),
                )
            })
        };
        if !self.phys.matches(ctx.space()) {
            self.phys = Scene::of(ctx.space());
            self.phys_at = None;
        }
        if let Some(e) = too_many("room", &self.phys) {
            return Err(e);
        }
        let at = bits(ctx.user().virt_pos);
        match ctx.virtual_layout() {
            Some(v) => {
                if !self.virt.matches(v) {
                    self.virt = Scene::of(v);
                    self.virt_at = None;
                }
                if let Some(e) = too_many("virtual", &self.virt) {
                    return Err(e);
                }
            }
            None => {
                // The square depends on the position only; `matches` is false for it.
                if self.virt_at != Some(at) || self.virt.matches_any() {
                    self.virt = Scene::square(ctx.user().virt_pos, OPEN_HALF_SIDE);
                    self.virt_at = None;
                }
            }
        }
        Ok(())
    }

    /// The virtual active slice at the context's pose, as `active_slice` picks it among the
    /// slices of the whole virtual polygon.
    fn virtual_slice(&mut self, p: Vec2, h: Vec2) -> Option<Slice> {
        if self.virt_at != Some(bits(p)) {
            if p.is_finite() {
                self.virt.angles(p, &mut self.virt_angles);
            } else {
                self.virt_angles.clear();
            }
            self.virt_clearance = self.virt.clearance(p);
            self.virt_at = Some(bits(p));
        }
        if let Some(s) = self.virt.local_active_slice(
            p,
            h,
            &self.virt_angles,
            &mut self.seq,
            self.virt_clearance,
        ) {
            return Some(s);
        }
        self.virt
            .visibility_polygon_with(p, &mut self.poly, &mut self.angles);
        slices(p, &self.poly, &mut self.virt_slices);
        active_slice(p, h, &self.virt_slices).map(|i| self.virt_slices[i])
    }

    /// The decision at the context's pose (gains before the step's clamping, finite); an
    /// error for a room or layout of more than `MAX_SWEEP_POINTS` corners.
    pub fn decide(&mut self, ctx: &Context) -> Result<VisPolyDecision, Error> {
        self.scenes(ctx)?;
        let u = ctx.user();
        let neutral = VisPolyDecision {
            gains: Gains {
                translation: 1.0,
                curvature: 0.0,
            },
            target: u.phys_pos + u.phys_dir(),
        };
        let vdir = dir(u.virt_heading);
        let va = self.virtual_slice(u.virt_pos, vdir);
        if self.phys_at != Some(bits(u.phys_pos)) {
            self.phys
                .visibility_polygon_with(u.phys_pos, &mut self.poly, &mut self.angles);
            slices(u.phys_pos, &self.poly, &mut self.phys_slices);
            self.phys_at = Some(bits(u.phys_pos));
        }
        let pdir = u.phys_dir();
        let (Some(va), Some(pa)) = (va, active_slice(u.phys_pos, pdir, &self.phys_slices)) else {
            return Ok(neutral);
        };
        let Some(best) = most_similar_slice(pdir, va.area, &self.phys_slices) else {
            return Ok(neutral);
        };
        let bis = self.phys_slices[best].bisector;
        let turn = signed_angle(pdir, bis);
        // Counter-clockwise (left) is negative g_C.
        let curvature = if turn > 1e-6 {
            -MAX_CURVATURE
        } else if turn < -1e-6 {
            MAX_CURVATURE
        } else {
            0.0
        };
        let hp = self.phys_slices[pa].height.max(1e-3);
        let ratio = va.height / hp;
        let translation = if ratio.is_finite() {
            ratio.clamp(MIN_TRANSLATION, MAX_TRANSLATION)
        } else {
            1.0
        };
        Ok(VisPolyDecision {
            gains: Gains {
                translation,
                curvature,
            },
            target: u.phys_pos + bis,
        })
    }
}

impl Redirector for VisPoly {
    fn translation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(self.decide(ctx)?.gains.translation)
    }
    fn curvature_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(self.decide(ctx)?.gains.curvature)
    }
    fn gains(&mut self, ctx: &Context) -> Result<Gains, Error> {
        Ok(self.decide(ctx)?.gains)
    }
    fn rotation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        let Some(turn) = ctx.turning().filter(|t| t.abs() > 1e-6) else {
            return Ok(1.0);
        };
        let d = self.decide(ctx)?;
        let u = ctx.user();
        let to_target = signed_angle(u.phys_dir(), d.target - u.phys_pos);
        // Toward the target: turn more physically (g_R < 1); away: less.
        Ok(if to_target * turn > 0.0 {
            MIN_ROTATION
        } else {
            MAX_ROTATION
        })
    }
    fn reset_heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        use crate::sim::ResetPolicy;
        self.reset.heading(ctx)
    }
    fn restart(&mut self) {
        *self = Self::default();
    }
}

pub(crate) fn register(r: &mut Registry) {
    r.register_redirector(
        Info::new(
            "vis-poly",
            "steer toward the physical visibility-polygon slice most like the virtual one ahead",
            "Williams, Bera & Manocha 2021 (IEEE TVCG 27(11))",
        ),
        || Box::new(VisPoly::default()),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::geom::Obstacle;
    use crate::sim::{Pose, User};
    use std::collections::VecDeque;

    use crate::testing::{near, rect_room as room};

    #[test]
    fn steers_toward_the_similar_slice() {
        // Physical: the room and box above, user at the origin facing +x (into the box's
        // 2 m^2 slice). Virtual: a 20 x 4 corridor, user at its middle facing +x: the active
        // virtual slice runs from (10,-2) to (10,2), area 10 x 4 / 2 = 20, height 10.
        // Physical slices ahead: (5,-5)-(5,-2.5) area 6.25, (5,-2.5)-(2,-1) area 0,
        // (2,-1)-(2,1) area 2, (2,1)-(5,2.5) area 0, (5,2.5)-(5,5) area 6.25; the slices
        // (-5,-5)-(5,-5) and (5,5)-(-5,5) (area 25 each, bisectors -90 and +90 degrees) are
        // ahead too (dot 0). |25 - 20| = 5 is the nearest: the first in order, bisector -y,
        // a turn to the right: positive g_C. Translation: 10 / 2 = 5 -> clamped 1.26.
        let mut s = room(10.0, 10.0);
        s.set_obstacles(vec![Obstacle::rect(
            Vec2::new(3.0, 0.0),
            Vec2::new(1.0, 1.0),
        )])
        .unwrap();
        let v = room(20.0, 4.0);
        let u = User::at(Vec2::ZERO, 0.0);
        let h: VecDeque<Pose> = VecDeque::new();
        let ctx = Context::new(&u, &s, 0.0, 0, (1.0, 0.0), &h).with_virtual(Some(&v));
        let mut vp = VisPoly::default();
        let d = vp.decide(&ctx).unwrap();
        assert!(near(d.target, Vec2::new(0.0, -1.0)), "{}", d.target);
        assert_eq!(d.gains.curvature, MAX_CURVATURE);
        assert!((d.gains.translation - MAX_TRANSLATION).abs() < 1e-6);
        // Turning left (away from the target on the right): slowed, g_R = 1.24.
        let ctx = ctx.with_turn(Some(0.5));
        assert_eq!(vp.rotation_gain(&ctx).unwrap(), MAX_ROTATION);
        let ctx2 = Context::new(&u, &s, 0.0, 0, (1.0, 0.0), &h)
            .with_virtual(Some(&v))
            .with_turn(Some(-0.5));
        assert_eq!(vp.rotation_gain(&ctx2).unwrap(), MIN_ROTATION);
    }

    /// Issue 29: a room whose sweep would take over 1 ms a step is refused at the first
    /// step, naming the room; the largest shipped layouts are not.
    #[test]
    fn refuses_a_room_too_large_to_sweep() {
        let spec = crate::scenario::ControllerSpec::whole(NAME);
        let mut j = Registry::builtin()
            .journey(&crate::scenario::presets::largest_room(spec.clone()))
            .unwrap();
        let e = j.step(&mut ()).unwrap_err().to_string();
        assert!(e.contains("room") && e.contains("at most 512"), "{e}");
        for world in crate::scenario::presets::virtual_presets() {
            let mut s = crate::testing::paper_room(&spec, 20);
            s.virtual_world = crate::scenario::VirtualSpec::Preset(world.clone());
            let scene = match crate::scenario::presets::preset(&world).unwrap() {
                Some(v) => Scene::of(&v),
                None => continue,
            };
            assert!(scene.sweep_points() <= MAX_SWEEP_POINTS / 2, "{world}");
            Registry::builtin()
                .journey(&s)
                .unwrap()
                .run(20, &mut ())
                .unwrap();
        }
    }

    /// No room file or golden scenario the repository ships is refused by the cap: each
    /// walks 50 steps with Vis-Poly.
    #[test]
    fn shipped_rooms_are_within_the_cap() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let mut walked = 0;
        for dir in ["rooms", "tests/scenarios"] {
            for entry in std::fs::read_dir(root.join(dir)).unwrap() {
                let path = entry.unwrap().path();
                if path.extension().is_none_or(|e| e != "toml") {
                    continue;
                }
                let text = std::fs::read_to_string(&path).unwrap();
                let mut s = crate::scenario::Scenario::default()
                    .with_room_file(&text)
                    .unwrap();
                s.controller = crate::scenario::ControllerSpec::whole(NAME);
                let mut j = Registry::builtin().journey(&s).unwrap();
                j.run(50, &mut ())
                    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                walked += 1;
            }
        }
        assert!(walked >= 9, "{walked}");
    }

    const NAME: &str = "vis-poly";

    /// Steps per second in every virtual preset, release build: `cargo test --release -p
    /// rdw-core --lib vispoly::tests::speed -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn speed() {
        for world in crate::scenario::presets::virtual_presets() {
            let mut s = crate::testing::paper_room(
                &crate::scenario::ControllerSpec::whole(NAME),
                1_000_000,
            );
            s.virtual_world = crate::scenario::VirtualSpec::Preset(world.clone());
            let (rate, _) = crate::testing::steps_per_second(&s, 0, 100_000);
            println!("{NAME} {world}: {rate:.0} steps/s");
        }
    }
}
