//! The simulation step of the paper's framework (SPEC section 2): a point user walking 0.1 m
//! per step toward virtual targets, redirected by a [`Redirector`] the step is given and
//! reset at walls and obstacles. Observers see each step and reset; the metrics are one.

use crate::sim::user::REACHED;
use crate::sim::{Context, Peer, Pose, User};

use crate::error::Error;
use crate::geom::math::{dir, wrap_angle, wrap_deg_360};
use crate::geom::space::{Obstacle, SURFACE_EPS, Space};
use crate::scenario::Scenario;
use crate::scenario::UserRule;
use crate::scenario::check::{Checked, check_reset_buffer, check_room_fits_buffer};
use crate::sim::layout::RandomLayout;
use crate::sim::metrics::{Metrics, Summary};
use crate::sim::observe::{Observer, ResetCause, ResetEvent, StepEvent};
use crate::sim::others::{OtherUser, any_triggers};
use crate::sim::path::{PathGen, PathModel};
use crate::sim::redirector::{Gains, Redirector};
use crate::sim::world::{World, WorldWalk};
use crate::units::STEP;
use crate::units::{
    HISTORY, MAX_ROTATION, MAX_TRANSLATION, MIN_ROTATION, MIN_TRANSLATION, STEP_SECONDS,
};
use glam::Vec2;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::collections::VecDeque;

/// What happened in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// The reset done before this step's move: the turn in degrees [0, 360).
    pub reset_angle_deg: Option<f32>,
    /// Whether that reset fell back to T2F because the chosen heading was blocked.
    pub fallback: bool,
    pub translation: f32,
    pub curvature: f32,
    /// Whether the obstacles were placed anew after this step.
    pub relayout: bool,
}

/// A decision the simulation waits for before the next move (see `Sim::pending`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Decision {
    /// The step ahead is blocked: the next `settle` or `step` asks the redirector for a
    /// reset heading.
    Reset,
}

/// A running journey: the user, the space and the path. The controller is not part of it:
/// each step is given one.
pub struct Sim {
    space: Space,
    fixed: Vec<Obstacle>,
    layout: Option<RandomLayout>,
    buffer: f32,
    path: PathGen,
    path_rng: Pcg64Mcg,
    layout_rng: Pcg64Mcg,
    user: User,
    step: u64,
    last_translation: f32,
    last_curvature: f32,
    history: VecDeque<Pose>,
    metrics: Metrics,
    /// A disc (centre, radius) every point of which is farther than the buffer from all
    /// geometry, so steps that stay inside it need no ray cast: most steps are in open space.
    safe_disc: Option<(Vec2, f32)>,
    /// Whether the step ahead is blocked, known since the pose last changed.
    due: Option<bool>,
    /// The walk inside a virtual layout (`None`: the open plane and `path`).
    world: Option<WorldWalk>,
    /// Radians per second the user turns in place at; `None`: turns are instant (the paper).
    turn_speed: Option<f32>,
    /// Virtual turn (radians, counter-clockwise) still to make before walking the new leg.
    turn_left: f32,
    /// Heading the virtual turn ends at.
    turn_to: f32,
    /// Seconds spent turning in place and resetting (timed turns only).
    turn_s: f64,
    last_rotation: f32,
    /// Rotation injected by turns in place since the last step (for its `StepEvent`).
    injected: f32,
    /// The other users in this room, as the crowd last told (none: the user walks alone).
    others: Vec<OtherUser>,
    /// The rule by which the others make this user reset, and OpenRDW's distance for it.
    user_rule: UserRule,
    user_buffer: f32,
    /// A reset the crowd calls for before the next move, and why (another user, a moving
    /// obstacle touching, a reset in another room).
    forced: Option<ResetCause>,
    /// Physical metres of the last step.
    last_pd: f32,
}

/// A step's decisions, made and not yet walked (`Sim::decide`, then `Sim::apply`): the crowd
/// asks every user before any moves, as OpenRDW's `MakeOneStepCycle` does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decided {
    pub reset: Option<ResetEvent>,
    pub translation: f32,
    pub curvature: f32,
}

/// A decision's value if it is a number; else the error naming the part, its step and what
/// it gave ("gain is NaN"): one rule for every decision the step asks.
fn finite(v: f32, part: &str, what: &str, step: u64) -> Result<f32, Error> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::Part {
            part: part.into(),
            step,
            message: format!("{what} is {v}"),
        })
    }
}

/// The virtual path's random stream of a run with `seed` (apart from the obstacles' stream,
/// so obstacle draws never shift the path); the simulated walker of the driven core draws
/// the same legs from it.
pub(crate) fn path_rng(seed: u64) -> Pcg64Mcg {
    Pcg64Mcg::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15)
}

/// A step's gains as the step applies them: each a number, `g_T` within [0.86, 1.26], `g_C`
/// within the redirector's own bound (`max_curvature`: Messinger's rate near walls), never
/// past `MAX_CURVATURE_ANY`. One rule for the simulation and the driven core.
pub(crate) fn clamped_gains(
    asked: Gains,
    max_curvature: f32,
    step: u64,
) -> Result<(f32, f32), Error> {
    let gt = finite(asked.translation, "translation", "gain", step)?
        .clamp(MIN_TRANSLATION, MAX_TRANSLATION);
    let most = if max_curvature.is_finite() {
        max_curvature.clamp(0.0, crate::units::MAX_CURVATURE_ANY)
    } else {
        crate::units::MAX_CURVATURE
    };
    let gc = finite(asked.curvature, "curvature", "gain", step)?.clamp(-most, most);
    Ok((gt, gc))
}

/// What a reset at `p` met, when the step ahead is blocked: an obstacle if the nearest
/// surface lies on one, else a wall. One rule for the simulation and the driven core.
pub(crate) fn surface_cause(space: &Space, p: Vec2) -> ResetCause {
    let (q, _, _) = crate::geom::nearest::nearest_surface(space, p);
    let on = |o: &Obstacle| {
        let (n, _) = crate::geom::nearest::nearest_on_box(q, o);
        o.contains(q) || (n - q).length() <= 1e-4
    };
    if space.obstacles().iter().any(on) {
        ResetCause::Obstacle
    } else {
        ResetCause::Wall
    }
}

/// A turn tick's rotation gain as applied: a number, within [0.67, 1.24].
pub(crate) fn clamped_rotation(g: f32, step: u64) -> Result<f32, Error> {
    Ok(finite(g, "rotation", "gain", step)?.clamp(MIN_ROTATION, MAX_ROTATION))
}

/// The heading a reset ends at, from the one the redirector chose: that one if a step along it
/// is allowed, else T2F's (`fallback` true), else the longest allowed direction of a 1-degree
/// scan when T2F's line grazes a wall right beside the user; `None` if no direction is
/// allowed. One rule for the simulation and the driven core.
pub(crate) fn allowed_heading(
    space: &Space,
    p: Vec2,
    buffer: f32,
    chosen: f32,
) -> Option<(f32, bool)> {
    allowed_heading_if(space, p, buffer, chosen, |_| true)
}

/// `allowed_heading` where a direction must also pass `also` (the crowd's: no other user
/// ahead within the rule's reach).
fn allowed_heading_if(
    space: &Space,
    p: Vec2,
    buffer: f32,
    chosen: f32,
    also: impl Fn(f32) -> bool,
) -> Option<(f32, bool)> {
    let ok = |a: f32| also(a) && space.step_ok(p, dir(a), STEP, buffer);
    let new = wrap_angle(chosen);
    if ok(new) {
        return Some((new, false));
    }
    let t2f = space.furthest_free(p, buffer).0;
    if ok(t2f) {
        return Some((t2f, true));
    }
    (0..360)
        .map(|k| (k as f32).to_radians())
        .filter(|a| ok(*a))
        .map(|a| (a, space.free_length(p, dir(a), buffer, f32::MAX)))
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .map(|(a, _)| (wrap_angle(a), true))
}

impl Sim {
    /// The context a decision reads, at this step.
    #[inline]
    fn context(&self) -> Context<'_> {
        Context::new(
            &self.user,
            &self.space,
            self.buffer,
            self.step,
            (self.last_translation, self.last_curvature),
            &self.history,
        )
        .with_virtual(self.world.as_ref().map(|w| w.world().space()))
        .with_time(self.time_s())
        .with_last_rotation(self.last_rotation)
        .with_others(&self.others)
    }

    /// Builds a journey's simulation from a scenario, what its checks built (`Scenario::checked`)
    /// and its path, resolved from `scenario.path` (by `Registry::sim`, which is how callers
    /// build one); places the first random obstacles.
    pub(crate) fn new(
        scenario: &Scenario,
        checked: Checked,
        path: PathModel,
    ) -> Result<Self, Error> {
        let Checked {
            space,
            start: (pos, heading),
            virtual_space,
        } = checked;
        let buffer = scenario.reset_buffer;
        let layout = scenario.obstacles.random_layout();
        let seed = scenario.seed;
        let world = match virtual_space {
            None => None,
            Some(v) => Some(WorldWalk::new(std::sync::Arc::new(World::new(v)?))),
        };
        let virt_start = world.as_ref().map_or(Vec2::ZERO, |w| w.world().start());
        let mut sim = Sim {
            fixed: space.obstacles().to_vec(),
            space,
            layout,
            buffer,
            path: PathGen::new(path),
            // Separate streams: obstacle draws never shift the virtual path.
            path_rng: path_rng(seed),
            layout_rng: Pcg64Mcg::seed_from_u64(
                seed.wrapping_mul(0xd1b5_4a32_d192_ed03) ^ 0x5851_f42d,
            ),
            user: User {
                phys_pos: pos,
                phys_heading: wrap_angle(heading),
                phys_dir: dir(wrap_angle(heading)),
                virt_pos: virt_start,
                virt_heading: std::f32::consts::FRAC_PI_2,
                target: Vec2::ZERO,
                remaining: 0.0,
            },
            step: 0,
            last_translation: 1.0,
            last_curvature: 0.0,
            history: VecDeque::with_capacity(HISTORY + 1),
            metrics: Metrics::default(),
            safe_disc: None,
            due: None,
            world,
            turn_speed: scenario.turn_speed.map(f32::to_radians),
            turn_left: 0.0,
            turn_to: 0.0,
            turn_s: 0.0,
            last_rotation: 1.0,
            injected: 0.0,
            others: Vec::new(),
            user_rule: UserRule::Openrdw,
            user_buffer: 0.0,
            forced: None,
            last_pd: 0.0,
        };
        if sim.layout.is_some() {
            sim.place_obstacles()?;
        }
        Ok(sim)
    }

    pub fn space(&self) -> &Space {
        &self.space
    }
    pub fn user(&self) -> &User {
        &self.user
    }
    pub fn steps(&self) -> u64 {
        self.step
    }
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }
    pub fn summary(&self) -> Summary {
        self.metrics.summary()
    }
    pub fn reset_buffer(&self) -> f32 {
        self.buffer
    }
    /// Gains applied at the last step.
    pub fn last_gains(&self) -> (f32, f32) {
        (self.last_translation, self.last_curvature)
    }
    /// Simulated seconds: 0.1 s a step plus the time of turns and resets (timed turns only).
    pub fn time_s(&self) -> f64 {
        self.step as f64 * STEP_SECONDS + self.turn_s
    }
    /// The virtual layout, if the scenario has one.
    pub fn world(&self) -> Option<&World> {
        self.world.as_ref().map(|w| w.world())
    }
    /// Replaces the fixed obstacles (the page's mouse edits); checked like a scenario's.
    pub fn set_fixed_obstacles(&mut self, obstacles: Vec<Obstacle>) -> Result<(), Error> {
        let mut all = obstacles.clone();
        let randoms: Vec<Obstacle> = self.space.obstacles()[self.fixed.len()..].to_vec();
        all.extend(randoms);
        let mut trial = self.space.clone();
        trial.set_obstacles(all)?;
        let p = self.user.phys_pos;
        if trial.clearance(p) <= self.buffer + SURFACE_EPS {
            return Err(Error::invalid(
                "obstacles",
                format!("would cover the user at ({:.2}, {:.2})", p.x, p.y),
            ));
        }
        self.space = trial;
        self.fixed = obstacles;
        self.forget_checks();
        Ok(())
    }

    /// Changes the reset buffer mid-walk (the page's control); an error if the user already
    /// stands within the new buffer of a wall or obstacle (then nothing changes).
    pub fn set_reset_buffer(&mut self, buffer: f32) -> Result<(), Error> {
        check_reset_buffer(buffer)?;
        check_room_fits_buffer(&self.space, buffer, "reset_buffer")?;
        let p = self.user.phys_pos;
        if self.space.clearance(p) <= buffer + SURFACE_EPS {
            return Err(Error::invalid(
                "reset_buffer",
                format!(
                    "{buffer} m: the user at ({:.2}, {:.2}) is already that close to a wall or obstacle",
                    p.x, p.y
                ),
            ));
        }
        self.buffer = buffer;
        self.forget_checks();
        Ok(())
    }

    /// The other users in this room and the rule they reset this user by (the crowd sets
    /// them before each decision).
    pub(crate) fn set_others(&mut self, others: &[OtherUser], rule: UserRule, user_buffer: f32) {
        self.others.clear();
        self.others.extend_from_slice(others);
        self.user_rule = rule;
        self.user_buffer = user_buffer;
    }

    /// Physical metres of the last step.
    pub fn last_physical_m(&self) -> f32 {
        self.last_pd
    }

    /// The redirector's place for this user in a crowd's decision order.
    pub(crate) fn priority<R: Redirector + ?Sized>(&self, r: &mut R) -> Result<Option<f32>, Error> {
        r.priority(&self.context())
    }

    /// Calls for a reset before the next move, for `cause` (the crowd's: another user, a
    /// moving obstacle touching, a reset in another room).
    pub(crate) fn force_reset(&mut self, cause: ResetCause) {
        self.forced.get_or_insert(cause);
    }

    /// Replaces the room's obstacles (the moving ones moved); no check: the crowd moves them
    /// only where they fit and clear of the users.
    pub(crate) fn set_obstacles_unchecked(
        &mut self,
        obstacles: Vec<Obstacle>,
    ) -> Result<(), Error> {
        self.space.set_obstacles(obstacles)?;
        self.forget_checks();
        Ok(())
    }

    /// Drops the cached reset-check results after the geometry or the buffer changed.
    fn forget_checks(&mut self) {
        self.safe_disc = None;
        self.due = None;
    }

    /// Step 1: if the target was reached, make the next one and turn to face it (physical
    /// heading turns by the same angle). Idempotent.
    fn ensure_target(&mut self) {
        if self.user.remaining > REACHED {
            return;
        }
        let u = &mut self.user;
        let leg = match &mut self.world {
            Some(w) => w.next_leg(u.virt_pos, u.virt_heading, &mut self.path_rng),
            None => self.path.next_leg(&mut self.path_rng),
        };
        self.turn_to = wrap_angle(u.virt_heading + leg.turn);
        self.turn_left = leg.turn;
        u.target = u.virt_pos + leg.distance * dir(self.turn_to);
        u.remaining = leg.distance;
        self.due = None;
    }

    /// The rotation gain for a turn tick, checked and clamped.
    fn rotation_gain<R: Redirector + ?Sized>(&mut self, r: &mut R) -> Result<f32, Error> {
        let g = r.rotation_gain(&self.context().with_turn(Some(self.turn_left)))?;
        let g = clamped_rotation(g, self.step)?;
        self.last_rotation = g;
        Ok(g)
    }

    /// Step 1b: the turn in place toward the new target, scaled by the redirector's rotation
    /// gain (physical turn = virtual turn / g_R). Instant (one decision) unless the scenario
    /// gives a turning speed; then 0.1 s ticks, each asking the gain anew. Idempotent.
    fn turn<R: Redirector + ?Sized>(&mut self, r: &mut R) -> Result<(), Error> {
        if self.turn_left == 0.0 {
            return Ok(());
        }
        match self.turn_speed {
            None => {
                let g = self.rotation_gain(r)?;
                let u = &mut self.user;
                u.virt_heading = self.turn_to;
                let phys = self.turn_left / g;
                u.set_phys_heading(u.phys_heading + phys);
                self.injected += (self.turn_left - phys).abs();
            }
            Some(w) => {
                // Each tick's headings come from the turn's start and what it has turned so
                // far, summed in f64 (exact for these ticks), not from the last tick's f32
                // heading: so without gains the turn lands on the instant turn's heading bit
                // for bit, however many ticks it takes (1,800 at 1 deg/s).
                let tick = (w * STEP_SECONDS as f32) as f64;
                let (phys_from, virt_from) = (self.user.phys_heading, self.user.virt_heading);
                let sign = self.turn_left.signum() as f64;
                let total = self.turn_left.abs() as f64;
                let (mut virt_done, mut phys_done) = (0.0f64, 0.0f64);
                loop {
                    let g = self.rotation_gain(r)? as f64;
                    let need = (total - virt_done) / g;
                    let phys = need.min(tick);
                    let last = phys >= need;
                    let v = if last { total - virt_done } else { g * phys };
                    phys_done += phys;
                    virt_done += v;
                    let before = Pose::of(&self.user, self.step);
                    let u = &mut self.user;
                    u.set_phys_heading(phys_from + (sign * phys_done) as f32);
                    u.virt_heading = if last {
                        self.turn_to
                    } else {
                        wrap_angle(virt_from + (sign * virt_done) as f32)
                    };
                    self.injected += (v - phys).abs() as f32;
                    self.turn_s += phys / w as f64;
                    self.remember(before);
                    if last {
                        break;
                    }
                    // What the next tick's gain is asked with (`Context::turn`).
                    self.turn_left = (sign * (total - virt_done)) as f32;
                }
            }
        }
        self.turn_left = 0.0;
        self.due = None;
        Ok(())
    }

    /// Keeps a pose in the history (at most `HISTORY`).
    fn remember(&mut self, pose: Pose) {
        if self.history.len() == HISTORY {
            self.history.pop_front();
        }
        self.history.push_back(pose);
    }

    /// Whether a full step from `p` along `d` is allowed (`Space::step_ok` with this run's buffer).
    fn step_ok(&self, p: Vec2, d: Vec2) -> bool {
        self.space.step_ok(p, d, STEP, self.buffer)
    }

    /// Whether the next full step along the current heading would bring the user within
    /// the reset buffer of a wall or obstacle (the reset check of SPEC section 2).
    fn blocked(&mut self) -> bool {
        if let Some(b) = self.due {
            return b;
        }
        let p = self.user.phys_pos;
        let d = self.user.phys_dir();
        if let Some((c, r)) = self.safe_disc
            && (p + STEP * d - c).length() <= r
        {
            return false;
        }
        let blocked = !self.step_ok(p, d);
        if !blocked {
            let r = self.space.clearance(p) - self.buffer - SURFACE_EPS;
            self.safe_disc = (r > STEP).then_some((p, r));
        }
        self.due = Some(blocked);
        blocked
    }

    /// The decision due before the next move: makes the next virtual target if the last was
    /// reached, then tells whether a reset is due. An environment that decides resets itself
    /// (the RL reset part) stops here, sets its action, then calls `settle` or `step`.
    pub fn pending<R: Redirector + ?Sized>(
        &mut self,
        r: &mut R,
    ) -> Result<Option<Decision>, Error> {
        self.ensure_target();
        self.turn(r)?;
        Ok((self.blocked() || self.forced.is_some()).then_some(Decision::Reset))
    }

    /// A reset: the redirector picks the heading; if that heading is blocked, T2F's is used.
    fn do_reset<R: Redirector + ?Sized, O: Observer + ?Sized>(
        &mut self,
        r: &mut R,
        obs: &mut O,
        peers: &[Peer],
    ) -> Result<ResetEvent, Error> {
        let old = self.user.phys_heading;
        let chosen = finite(
            r.reset_heading(&self.context().with_peers(peers))?,
            "reset",
            "heading",
            self.step,
        )?;
        let p = self.user.phys_pos;
        let cause = match self.forced.take() {
            Some(c) if !self.blocked() => c,
            _ => surface_cause(&self.space, p),
        };
        let found = if self.others.is_empty() {
            allowed_heading(&self.space, p, self.buffer, chosen)
        } else {
            self.heading_among_others(p, chosen)
        };
        let (new, fallback) = found.ok_or(Error::Trapped {
            step: self.step,
            x: p.x,
            z: p.y,
        })?;
        self.user.set_phys_heading(new);
        if let Some(w) = self.turn_speed {
            self.turn_s += (wrap_angle(new - old).abs() / w) as f64;
        }
        // Asked anew at the new heading (not assumed free: the check also refreshes the
        // clear disc exactly as every earlier version did, which keeps runs bit-identical).
        self.due = None;
        let event = ResetEvent {
            step: self.step,
            pos: p,
            angle_deg: wrap_deg_360(wrap_angle(new - old).to_degrees()),
            fallback,
            cause,
        };
        self.metrics.on_reset(&event);
        obs.on_reset(&event);
        Ok(event)
    }

    /// A reset's heading with other users in the room: the chosen one if the walls allow it
    /// and it faces no other user the rule would reset at; else T2F's under the same two
    /// conditions; else the allowed direction of a 5-degree scan with the longest free line;
    /// else `allowed_heading`'s 1-degree scan under both conditions; else the walls' rule
    /// alone.
    fn heading_among_others(&self, p: Vec2, chosen: f32) -> Option<(f32, bool)> {
        let (rule, ub, others) = (self.user_rule, self.user_buffer, &self.others);
        let clear = |a: f32| !any_triggers(rule, p, dir(a), others, ub);
        // The user check first: it is the cheap one.
        let ok = |a: f32| clear(a) && self.space.step_ok(p, dir(a), STEP, self.buffer);
        let chosen = wrap_angle(chosen);
        if ok(chosen) {
            return Some((chosen, false));
        }
        let t2f = self.space.furthest_free(p, self.buffer).0;
        if ok(t2f) {
            return Some((t2f, true));
        }
        // A 5-degree scan for the longest free line (the walls' rule scans 1 degree; with
        // other users about one reset in three comes here).
        let best = (0..72)
            .map(|k| wrap_angle((5.0 * k as f32).to_radians()))
            .filter(|a| ok(*a))
            .map(|a| (a, self.space.free_length(p, dir(a), self.buffer, f32::MAX)))
            .max_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((a, _)) = best {
            return Some((a, true));
        }
        allowed_heading_if(&self.space, p, self.buffer, chosen, clear)
            .or_else(|| allowed_heading(&self.space, p, self.buffer, chosen))
    }

    /// Steps 1 and 2 before a move: the next target if the last was reached, then a reset
    /// (asking `r` for the heading) if the step ahead is blocked. Idempotent.
    pub fn settle<R: Redirector + ?Sized, O: Observer + ?Sized>(
        &mut self,
        r: &mut R,
        obs: &mut O,
    ) -> Result<Option<ResetEvent>, Error> {
        self.settle_among(r, obs, &[])
    }

    /// `settle` with the users of the other rooms in the reset's context (`Context::peers`).
    pub fn settle_among<R: Redirector + ?Sized, O: Observer + ?Sized>(
        &mut self,
        r: &mut R,
        obs: &mut O,
        peers: &[Peer],
    ) -> Result<Option<ResetEvent>, Error> {
        match self.pending(r)? {
            Some(Decision::Reset) => self.do_reset(r, obs, peers).map(Some),
            None => Ok(None),
        }
    }

    /// One step of the journey (SPEC section 2), decided by `r`, watched by `obs`.
    pub fn step<R: Redirector + ?Sized, O: Observer + ?Sized>(
        &mut self,
        r: &mut R,
        obs: &mut O,
    ) -> Result<StepInfo, Error> {
        let d = self.decide(r, obs)?;
        self.apply(d, obs)
    }

    /// A step's decisions (steps 1 and 2 and the gains), without its move: `apply` walks it.
    pub fn decide<R: Redirector + ?Sized, O: Observer + ?Sized>(
        &mut self,
        r: &mut R,
        obs: &mut O,
    ) -> Result<Decided, Error> {
        self.decide_among(r, obs, &[])
    }

    /// `decide` with the users of the other rooms in its contexts (`Context::peers`; the
    /// crowd passes them in separate rooms only).
    pub fn decide_among<R: Redirector + ?Sized, O: Observer + ?Sized>(
        &mut self,
        r: &mut R,
        obs: &mut O,
        peers: &[Peer],
    ) -> Result<Decided, Error> {
        let reset = self.settle_among(r, obs, peers)?;
        let asked = r.gains(&self.context().with_peers(peers))?;
        let (gt, gc) = clamped_gains(asked, r.max_curvature(), self.step)?;
        Ok(Decided {
            reset,
            translation: gt,
            curvature: gc,
        })
    }

    /// The move of a step decided by `decide` (step 3), and its events.
    pub fn apply<O: Observer + ?Sized>(
        &mut self,
        d: Decided,
        obs: &mut O,
    ) -> Result<StepInfo, Error> {
        let Decided {
            reset,
            translation: gt,
            curvature: gc,
        } = d;

        let before = Pose::of(&self.user, self.step);
        let (pd, vd) = self.user.walk(gt, gc);
        self.last_pd = pd;
        self.due = None;
        self.remember(before);

        let delta = Gains {
            translation: gt - self.last_translation,
            curvature: gc - self.last_curvature,
        };
        self.last_translation = gt;
        self.last_curvature = gc;
        self.step += 1;

        let mut relayout = false;
        if let Some(l) = self.layout
            && l.every > 0
            && self.step.is_multiple_of(l.every)
        {
            self.place_obstacles()?;
            relayout = true;
        }
        let event = StepEvent {
            step: self.step,
            user: &self.user,
            gains: Gains {
                translation: gt,
                curvature: gc,
            },
            delta,
            physical_m: pd,
            virtual_m: vd,
            // What the metrics' total becomes with this step (the same f64 sum).
            walked_m: self.metrics.physical_m + pd as f64,
            time_s: self.time_s(),
            rotation_injected: std::mem::take(&mut self.injected),
            reset,
            relayout,
        };
        self.metrics.on_step(&event);
        obs.on_step(&event);
        Ok(StepInfo {
            reset_angle_deg: reset.map(|r| r.angle_deg),
            fallback: reset.is_some_and(|r| r.fallback),
            translation: gt,
            curvature: gc,
            relayout,
        })
    }

    /// Runs `n` steps.
    pub fn run<R: Redirector + ?Sized, O: Observer + ?Sized>(
        &mut self,
        n: u64,
        r: &mut R,
        obs: &mut O,
    ) -> Result<(), Error> {
        for _ in 0..n {
            self.step(r, obs)?;
        }
        Ok(())
    }

    /// Places the random obstacles anew (`RandomLayout::place`, clear of the user).
    fn place_obstacles(&mut self) -> Result<(), Error> {
        let Some(l) = self.layout else { return Ok(()) };
        self.space = l.place(
            &self.space,
            &self.fixed,
            &[self.user.phys_pos],
            self.buffer,
            &mut self.layout_rng,
        )?;
        self.forget_checks();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::registry::Registry;
    use crate::scenario::Scenario;

    /// Without gains a timed turn ends where the instant turn does, at any speed, so the walk
    /// and its resets are the instant turns' (only the time differs). At 1 deg/s the 0.1 s
    /// ticks of a turn added up their f32 rounding and moved the resets.
    #[test]
    fn timed_turns_without_gains_land_on_the_instant_turn() {
        let reg = Registry::builtin();
        let run = |turn_speed: Option<f32>| {
            let s = Scenario {
                controller: reg.controller_spec("none").unwrap(),
                turn_speed,
                steps: 20_000,
                ..Scenario::default()
            };
            let mut j = reg.journey(&s).unwrap();
            j.run_to_stop(&mut ()).unwrap();
            let u = j.sim.user();
            let pose = [u.phys_pos.x, u.phys_pos.y, u.phys_heading, u.virt_heading];
            (j.summary().resets, pose.map(f32::to_bits))
        };
        let instant = run(None);
        for w in [1.0, 7.0, 90.0, 3600.0] {
            assert_eq!(run(Some(w)), instant, "{w} deg/s");
        }
    }
}
