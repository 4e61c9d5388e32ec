//! The simulation step of the paper's framework (SPEC section 2): a point user walking 0.1 m
//! per step toward virtual targets, redirected by a three-part controller and reset at walls
//! and obstacles.

use crate::controller::{Context, MAX_CURVATURE, MAX_TRANSLATION, MIN_TRANSLATION, User};
use crate::error::Error;
use crate::math::{dir, wrap_angle, wrap_deg_360};
use crate::metrics::{Metrics, Summary};
use crate::parts::Controller;
use crate::path::{PathGen, PathModel};
use crate::scenario::{Scenario, check_reset_buffer, check_room_fits_buffer};
use crate::space::{Obstacle, SURFACE_EPS, Space};
use glam::Vec2;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Physical length of one step, metres.
pub const STEP: f32 = 0.1;
/// Draws tried before random obstacles are declared impossible to place.
pub const MAX_PLACEMENT_DRAWS: usize = 1000;
/// Distance (m) at which the user counts as having reached the virtual target.
const REACHED: f32 = 1e-5;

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

/// One trace row.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TraceRow {
    pub step: u64,
    pub phys_x: f32,
    pub phys_z: f32,
    pub phys_heading_deg: f32,
    pub virt_x: f32,
    pub virt_z: f32,
    pub translation: f32,
    pub curvature: f32,
    pub reset: bool,
}

impl TraceRow {
    pub const CSV_HEADER: &'static str =
        "step,phys_x,phys_z,phys_heading_deg,virt_x,virt_z,translation,curvature,reset";
    pub fn csv(&self) -> String {
        format!(
            "{},{:.4},{:.4},{:.3},{:.4},{:.4},{:.5},{:.6},{}",
            self.step,
            self.phys_x,
            self.phys_z,
            self.phys_heading_deg,
            self.virt_x,
            self.virt_z,
            self.translation,
            self.curvature,
            self.reset as u8
        )
    }
}

/// Random-obstacle layout.
#[derive(Clone, Copy, Debug)]
struct RandomLayout {
    count: usize,
    size: f32,
    every: u64,
}

/// The decision context, built from disjoint fields so a part can be borrowed mutably beside it.
macro_rules! ctx {
    ($s:expr) => {
        Context {
            user: &$s.user,
            space: &$s.space,
            reset_buffer: $s.buffer,
            step: $s.step,
            last_translation: $s.last_translation,
            last_curvature: $s.last_curvature,
            action: $s.action,
        }
    };
}

/// A running journey.
pub struct Sim {
    space: Space,
    fixed: Vec<Obstacle>,
    layout: Option<RandomLayout>,
    buffer: f32,
    path: PathGen,
    path_rng: Pcg64Mcg,
    layout_rng: Pcg64Mcg,
    user: User,
    controller: Controller,
    step: u64,
    last_translation: f32,
    last_curvature: f32,
    action: f32,
    metrics: Metrics,
    /// A disc (centre, radius) every point of which is farther than the buffer from all
    /// geometry, so steps that stay inside it need no ray cast: most steps are in open space.
    safe_disc: Option<(Vec2, f32)>,
    /// The last reset check (position, heading direction, blocked): the trainer and
    /// `step` ask twice at the same pose, and near walls the answer is a ray cast.
    last_check: Option<(Vec2, Vec2, bool)>,
    trace_stride: u64,
    trace: Vec<TraceRow>,
}

impl Sim {
    /// Builds a journey from a scenario, its resolved path, and a controller. Checks the room,
    /// the obstacles and the start pose, and places the first random obstacles.
    pub fn new(
        scenario: &Scenario,
        path: PathModel,
        controller: Controller,
    ) -> Result<Self, Error> {
        let space = scenario.space()?;
        let buffer = scenario.reset_buffer;
        let (pos, heading) = match scenario.start {
            Some([x, z, h]) => {
                if !(x.is_finite() && z.is_finite() && h.is_finite()) {
                    return Err(Error::invalid(
                        "start",
                        "needs three finite numbers: x, z, heading in degrees",
                    ));
                }
                (Vec2::new(x, z), h.to_radians())
            }
            None => (space.centre(), std::f32::consts::FRAC_PI_2),
        };
        if !space.is_free(pos) {
            return Err(Error::invalid(
                "start",
                format!(
                    "({}, {}) is outside the room or inside an obstacle",
                    pos.x, pos.y
                ),
            ));
        }
        if space.clearance(pos) <= buffer + SURFACE_EPS {
            return Err(Error::invalid(
                "start",
                format!(
                    "({}, {}) is within the reset buffer of {} m",
                    pos.x, pos.y, buffer
                ),
            ));
        }
        let layout = (scenario.obstacles.random > 0).then_some(RandomLayout {
            count: scenario.obstacles.random,
            size: scenario.obstacles.size,
            every: scenario.obstacles.replace_every,
        });
        let seed = scenario.seed;
        let mut sim = Sim {
            fixed: space.obstacles().to_vec(),
            space,
            layout,
            buffer,
            path: PathGen::new(path),
            // Separate streams: obstacle draws never shift the virtual path.
            path_rng: Pcg64Mcg::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15),
            layout_rng: Pcg64Mcg::seed_from_u64(
                seed.wrapping_mul(0xd1b5_4a32_d192_ed03) ^ 0x5851_f42d,
            ),
            user: User {
                phys_pos: pos,
                phys_heading: wrap_angle(heading),
                phys_dir: dir(wrap_angle(heading)),
                virt_pos: Vec2::ZERO,
                virt_heading: std::f32::consts::FRAC_PI_2,
                target: Vec2::ZERO,
                remaining: 0.0,
            },
            controller,
            step: 0,
            last_translation: 1.0,
            last_curvature: 0.0,
            action: 0.0,
            metrics: Metrics::default(),
            safe_disc: None,
            last_check: None,
            trace_stride: 0,
            trace: Vec::new(),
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
    pub fn controller(&self) -> &Controller {
        &self.controller
    }
    /// Swaps the controller mid-walk (the page's switch); the walk goes on.
    pub fn set_controller(&mut self, controller: Controller) {
        self.controller = controller;
    }
    /// Gains applied at the last step.
    pub fn last_gains(&self) -> (f32, f32) {
        (self.last_translation, self.last_curvature)
    }
    /// Sets the action read by `External` parts at the next decision.
    pub fn set_action(&mut self, a: f32) {
        self.action = a;
    }
    /// Records a trace row every `stride` steps (0: off) and at every reset.
    pub fn set_trace_stride(&mut self, stride: u64) {
        self.trace_stride = stride;
    }
    /// Takes the trace recorded so far.
    pub fn take_trace(&mut self) -> Vec<TraceRow> {
        std::mem::take(&mut self.trace)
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

    /// Drops the cached reset-check results after the geometry or the buffer changed.
    fn forget_checks(&mut self) {
        self.safe_disc = None;
        self.last_check = None;
    }

    /// Step 1: if the target was reached, make the next one and turn to face it (physical
    /// heading turns by the same angle). Idempotent.
    pub fn ensure_target(&mut self) {
        if self.user.remaining > REACHED {
            return;
        }
        let leg = self.path.next_leg(&mut self.path_rng);
        let u = &mut self.user;
        u.virt_heading = wrap_angle(u.virt_heading + leg.turn);
        u.set_phys_heading(u.phys_heading + leg.turn);
        u.target = u.virt_pos + leg.distance * dir(u.virt_heading);
        u.remaining = leg.distance;
    }

    /// Whether a full step from `p` along `d` is allowed (`Space::step_ok` with this run's buffer).
    fn step_ok(&self, p: Vec2, d: Vec2) -> bool {
        self.space.step_ok(p, d, STEP, self.buffer)
    }

    /// Whether the next full step along the current heading would bring the user within
    /// the reset buffer of a wall or obstacle (the reset check of SPEC section 2).
    pub fn blocked(&mut self) -> bool {
        let p = self.user.phys_pos;
        let d = self.user.phys_dir();
        if let Some((c, r)) = self.safe_disc
            && (p + STEP * d - c).length() <= r
        {
            return false;
        }
        if let Some((q, e, b)) = self.last_check
            && q == p
            && e == d
        {
            return b;
        }
        let blocked = !self.step_ok(p, d);
        if !blocked {
            let r = self.space.clearance(p) - self.buffer - SURFACE_EPS;
            self.safe_disc = (r > STEP).then_some((p, r));
        }
        self.last_check = Some((p, d, blocked));
        blocked
    }

    /// A reset: the reset part picks the heading; if that heading is blocked, T2F's is used.
    fn do_reset(&mut self) -> Result<(f32, bool), Error> {
        let old = self.user.phys_heading;
        let chosen = self.controller.reset.heading(&ctx!(self))?;
        if !chosen.is_finite() {
            return Err(Error::Part {
                part: "reset".into(),
                step: self.step,
                message: format!("heading is {chosen}"),
            });
        }
        let p = self.user.phys_pos;
        let mut new = wrap_angle(chosen);
        let mut fallback = false;
        if !self.step_ok(p, dir(new)) {
            fallback = true;
            new = self.space.furthest_free(p, self.buffer).0;
            if !self.step_ok(p, dir(new)) {
                // T2F's line grazes a wall right beside the user: take the longest allowed
                // step direction of a 1-degree scan instead.
                let best = (0..360)
                    .map(|k| (k as f32).to_radians())
                    .filter(|a| self.step_ok(p, dir(*a)))
                    .map(|a| (a, self.space.free_length(p, dir(a), self.buffer, f32::MAX)))
                    .max_by(|x, y| x.1.total_cmp(&y.1));
                match best {
                    Some((a, _)) => new = wrap_angle(a),
                    None => {
                        return Err(Error::Trapped {
                            step: self.step,
                            x: p.x,
                            z: p.y,
                        });
                    }
                }
            }
        }
        self.user.set_phys_heading(new);
        let angle = wrap_deg_360(wrap_angle(new - old).to_degrees());
        self.metrics.record_reset(angle, fallback);
        Ok((angle, fallback))
    }

    /// Steps 1 and 5 before a move: the next target if the last was reached, then a reset
    /// if the step ahead is blocked. Returns the reset's turn (degrees) and whether it fell
    /// back to T2F. Idempotent, so the trainer can settle a reset before asking for an action.
    pub fn prepare(&mut self) -> Result<Option<(f32, bool)>, Error> {
        self.ensure_target();
        if self.blocked() {
            self.do_reset().map(Some)
        } else {
            Ok(None)
        }
    }

    /// One step of the journey (SPEC section 2).
    pub fn step(&mut self) -> Result<StepInfo, Error> {
        let reset = self.prepare()?;
        let gt = self.controller.translation.gain(&ctx!(self))?;
        let gc = self.controller.curvature.gain(&ctx!(self))?;
        if !gt.is_finite() {
            return Err(Error::Part {
                part: "translation".into(),
                step: self.step,
                message: format!("gain is {gt}"),
            });
        }
        if !gc.is_finite() {
            return Err(Error::Part {
                part: "curvature".into(),
                step: self.step,
                message: format!("gain is {gc}"),
            });
        }
        let gt = gt.clamp(MIN_TRANSLATION, MAX_TRANSLATION);
        let gc = gc.clamp(-MAX_CURVATURE, MAX_CURVATURE);

        let u = &mut self.user;
        let vd = (gt * STEP).min(u.remaining);
        let pd = vd / gt;
        u.phys_pos += pd * u.phys_dir;
        let frac = vd / u.remaining;
        u.remaining -= vd;
        if u.remaining <= REACHED {
            u.virt_pos = u.target;
            u.remaining = 0.0;
        } else {
            u.virt_pos += (u.target - u.virt_pos) * frac;
        }
        // Positive curvature turns clockwise, i.e. decreases the heading.
        u.set_phys_heading(u.phys_heading - gc * pd);

        self.metrics
            .record_step(pd, vd, gt - self.last_translation, gc - self.last_curvature);
        self.last_translation = gt;
        self.last_curvature = gc;
        self.step += 1;

        let mut relayout = false;
        if let Some(l) = self.layout
            && l.every > 0
            && self.step % l.every == 0
        {
            self.place_obstacles()?;
            relayout = true;
        }
        if self.trace_stride > 0 && (self.step % self.trace_stride == 0 || reset.is_some()) {
            self.trace.push(self.trace_row(reset.is_some()));
        }
        Ok(StepInfo {
            reset_angle_deg: reset.map(|r| r.0),
            fallback: reset.is_some_and(|r| r.1),
            translation: gt,
            curvature: gc,
            relayout,
        })
    }

    /// Runs `n` steps.
    pub fn run(&mut self, n: u64) -> Result<(), Error> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    fn trace_row(&self, reset: bool) -> TraceRow {
        let u = &self.user;
        TraceRow {
            step: self.step,
            phys_x: u.phys_pos.x,
            phys_z: u.phys_pos.y,
            phys_heading_deg: u.phys_heading.to_degrees(),
            virt_x: u.virt_pos.x,
            virt_z: u.virt_pos.y,
            translation: self.last_translation,
            curvature: self.last_curvature,
            reset,
        }
    }

    /// Places the random obstacles anew: uniformly, fully inside the room, overlaps allowed,
    /// re-drawn until the user is clear of them and the buffer and can still take a step.
    fn place_obstacles(&mut self) -> Result<(), Error> {
        let Some(l) = self.layout else { return Ok(()) };
        let (lo, hi) = self.space.bounds();
        let half = l.size / 2.0;
        let p = self.user.phys_pos;
        for _ in 0..MAX_PLACEMENT_DRAWS {
            let mut all = self.fixed.clone();
            for _ in 0..l.count {
                let x = lo.x + half + (hi.x - lo.x - l.size) * self.layout_rng.random::<f32>();
                let z = lo.y + half + (hi.y - lo.y - l.size) * self.layout_rng.random::<f32>();
                all.push(Obstacle::square(Vec2::new(x, z), l.size));
            }
            if !all[self.fixed.len()..]
                .iter()
                .all(|o| self.space.obstacle_fits(o))
            {
                continue;
            }
            let mut trial = self.space.clone();
            if trial.set_obstacles(all).is_err() {
                continue;
            }
            let (a, _) = trial.furthest_free(p, self.buffer);
            if trial.clearance(p) > self.buffer + SURFACE_EPS
                && trial.step_ok(p, dir(a), STEP, self.buffer)
            {
                self.space = trial;
                self.forget_checks();
                return Ok(());
            }
        }
        Err(Error::Placement {
            count: l.count,
            size: l.size,
            x: p.x,
            z: p.y,
            attempts: MAX_PLACEMENT_DRAWS,
        })
    }
}
