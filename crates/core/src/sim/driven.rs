//! The driven core: the simulation's decisions fed by measured head poses instead of the
//! simulated walker (issue 26). A headset (WebXR, Unity through the C ABI) or a recorded head
//! track calls [`Driven::update`] with timed physical poses at any rate; the core asks the
//! redirector for its decisions every 0.1 s, applies the held gains to the measured motion
//! and keeps the world transform (physical -> virtual), the reset state and the counters.
//!
//! Frames. The physical frame is the room file's: x, z in metres, the yaw counter-clockwise
//! from +x seen from above. From WebXR (right-handed, y up, -z forward): (x, -z), and the yaw
//! is the rotation about +y plus pi/2 ([`yaw_from_webxr`]). From Unity (left-handed, y up, z
//! forward): (x, z) as they are, and the yaw is pi/2 - `eulerAngles.y` in radians.
//!
//! Decisions (one every [`DECISION_S`], at the first update at or after each multiple):
//! the reset check (the simulation's, `Space::step_ok` along the heading, or the head already
//! within the buffer), then the gains (`Redirector::gains`) as every simulated step asks them;
//! a decision after less than [`WALKING_M`] of head motion is also a turn tick, which asks
//! `rotation_gain` for the turn in place that follows. The gains hold until the next decision:
//! the virtual displacement is `g_T R(theta) dp` and `theta += g_C |dp| + (g_R - 1) dpsi`,
//! rotations about the head (the simulation's curvature bends the physical heading while the
//! virtual one holds; here the person bends and the world turns by the same angle).
//!
//! Resets. A reset turns the person on the spot to the heading the reset policy picks (the
//! simulation's `allowed_heading`: T2F's if that one is blocked; the way out when the head is
//! already within the buffer). While it lasts g_T and g_C pause and the world turns with the
//! person as the policy's [`ResetStyle`] asks; it is done within [`RESET_DONE_DEG`] of the
//! target, the rest applied at once, the virtual heading what it was. A reset is never an
//! error: a person cannot be trapped.
//!
//! Fed the simulated walker's poses ([`crate::sim::walker`]), the paper's preset gives the
//! simulation's resets at the same steps and its gains bit for bit.

use crate::error::Error;
use crate::geom::Space;
use crate::geom::math::{angle_of, dir, rotate, wrap_angle};
use crate::geom::nearest::nearest_surface;
use crate::sim::observe::{Observer, ResetEvent};
use crate::sim::path::PathGen;
use crate::sim::redirector::{Gains, Redirector, ResetStyle};
use crate::sim::step::{allowed_heading, clamped_gains, clamped_rotation, surface_cause};
use crate::sim::world::WorldWalk;
use crate::sim::{Context, Pose, User};
use crate::units::{HISTORY, STEP_SECONDS};
use glam::Vec2;
use rand_pcg::Pcg64Mcg;
use std::collections::VecDeque;
use std::f32::consts::{PI, TAU};

/// Seconds between decisions: the simulation's step.
pub const DECISION_S: f64 = STEP_SECONDS;
/// Head motion (m) since the last decision below which a decision is also a turn tick.
pub const WALKING_M: f32 = 0.02;
/// A reset is done within this many degrees of its target heading.
pub const RESET_DONE_DEG: f32 = 5.0;
/// The longest gap (s) between two updates; a longer one is refused, and `resync`
/// re-anchors after a pause (the headset taken off, tracking lost).
pub const MAX_GAP_S: f64 = 5.0;
/// The latest time (s) an update may carry (115 days).
pub const MAX_T_S: f64 = 1e7;
/// The farthest (m) a head position may lie from the room frame's origin.
pub const MAX_COORD_M: f32 = 1e4;
/// Virtual distance (m) at which a person has reached the target the core made (OpenRDW's
/// simulated walker reaches a waypoint at 0.3 m, `GlobalConfiguration.DISTANCE_TO_WAYPOINT_THRESHOLD`).
pub const TARGET_REACHED_M: f32 = 0.3;

/// A measured physical head pose: time (s, never decreasing), position (m) and yaw (radians,
/// counter-clockwise from +x seen from above), in the room file's frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HeadPose {
    pub t: f64,
    pub x: f32,
    pub z: f32,
    pub yaw: f32,
}

impl HeadPose {
    pub fn new(t: f64, x: f32, z: f32, yaw: f32) -> Self {
        HeadPose { t, x, z, yaw }
    }
    pub fn pos(&self) -> Vec2 {
        Vec2::new(self.x, self.z)
    }
    /// The first field that is not a number or out of bounds, as the one-line error.
    fn check(&self) -> Result<(), Error> {
        if !self.t.is_finite() || !(0.0..=MAX_T_S).contains(&self.t) {
            return Err(Error::invalid(
                "t",
                format!("{} s: a time from 0 to {MAX_T_S} s", self.t),
            ));
        }
        for (name, v) in [("x", self.x), ("z", self.z)] {
            if !v.is_finite() || v.abs() > MAX_COORD_M {
                return Err(Error::invalid(
                    name,
                    format!("{v} m: a position within {MAX_COORD_M} m of the origin"),
                ));
            }
        }
        if !self.yaw.is_finite() || self.yaw.abs() > 1e4 {
            return Err(Error::invalid(
                "yaw",
                format!("{}: an angle in radians", self.yaw),
            ));
        }
        Ok(())
    }
}

/// WebXR's yaw (the rotation about +y of the forward vector -z, radians) in the room frame.
pub fn yaw_from_webxr(rotation_about_y: f32) -> f32 {
    wrap_angle(rotation_about_y + std::f32::consts::FRAC_PI_2)
}

/// The world transform: a physical point `p` is seen at virtual `R(rotation) p + translation`,
/// and a physical heading `a` is virtual `a + rotation`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WorldTransform {
    /// Radians, counter-clockwise seen from above.
    pub rotation: f32,
    pub translation: Vec2,
}

impl WorldTransform {
    pub const IDENTITY: WorldTransform = WorldTransform {
        rotation: 0.0,
        translation: Vec2::ZERO,
    };
    /// The transform that shows physical pose (`p`, `a`) at virtual pose (`v`, `b`).
    pub fn between(p: Vec2, a: f32, v: Vec2, b: f32) -> Self {
        let rotation = wrap_angle(b - a);
        WorldTransform {
            rotation,
            translation: v - rotate(p, rotation),
        }
    }
    /// Where a physical point is seen.
    pub fn apply(&self, p: Vec2) -> Vec2 {
        rotate(p, self.rotation) + self.translation
    }
    /// The inverse: virtual to physical.
    pub fn inverse(&self) -> Self {
        WorldTransform {
            rotation: -self.rotation,
            translation: -rotate(self.translation, -self.rotation),
        }
    }
    /// WebXR's `XRRigidTransform` for `base.getOffsetReferenceSpace`: the inverse of the
    /// transform, in WebXR's axes (x, y up, z = -room z), as position [x, y, z] and unit
    /// quaternion [x, y, z, w] about +y. Poses read in the offset space are virtual poses
    /// (the WebXR spec's teleport example, immersive-web/webxr issue 477, is its test).
    pub fn webxr_offset(&self) -> ([f32; 3], [f32; 4]) {
        let inv = self.inverse();
        let half = inv.rotation / 2.0;
        (
            [inv.translation.x, 0.0, -inv.translation.y],
            [0.0, libm::sinf(half), 0.0, libm::cosf(half)],
        )
    }
}

/// What a decision was.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DecisionKind {
    /// The gains of a walking step.
    Walk,
    /// The gains and, the head having moved less than `WALKING_M`, a turn tick's rotation gain.
    Turn,
    /// A reset began (no gains until it is done).
    Reset,
}

/// Where a reset stands at a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ResetPhase {
    #[default]
    None,
    /// Called for at this frame: show the prompt.
    Due,
    /// The person is turning toward the target.
    Turning,
    /// Completed at this frame; walking resumes.
    Done,
}

pub use crate::sim::observe::ResetCause;

/// The gains that hold until the next decision.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Held {
    pub translation: f32,
    pub curvature: f32,
    /// 1 unless the last decision was a turn tick.
    pub rotation: f32,
}

/// What one update did.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Frame {
    pub t: f64,
    /// The decision made at this update, if one was due.
    pub decision: Option<DecisionKind>,
    /// The gains held after this update.
    pub gains: Held,
    pub reset: ResetPhase,
    /// While a reset is due or turning: the physical heading to turn to (radians) and the
    /// signed turn still to go (radians, positive counter-clockwise) the way the prompt shows.
    pub reset_target: Option<f32>,
    pub reset_turn: Option<f32>,
    /// The world transform after this update.
    pub transform: WorldTransform,
    pub virt_pos: Vec2,
    pub virt_heading: f32,
}

/// The counters of a driven session.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Counts {
    pub resets: u64,
    pub resets_wall: u64,
    pub resets_obstacle: u64,
    pub resets_inside: u64,
    /// Resets whose chosen heading was blocked, so T2F's (or the scan's) was used.
    pub fallbacks: u64,
    /// Decisions that asked the gains (walking steps and turn ticks): the context's `step`.
    pub walks: u64,
    /// Decisions after less than `WALKING_M` of head motion, which also asked `rotation_gain`.
    pub turn_ticks: u64,
    pub physical_m: f64,
    pub virtual_m: f64,
}

impl Counts {
    /// Resets per 100 physical metres (`sim::metrics::per_100m`, as every summary).
    pub fn resets_per_100m(&self) -> f64 {
        crate::sim::metrics::per_100m(self.resets, self.physical_m)
    }
}

/// Where the virtual targets come from.
pub enum Targets {
    /// None: the context's target is the user's own position.
    None,
    /// The app's next waypoint (`set_target`).
    Given(Vec2),
    /// Legs of a path model (or a virtual layout's roadmap), the next one made when the
    /// person comes within `TARGET_REACHED_M`.
    Path {
        path: PathGen,
        world: Option<WorldWalk>,
        rng: Pcg64Mcg,
        current: Option<Vec2>,
    },
}

/// A reset in progress.
#[derive(Clone, Copy, Debug)]
struct Resetting {
    target: f32,
    /// +1 or -1: the way the person is asked to turn.
    sense: f32,
    /// Virtual over physical turn while it lasts.
    ratio: f32,
    /// The virtual heading it began at (and ends at).
    virt_heading: f32,
    /// Physical turn made so far, radians, signed.
    turned: f32,
}

/// The driven core's state. The redirector is not part of it: each update is given one, as
/// the simulation's step is (`Session` pairs them).
pub struct Driven {
    space: Space,
    buffer: f32,
    user: User,
    history: VecDeque<Pose>,
    last: Option<HeadPose>,
    /// The slot (multiple of `DECISION_S`) and head position of the last decision.
    decided: Option<(u64, Vec2)>,
    held: Held,
    last_translation: f32,
    last_curvature: f32,
    last_rotation: f32,
    resetting: Option<Resetting>,
    targets: Targets,
    counts: Counts,
}

/// The slot of time `t`: the multiple of `DECISION_S` at or before it (times a hair below a
/// multiple, as 0.30000000000000004 is, count as on it).
fn slot(t: f64) -> u64 {
    (t / DECISION_S + 1e-6).floor() as u64
}

impl Driven {
    /// A driven core in `space` (the room and its obstacles) with `buffer`, starting at the
    /// virtual pose (`virt_pos`, `virt_heading`) where the first update's head is seen.
    pub fn new(
        space: Space,
        buffer: f32,
        virt_pos: Vec2,
        virt_heading: f32,
        targets: Targets,
    ) -> Self {
        let mut user = User::at(Vec2::ZERO, 0.0);
        user.virt_pos = virt_pos;
        user.virt_heading = wrap_angle(virt_heading);
        user.target = virt_pos;
        Driven {
            space,
            buffer,
            user,
            history: VecDeque::with_capacity(HISTORY + 1),
            last: None,
            decided: None,
            held: Held {
                translation: 1.0,
                curvature: 0.0,
                rotation: 1.0,
            },
            last_translation: 1.0,
            last_curvature: 0.0,
            last_rotation: 1.0,
            resetting: None,
            targets,
            counts: Counts::default(),
        }
    }

    pub fn space(&self) -> &Space {
        &self.space
    }
    pub fn reset_buffer(&self) -> f32 {
        self.buffer
    }
    /// The person as the decisions see them: the last physical pose and the virtual one.
    pub fn user(&self) -> &User {
        &self.user
    }
    pub fn counts(&self) -> &Counts {
        &self.counts
    }
    pub fn held(&self) -> Held {
        self.held
    }
    pub fn last_pose(&self) -> Option<HeadPose> {
        self.last
    }
    /// The world transform now (identity before the first update).
    pub fn transform(&self) -> WorldTransform {
        match self.last {
            None => WorldTransform::IDENTITY,
            Some(_) => WorldTransform::between(
                self.user.phys_pos,
                self.user.phys_heading,
                self.user.virt_pos,
                self.user.virt_heading,
            ),
        }
    }
    /// Whether a reset is in progress.
    pub fn resetting(&self) -> bool {
        self.resetting.is_some()
    }
    /// The app's next waypoint (virtual), or none; replaces a path's targets.
    pub fn set_target(&mut self, target: Option<Vec2>) -> Result<(), Error> {
        if let Some(t) = target
            && (!t.is_finite() || t.abs().max_element() > MAX_COORD_M)
        {
            return Err(Error::invalid(
                "target",
                format!(
                    "({}, {}): a point within {MAX_COORD_M} m of the origin",
                    t.x, t.y
                ),
            ));
        }
        self.targets = match target {
            Some(t) => Targets::Given(t),
            None => Targets::None,
        };
        self.refresh_target();
        Ok(())
    }

    /// Re-anchors at `pose` without applying the motion since the last update (after a
    /// pause, or WebXR's reference-space `reset`): the virtual pose stays, so the world
    /// transform takes up the jump.
    pub fn resync(&mut self, pose: HeadPose) -> Result<(), Error> {
        pose.check()?;
        if let Some(last) = self.last
            && pose.t < last.t
        {
            return Err(Error::invalid(
                "t",
                format!("{} s is before the last update's {} s", pose.t, last.t),
            ));
        }
        self.user.phys_pos = pose.pos();
        self.user.set_phys_heading(pose.yaw);
        if let Some(r) = &mut self.resetting {
            r.turned = 0.0;
            r.sense = turn_sense(wrap_angle(r.target - self.user.phys_heading), r.ratio);
        }
        if let Some((s, _)) = self.decided {
            self.decided = Some((s, pose.pos()));
        }
        self.last = Some(pose);
        Ok(())
    }

    /// The context a decision reads.
    fn context(&self, t: f64) -> Context<'_> {
        Context::new(
            &self.user,
            &self.space,
            self.buffer,
            self.counts.walks,
            (self.last_translation, self.last_curvature),
            &self.history,
        )
        .with_virtual(self.virtual_layout())
        .with_time(t)
        .with_last_rotation(self.last_rotation)
    }

    fn virtual_layout(&self) -> Option<&Space> {
        match &self.targets {
            Targets::Path { world: Some(w), .. } => Some(w.world().space()),
            _ => None,
        }
    }

    /// The context's target and distance left from the target source.
    fn refresh_target(&mut self) {
        let u = &mut self.user;
        let t = match &mut self.targets {
            Targets::None => u.virt_pos,
            Targets::Given(t) => *t,
            Targets::Path {
                path,
                world,
                rng,
                current,
            } => {
                let reached = current.is_none_or(|c| (c - u.virt_pos).length() <= TARGET_REACHED_M);
                if reached {
                    let leg = match world {
                        Some(w) => w.next_leg(u.virt_pos, u.virt_heading, rng),
                        None => path.next_leg(rng),
                    };
                    *current = Some(u.virt_pos + leg.distance * dir(u.virt_heading + leg.turn));
                }
                current.unwrap_or(u.virt_pos)
            }
        };
        u.target = t;
        u.remaining = (t - u.virt_pos).length();
    }

    /// One measured pose: applies the motion since the last update with the gains held, makes
    /// the decision if one is due, and says what happened. Decisions are asked of `r`; a
    /// reset is reported to `obs` when it begins. An error leaves the state as it was, except
    /// for a redirector's own failure (a part returned NaN), which is the redirector's.
    pub fn update<R: Redirector + ?Sized, O: Observer + ?Sized>(
        &mut self,
        pose: HeadPose,
        r: &mut R,
        obs: &mut O,
    ) -> Result<Frame, Error> {
        pose.check()?;
        let first = self.last.is_none();
        if let Some(last) = self.last {
            if pose.t < last.t {
                return Err(Error::invalid(
                    "t",
                    format!("{} s is before the last update's {} s", pose.t, last.t),
                ));
            }
            if pose.t - last.t > MAX_GAP_S {
                return Err(Error::invalid(
                    "t",
                    format!(
                        "{} s after the last update: at most {MAX_GAP_S} s (resync after a pause)",
                        pose.t - last.t
                    ),
                ));
            }
            self.apply_motion(last, pose);
        } else {
            self.user.phys_pos = pose.pos();
            self.user.set_phys_heading(pose.yaw);
        }
        self.last = Some(pose);
        self.refresh_target();

        let mut phase = ResetPhase::None;
        let mut decision = None;
        if let Some(rs) = self.resetting {
            if wrap_angle(rs.target - self.user.phys_heading).abs() <= RESET_DONE_DEG.to_radians() {
                // Done: the rest at once, the virtual heading where it began.
                self.user.virt_heading = rs.virt_heading;
                self.resetting = None;
                phase = ResetPhase::Done;
                // The walk resumes with this slot's gains at the new heading, as the
                // simulation's step asks them right after its reset.
                self.decided = Some((slot(pose.t), pose.pos()));
                self.walk_decision(pose.t, r)?;
                decision = Some(DecisionKind::Walk);
            } else {
                phase = ResetPhase::Turning;
            }
        } else if first || self.decided.is_none_or(|(s, _)| slot(pose.t) > s) {
            decision = Some(self.decide(pose, first, r, obs)?);
            if decision == Some(DecisionKind::Reset) {
                phase = ResetPhase::Due;
            }
        }
        Ok(self.frame(pose.t, decision, phase))
    }

    fn frame(&self, t: f64, decision: Option<DecisionKind>, reset: ResetPhase) -> Frame {
        let rs = self.resetting;
        Frame {
            t,
            decision,
            gains: self.held,
            reset,
            reset_target: rs.map(|r| r.target),
            reset_turn: rs.map(|r| turn_left(r.target - self.user.phys_heading, r.sense)),
            transform: self.transform(),
            virt_pos: self.user.virt_pos,
            virt_heading: self.user.virt_heading,
        }
    }

    /// The measured motion from `a` to `b` seen through the held gains (or the reset's turn).
    fn apply_motion(&mut self, a: HeadPose, b: HeadPose) {
        let dp = b.pos() - a.pos();
        let dpsi = wrap_angle(b.yaw - a.yaw);
        let moved = dp.length();
        let u = &mut self.user;
        let theta = u.virt_heading - u.phys_heading;
        match &mut self.resetting {
            Some(rs) => {
                u.virt_pos += rotate(dp, theta);
                rs.turned += dpsi;
                // A full circle at most: the view turns `ratio` times the person's turn.
                let seen = (rs.ratio * rs.turned).clamp(-TAU, TAU);
                u.virt_heading = wrap_angle(rs.virt_heading + seen);
                self.counts.virtual_m += moved as f64;
            }
            None => {
                let g = self.held;
                u.virt_pos += g.translation * rotate(dp, theta);
                u.virt_heading =
                    wrap_angle(u.virt_heading + g.rotation * dpsi + g.curvature * moved);
                self.counts.virtual_m += (g.translation * moved) as f64;
            }
        }
        self.counts.physical_m += moved as f64;
        u.phys_pos = b.pos();
        u.set_phys_heading(b.yaw);
    }

    /// The decision of a slot: a turn tick's rotation gain if the head stayed, the reset
    /// check, then the gains (or the reset's start).
    fn decide<R: Redirector + ?Sized, O: Observer + ?Sized>(
        &mut self,
        pose: HeadPose,
        first: bool,
        r: &mut R,
        obs: &mut O,
    ) -> Result<DecisionKind, Error> {
        let stayed = !first
            && self
                .decided
                .is_some_and(|(_, at)| (pose.pos() - at).length() < WALKING_M);
        self.decided = Some((slot(pose.t), pose.pos()));
        let mut kind = DecisionKind::Walk;
        if stayed {
            let u = &self.user;
            let to_target = u.target - u.virt_pos;
            let turn = if to_target.length() > 1e-6 {
                wrap_angle(angle_of(to_target) - u.virt_heading)
            } else {
                0.0
            };
            let g = r.rotation_gain(&self.context(pose.t).with_turn(Some(turn)))?;
            let g = clamped_rotation(g, self.counts.walks)?;
            self.last_rotation = g;
            self.held.rotation = g;
            self.counts.turn_ticks += 1;
            kind = DecisionKind::Turn;
        } else {
            self.held.rotation = 1.0;
        }
        if let Some((target, cause, fallback)) = self.reset_due(pose.t, r)? {
            self.start_reset(target, cause, fallback, r.reset_style(), obs);
            return Ok(DecisionKind::Reset);
        }
        self.walk_decision(pose.t, r)?;
        Ok(kind)
    }

    /// The gains of a step, clamped as the simulation's step clamps them.
    fn walk_decision<R: Redirector + ?Sized>(&mut self, t: f64, r: &mut R) -> Result<(), Error> {
        let asked: Gains = r.gains(&self.context(t))?;
        let (gt, gc) = clamped_gains(asked, r.max_curvature(), self.counts.walks)?;
        if self.history.len() == HISTORY {
            self.history.pop_front();
        }
        self.history
            .push_back(Pose::of(&self.user, self.counts.walks));
        self.held.translation = gt;
        self.held.curvature = gc;
        self.last_translation = gt;
        self.last_curvature = gc;
        self.counts.walks += 1;
        Ok(())
    }

    /// Whether a reset is due, and then its target heading, cause and whether it fell back.
    fn reset_due<R: Redirector + ?Sized>(
        &mut self,
        t: f64,
        r: &mut R,
    ) -> Result<Option<(f32, ResetCause, bool)>, Error> {
        let p = self.user.phys_pos;
        // Within the buffer already (or off the floor: clearance 0): the simulation's walker
        // never is, since every step it takes is checked to end `SURFACE_EPS` outside it.
        let clearance = self.space.clearance(p);
        if clearance <= 0.0 || clearance < self.buffer {
            // The way out: away from the nearest surface, or back onto the floor.
            let (q, _, _) = nearest_surface(&self.space, p);
            let out = if self.space.is_free(p) { p - q } else { q - p };
            let a = if out.length() > 1e-6 {
                angle_of(out)
            } else {
                self.space.furthest_free(p, self.buffer).0
            };
            return Ok(Some((wrap_angle(a), ResetCause::Inside, false)));
        }
        if self
            .space
            .step_ok(p, self.user.phys_dir(), crate::units::STEP, self.buffer)
        {
            return Ok(None);
        }
        let cause = surface_cause(&self.space, p);
        let chosen = r.reset_heading(&self.context(t))?;
        if !chosen.is_finite() {
            return Err(Error::Part {
                part: "reset".into(),
                step: self.counts.walks,
                message: format!("heading is {chosen}"),
            });
        }
        Ok(Some(
            match allowed_heading(&self.space, p, self.buffer, chosen) {
                Some((a, fallback)) => (a, cause, fallback),
                // Nothing allowed from here: the way the most free space lies.
                None => (self.space.furthest_free(p, self.buffer).0, cause, true),
            },
        ))
    }

    fn start_reset<O: Observer + ?Sized>(
        &mut self,
        target: f32,
        cause: ResetCause,
        fallback: bool,
        style: ResetStyle,
        obs: &mut O,
    ) {
        let short = wrap_angle(target - self.user.phys_heading);
        let ratio = match style {
            ResetStyle::Freeze => 0.0,
            // The view turns a full circle while the person turns the long way round.
            ResetStyle::FullTurn => TAU / (TAU - short.abs()).max(PI),
        };
        self.resetting = Some(Resetting {
            target,
            sense: turn_sense(short, ratio),
            ratio,
            virt_heading: self.user.virt_heading,
            turned: 0.0,
        });
        let c = &mut self.counts;
        c.resets += 1;
        match cause {
            ResetCause::Wall => c.resets_wall += 1,
            ResetCause::Obstacle => c.resets_obstacle += 1,
            ResetCause::Inside => c.resets_inside += 1,
            // The driven core walks one person alone.
            ResetCause::User | ResetCause::Sync => {}
        }
        c.fallbacks += fallback as u64;
        obs.on_reset(&ResetEvent {
            step: c.walks,
            pos: self.user.phys_pos,
            angle_deg: crate::geom::math::wrap_deg_360(short.to_degrees()),
            fallback,
            cause,
        });
    }
}

/// The way a person is asked to turn at a reset: the long way round under a full turn (the
/// short angle's opposite sense; either for 180 degrees), the short way when the view freezes.
fn turn_sense(short: f32, ratio: f32) -> f32 {
    let s = if short >= 0.0 { 1.0 } else { -1.0 };
    if ratio > 0.0 { -s } else { s }
}

/// The turn still to go toward `delta` (radians) in sense `sense`, in [0, 2 pi) times it.
fn turn_left(delta: f32, sense: f32) -> f32 {
    let a = wrap_angle(delta);
    let a = if sense > 0.0 {
        if a < 0.0 { a + TAU } else { a }
    } else if a > 0.0 {
        a - TAU
    } else {
        a
    };
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The WebXR spec's teleport example (immersive-web/webxr issue 477): to stand at
    /// (-1, 0, 0.5) turned 45 degrees left, the offset's position is (+1.06, 0, +0.35) and
    /// its orientation -45 degrees about +y.
    #[test]
    fn webxr_offset_is_the_specs_teleport_example() {
        // WebXR (-1, 0, 0.5) is the room frame's (-1, -0.5); 45 degrees left is +45.
        let w = WorldTransform::between(
            Vec2::ZERO,
            std::f32::consts::FRAC_PI_2,
            Vec2::new(-1.0, -0.5),
            std::f32::consts::FRAC_PI_2 + 45f32.to_radians(),
        );
        let (pos, q) = w.webxr_offset();
        assert!((pos[0] - 1.0607).abs() < 1e-3, "{pos:?}");
        assert_eq!(pos[1], 0.0);
        assert!((pos[2] - 0.3536).abs() < 1e-3, "{pos:?}");
        let angle = 2.0 * q[1].atan2(q[3]);
        assert!((angle.to_degrees() + 45.0).abs() < 1e-3, "{q:?}");
        assert_eq!((q[0], q[2]), (0.0, 0.0));
    }

    #[test]
    fn transform_round_trips() {
        let w = WorldTransform::between(Vec2::new(1.0, 2.0), 0.3, Vec2::new(-4.0, 7.0), 2.0);
        assert!((w.apply(Vec2::new(1.0, 2.0)) - Vec2::new(-4.0, 7.0)).length() < 1e-5);
        let p = Vec2::new(3.0, -1.0);
        assert!((w.inverse().apply(w.apply(p)) - p).length() < 1e-5);
    }

    #[test]
    fn webxr_forward_is_plus_z_in_the_room() {
        assert!((yaw_from_webxr(0.0) - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
        assert!((yaw_from_webxr(std::f32::consts::FRAC_PI_2) - PI).abs() < 1e-6);
    }

    #[test]
    fn turns_go_the_long_way_round_under_a_full_turn() {
        assert_eq!(turn_sense(0.5, 1.1), -1.0);
        assert_eq!(turn_sense(0.5, 0.0), 1.0);
        assert!((turn_left(0.5, -1.0) - (0.5 - TAU)).abs() < 1e-6);
        assert!((turn_left(0.5, 1.0) - 0.5).abs() < 1e-6);
    }
}
