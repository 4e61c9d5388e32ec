//! Redirection controllers as three parts (paper section "Heuristic Algorithms"): a
//! translation gain, a reset policy and a curvature gain. Each part is a small trait so any of
//! them can be a heuristic or an RL policy; `redirector::Parts` joins three into a redirector.

use crate::error::Error;
use crate::math::{angle_of, dir, rotate, signed_angle};
use crate::rl::RAYS;
use crate::space::Space;
use glam::Vec2;
use std::cell::OnceCell;
use std::collections::VecDeque;
use std::f32::consts::{FRAC_PI_2, PI};

/// Smallest translation gain (Steinicke et al. 2010's detection threshold).
pub const MIN_TRANSLATION: f32 = 0.86;
/// Largest translation gain.
pub const MAX_TRANSLATION: f32 = 1.26;
/// Largest curvature gain magnitude, per metre: a 7.5 m radius.
pub const MAX_CURVATURE: f32 = 1.0 / 7.5;
/// Smallest rotation gain `g_R` (virtual over physical turn; Steinicke et al. 2010's
/// detection thresholds: a turn may be scaled by 0.67 to 1.24 unnoticed).
pub const MIN_ROTATION: f32 = 0.67;
/// Largest rotation gain `g_R`.
pub const MAX_ROTATION: f32 = 1.24;

/// The simulated user: physical and virtual poses and the current virtual target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct User {
    pub phys_pos: Vec2,
    /// Physical heading, radians counter-clockwise from +x, in (-pi, pi]. Set it with
    /// `set_phys_heading`, which keeps `phys_dir` in step.
    pub phys_heading: f32,
    /// Unit vector of `phys_heading`, cached: every part reads it each step.
    pub phys_dir: Vec2,
    pub virt_pos: Vec2,
    pub virt_heading: f32,
    /// The current virtual target.
    pub target: Vec2,
    /// Virtual distance left to the target.
    pub remaining: f32,
}

impl User {
    /// Unit vector of the physical heading.
    #[inline]
    pub fn phys_dir(&self) -> Vec2 {
        self.phys_dir
    }

    /// A user at `phys_pos` facing `phys_heading` (radians), at the virtual origin with no
    /// target yet (tests and tools that need a pose).
    pub fn at(phys_pos: Vec2, phys_heading: f32) -> Self {
        let mut u = User {
            phys_pos,
            phys_heading: 0.0,
            phys_dir: Vec2::X,
            virt_pos: Vec2::ZERO,
            virt_heading: 0.0,
            target: Vec2::ZERO,
            remaining: 0.0,
        };
        u.set_phys_heading(phys_heading);
        u
    }

    /// Sets the physical heading (wrapped to (-pi, pi]) and its unit vector.
    pub fn set_phys_heading(&mut self, a: f32) {
        self.phys_heading = crate::math::wrap_angle(a);
        self.phys_dir = dir(self.phys_heading);
    }
}

/// One remembered pose of the user (the context's history).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Steps walked when the pose was taken.
    pub step: u64,
    pub phys_pos: Vec2,
    pub phys_heading: f32,
    pub virt_pos: Vec2,
    pub virt_heading: f32,
}

impl Pose {
    /// The pose of `user` after `step` steps.
    pub fn of(user: &User, step: u64) -> Self {
        Pose {
            step,
            phys_pos: user.phys_pos,
            phys_heading: user.phys_heading,
            virt_pos: user.virt_pos,
            virt_heading: user.virt_heading,
        }
    }
}

/// Poses kept in the history: enough for Strauss et al.'s SRL state (the last 10 states, one
/// every 1/3 s, about 34 steps of 0.1 s).
pub const HISTORY: usize = 40;

/// Seconds one 0.1 m step takes (1 m/s, OpenRDW's simulated walking speed:
/// `GlobalConfiguration.translationSpeed = 1`).
pub const STEP_SECONDS: f64 = 0.1;
/// Angular speed (degrees per second) of a user who turns in place at a finite speed
/// (OpenRDW's simulated walker: `GlobalConfiguration.rotationSpeed = 90`).
pub const TURN_SPEED_DEG_S: f32 = 90.0;

/// What a decision may read. The fields are private so the type can grow without breaking
/// implementors; what is costly (the 60 ray distances) is computed on first read only.
pub struct Context<'a> {
    user: &'a User,
    space: &'a Space,
    virtual_layout: Option<&'a Space>,
    reset_buffer: f32,
    step: u64,
    time_s: Option<f64>,
    turning: Option<f32>,
    last_translation: f32,
    last_curvature: f32,
    last_rotation: f32,
    history: &'a VecDeque<Pose>,
    rays: OnceCell<[f32; RAYS]>,
}

impl<'a> Context<'a> {
    /// A context; the simulation builds one per decision (tests and tools may build their own).
    pub fn new(
        user: &'a User,
        space: &'a Space,
        reset_buffer: f32,
        step: u64,
        last_gains: (f32, f32),
        history: &'a VecDeque<Pose>,
    ) -> Self {
        Context {
            user,
            space,
            virtual_layout: None,
            reset_buffer,
            step,
            time_s: None,
            turning: None,
            last_translation: last_gains.0,
            last_curvature: last_gains.1,
            last_rotation: 1.0,
            history,
            rays: OnceCell::new(),
        }
    }
    /// The same context in a virtual world with walls (`virtual_layout`).
    pub fn with_virtual(mut self, layout: Option<&'a Space>) -> Self {
        self.virtual_layout = layout;
        self
    }
    /// The same context at simulated time `t` seconds (turns that take time make it differ
    /// from `step x STEP_SECONDS`).
    pub fn with_time(mut self, t: f64) -> Self {
        self.time_s = Some(t);
        self
    }
    /// The same context while the user turns in place, `turn` radians of virtual turn still
    /// to go (positive counter-clockwise).
    pub fn with_turn(mut self, turn: Option<f32>) -> Self {
        self.turning = turn;
        self
    }
    /// The same context with the rotation gain of the last turn tick.
    pub fn with_last_rotation(mut self, g: f32) -> Self {
        self.last_rotation = g;
        self
    }
    /// The user's physical and virtual poses and the current virtual target.
    pub fn user(&self) -> &'a User {
        self.user
    }
    /// The tracked (physical) space: room and obstacles.
    pub fn space(&self) -> &'a Space {
        self.space
    }
    /// The virtual layout (walls and obstacles of the virtual world, the same type as the
    /// tracked space); `None` on the open plane of the paper.
    pub fn virtual_layout(&self) -> Option<&'a Space> {
        self.virtual_layout
    }
    /// While the user turns in place toward a new target: the virtual turn still to go,
    /// radians, positive counter-clockwise (`None` while walking).
    pub fn turning(&self) -> Option<f32> {
        self.turning
    }
    /// Distance (m) from walls and obstacles at which a reset triggers.
    pub fn reset_buffer(&self) -> f32 {
        self.reset_buffer
    }
    /// Steps walked so far.
    pub fn step(&self) -> u64 {
        self.step
    }
    /// Simulated seconds so far: `STEP_SECONDS` per step plus the time of turns and resets
    /// when the user turns at a finite speed.
    pub fn time_s(&self) -> f64 {
        self.time_s.unwrap_or(self.step as f64 * STEP_SECONDS)
    }
    /// Translation gain applied at the previous step.
    pub fn last_translation(&self) -> f32 {
        self.last_translation
    }
    /// Curvature gain applied at the previous step.
    pub fn last_curvature(&self) -> f32 {
        self.last_curvature
    }
    /// Rotation gain applied at the last turn (1 before any).
    pub fn last_rotation(&self) -> f32 {
        self.last_rotation
    }
    /// The user's recent poses, oldest first, one per step (at most `HISTORY`); the current
    /// pose is `user()`.
    pub fn history(&self) -> &'a VecDeque<Pose> {
        self.history
    }
    /// The 60 range-finder distances of the RL observation (`rl::rays`), computed once.
    pub fn rays(&self) -> &[f32; RAYS] {
        self.rays
            .get_or_init(|| crate::rl::rays(self.space, self.user))
    }
    /// Vector from the user to the room centre.
    pub fn to_centre(&self) -> Vec2 {
        self.space.centre() - self.user.phys_pos
    }
}

/// Chooses the translation gain `g_T` (virtual over physical distance) each step.
pub trait TranslationGain: Send {
    fn gain(&mut self, ctx: &Context) -> Result<f32, Error>;
    /// Forgets any state (a new journey).
    fn restart(&mut self) {}
}

/// Chooses the curvature gain `g_C` (radians of physical turn per physical metre, positive
/// clockwise seen from above) each step. A steering method also scales turns in place
/// (`rotation_gain`, asked while `ctx.turning()` is some): in the field the two come together.
pub trait CurvatureGain: Send {
    fn gain(&mut self, ctx: &Context) -> Result<f32, Error>;
    /// `g_R` (virtual over physical turn) while the user turns in place; default 1.
    fn rotation_gain(&mut self, _ctx: &Context) -> Result<f32, Error> {
        Ok(1.0)
    }
    fn restart(&mut self) {}
}

/// Chooses the new physical heading (absolute, radians) at a reset.
pub trait ResetPolicy: Send {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error>;
    fn restart(&mut self) {}
}

// ---------------------------------------------------------------- translation gains

/// No translation gain: `g_T` = 1.
pub struct NoTranslation;
impl TranslationGain for NoTranslation {
    fn gain(&mut self, _: &Context) -> Result<f32, Error> {
        Ok(1.0)
    }
}

/// Center-based translation gain (CTG, Azmandian et al. 2015): 1.26 while walking away from
/// the centre (dot(to_centre, heading) < 0), else 1.
pub struct Ctg;
impl TranslationGain for Ctg {
    fn gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(if ctx.to_centre().dot(ctx.user().phys_dir()) < 0.0 {
            MAX_TRANSLATION
        } else {
            1.0
        })
    }
}

/// Advanced CTG (ACTG, the paper's Algorithm 1): `g_T = 1.06 - 0.2 cos(alpha)`, alpha the angle
/// between the heading and the direction to the centre; 1.06 at the centre itself.
pub struct Actg;
impl TranslationGain for Actg {
    fn gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        let c = ctx.to_centre();
        let len = c.length();
        let cos = if len < 1e-6 {
            0.0
        } else {
            c.dot(ctx.user().phys_dir()) / len
        };
        Ok(1.06 - 0.2 * cos)
    }
}

/// Maps an action in [-1, 1] (clipped) to a translation gain.
pub fn translation_from_action(a: f32) -> f32 {
    1.06 + 0.2 * a.clamp(-1.0, 1.0)
}

// ---------------------------------------------------------------- reset policies

/// 2:1 turn (Williams et al. 2007): turn 180 degrees physically.
pub struct TwoToOne;
impl ResetPolicy for TwoToOne {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(ctx.user().phys_heading + PI)
    }
}

/// Turn-to-centre (T2C; Peck et al. 2010's "to-center"): face the room centre.
pub struct TurnToCentre;
impl ResetPolicy for TurnToCentre {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        let c = ctx.to_centre();
        Ok(if c.length_squared() < 1e-12 {
            ctx.user().phys_heading + PI
        } else {
            angle_of(c)
        })
    }
}

/// To-corner: face the room corner (boundary vertex) farthest from the user.
pub struct TurnToCorner;
impl ResetPolicy for TurnToCorner {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        let p = ctx.user().phys_pos;
        let far = ctx.space().boundary().iter().copied().fold(p, |best, v| {
            if (v - p).length_squared() > (best - p).length_squared() {
                v
            } else {
                best
            }
        });
        Ok(angle_of(far - p))
    }
}

/// Turn-to-furthest (T2F, the paper's proposal): face the direction with the longest free
/// straight line from the user, walls and obstacles included.
pub struct TurnToFurthest;
impl ResetPolicy for TurnToFurthest {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(ctx
            .space
            .furthest_free(ctx.user().phys_pos, ctx.reset_buffer())
            .0)
    }
}

/// Maps an action in [-1, 1] (clipped) to a reset turn, radians counter-clockwise.
pub fn reset_turn_from_action(a: f32) -> f32 {
    PI * a.clamp(-1.0, 1.0)
}

// ---------------------------------------------------------------- curvature gains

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
    temp_target: Option<Vec2>,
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

/// Maps an action in [-1, 1] (clipped) to a curvature gain.
pub fn curvature_from_action(a: f32) -> f32 {
    MAX_CURVATURE * a.clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::{Obstacle, RoomShape};

    fn room() -> Space {
        Space::new(&RoomShape::Rect {
            width: 15.0,
            depth: 15.0,
        })
        .unwrap()
    }

    fn user(pos: Vec2, heading_deg: f32) -> User {
        User::at(pos, heading_deg.to_radians())
    }

    const NO_HISTORY: &VecDeque<Pose> = &VecDeque::new();

    fn ctx<'a>(u: &'a User, s: &'a Space) -> Context<'a> {
        Context::new(u, s, 0.0, 0, (1.0, 0.0), NO_HISTORY)
    }

    #[test]
    fn actg_by_hand() {
        let s = room();
        // User at (5, 0): the centre is at 180 degrees.
        for (heading, want) in [(180.0, 0.86), (90.0, 1.06), (0.0, 1.26)] {
            let u = user(Vec2::new(5.0, 0.0), heading);
            let g = Actg.gain(&ctx(&u, &s)).unwrap();
            assert!((g - want).abs() < 1e-5, "heading {heading}: {g} != {want}");
        }
    }

    #[test]
    fn ctg_by_hand() {
        let s = room();
        let away = user(Vec2::new(5.0, 0.0), 10.0);
        let toward = user(Vec2::new(5.0, 0.0), 170.0);
        assert_eq!(Ctg.gain(&ctx(&away, &s)).unwrap(), 1.26);
        assert_eq!(Ctg.gain(&ctx(&toward, &s)).unwrap(), 1.0);
    }

    #[test]
    fn two_to_one_turns_180() {
        let s = room();
        let u = user(Vec2::new(7.0, 0.0), 0.0);
        let h = TwoToOne.heading(&ctx(&u, &s)).unwrap();
        assert!((crate::math::wrap_angle(h) - PI).abs() < 1e-5);
    }

    #[test]
    fn t2c_faces_centre_and_corner_faces_far_corner() {
        let s = room();
        let u = user(Vec2::new(7.0, 7.0), 0.0);
        let h = TurnToCentre.heading(&ctx(&u, &s)).unwrap();
        assert!((h - (-0.75 * PI)).abs() < 1e-5, "{h}");
        let u = user(Vec2::new(7.0, 3.0), 0.0);
        let h = TurnToCorner.heading(&ctx(&u, &s)).unwrap();
        let want = angle_of(Vec2::new(-7.5, -7.5) - Vec2::new(7.0, 3.0));
        assert!((h - want).abs() < 1e-5, "{h} vs {want}");
    }

    #[test]
    fn t2f_picks_the_open_direction() {
        // User at the east wall; an obstacle covers the west and the centre. T2F must not
        // face the centre (blocked at 2.25 m) but a long free line past the obstacle.
        let mut s = room();
        s.set_obstacles(vec![Obstacle::rect(
            Vec2::new(0.0, 0.0),
            Vec2::new(3.0, 3.0),
        )])
        .unwrap();
        let u = user(Vec2::new(7.0, 0.0), 0.0);
        let c = ctx(&u, &s);
        let h = TurnToFurthest.heading(&c).unwrap();
        let free = s.ray(u.phys_pos, h, 100.0);
        assert!(free > 12.0, "free line {free} at {} deg", h.to_degrees());
        assert!(s.ray(u.phys_pos, PI, 100.0) < 4.1);
        // It also beats every direction of a 0.5-degree scan.
        let best_scan = (0..720)
            .map(|k| s.ray(u.phys_pos, (k as f32 * 0.5).to_radians(), 100.0))
            .fold(0.0, f32::max);
        assert!(free >= best_scan - 1e-3, "{free} < {best_scan}");
    }

    /// The gain once smoothing has settled at a fixed pose.
    fn settled(part: &mut dyn CurvatureGain, u: &User, s: &Space) -> f32 {
        (0..50)
            .map(|_| part.gain(&ctx(u, s)).unwrap())
            .last()
            .unwrap()
    }

    #[test]
    fn s2c_turns_toward_centre_and_fades() {
        let s = room();
        // Centre to the left (heading +z at (5,0): centre at 180 deg, i.e. +90 deg CCW).
        let u = user(Vec2::new(5.0, 0.0), 90.0);
        let g = settled(&mut SteerToCentre::default(), &u, &s);
        // Counter-clockwise turn: negative g_C, full strength (bearing 90 > 45, far from centre).
        assert!((g + MAX_CURVATURE).abs() < 1e-4, "{g}");
        // Centre to the right: positive.
        let u = user(Vec2::new(-5.0, 0.0), 90.0);
        let g = settled(&mut SteerToCentre::default(), &u, &s);
        assert!((g - MAX_CURVATURE).abs() < 1e-4, "{g}");
        // Bearing 22.5 degrees: sin(45 deg) of the maximum.
        let u = user(Vec2::new(5.0, 0.0), 180.0 - 22.5);
        let g = settled(&mut SteerToCentre::default(), &u, &s);
        assert!(
            (g.abs() - MAX_CURVATURE * std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-4,
            "{g}"
        );
        // 0.625 m from the centre at bearing 90: half strength.
        let u = user(Vec2::new(0.625, 0.0), 90.0);
        let g = settled(&mut SteerToCentre::default(), &u, &s);
        assert!((g.abs() - MAX_CURVATURE * 0.5).abs() < 1e-4, "{g}");
    }

    #[test]
    fn s2c_smooths_over_steps() {
        let s = room();
        let u = user(Vec2::new(5.0, 0.0), 90.0);
        let mut s2c = SteerToCentre::default();
        let first = s2c.gain(&ctx(&u, &s)).unwrap();
        assert!(
            (first + STEER_SMOOTHING * MAX_CURVATURE).abs() < 1e-6,
            "{first}"
        );
        assert!((STEER_SMOOTHING - (1.0 - 0.875f32.powi(6))).abs() < 1e-6);
    }

    #[test]
    fn s2c_uses_a_temporary_target_when_centre_is_behind() {
        let s = room();
        // At (5,0) heading +x: the centre is 180 degrees behind. The temporary target is 4 m
        // to the side; the steering is then toward it, at full strength.
        let u = user(Vec2::new(5.0, 0.0), 0.0);
        let mut s2c = SteerToCentre::default();
        let g = s2c.gain(&ctx(&u, &s)).unwrap();
        assert!(s2c.temp_target.is_some());
        assert!(
            (g.abs() - STEER_SMOOTHING * MAX_CURVATURE).abs() < 1e-5,
            "{g}"
        );
    }

    #[test]
    fn s2o_aims_at_a_tangent_point() {
        let s = room();
        // At (7,0) facing the centre, the tangent points of the 5 m circle lie 45.6 degrees
        // either side; bearing > 45 so the gain is full strength.
        let u = user(Vec2::new(7.0, 0.0), 180.0);
        let g = settled(&mut SteerToOrbit::default(), &u, &s);
        assert!((g.abs() - MAX_CURVATURE).abs() < 1e-3, "{g}");
    }

    #[test]
    fn action_mappings() {
        assert!((curvature_from_action(1.0) - MAX_CURVATURE).abs() < 1e-7);
        assert!((translation_from_action(-1.0) - 0.86).abs() < 1e-6);
        assert!((translation_from_action(5.0) - 1.26).abs() < 1e-6);
        assert!((reset_turn_from_action(0.5) - FRAC_PI_2).abs() < 1e-6);
    }
}
