//! Separate-space redirection (Xu et al. 2023, "Multi-User Redirected Walking in Separate
//! Physical Spaces for Online VR Scenarios", IEEE TVCG; OpenRDW2
//! `Redirectors/SeparateSpace_Redirector.cs`, its resetter and the global decision
//! `GlobalConfiguration.SeparateSpaceDecision`).
//!
//! Users in separate rooms share one virtual world, and a reset of one is a reset of all
//! (the crowd's `sync` cause). Each user estimates the range of distance it can walk before
//! its next collision over the steering it can choose: straight, and arcs left and right of
//! radius `R / cos(i pi / 10)`, i = 0..4, R = 7.5 m (the curvature threshold). A user "must
//! reset" before its next virtual target when even its furthest option at the largest
//! translation gain walks less virtual distance than is left to the target. If nobody must,
//! every user steers to the safest 0.5 m square it can reach when it reaches its target
//! (`GuideToSafePos`; safety is the sum over 30 directions of 1 / the furthest collision
//! distance). If some must, the common time `t*` is the earliest of their latest collisions:
//! the user that owns it takes its furthest option (`GuideToFurthest`); every other user steers
//! to the square with the most room it can reach at `t*` (`GuideToMaxTimePos`), so the one
//! synchronised reset at `t*` finds everybody well placed. At a reset the same decision is made
//! over every reset direction (`ResetAndGuideToSafePos`, `ResetAndGuideToFurthest`,
//! `ResetAndGuideToMaxTimePos`) and gives the new heading. Each user computes the whole
//! decision itself from the peers it sees (`Context::peers`), which is deterministic and gives
//! the same `t*` to all, so no shared state is needed.
//!
//! Simplified from OpenRDW2, on purpose:
//! - Time is measured in physical metres (our users walk a fixed physical step per cycle, so
//!   the common clock is the physical distance); OpenRDW2 walks a fixed virtual speed. Hence
//!   "must reset" is `max distance x 1.26 < virtual metres left`, the target time of
//!   `GuideToSafePos` ranges over `[left / 1.26, left / 0.86]` physical metres (the gain that
//!   meets it is `left / distance`), and the guided cases other than that use the largest gain
//!   1.26, as OpenRDW2's furthest cases do.
//! - Collision distances are exact distances along the straight line or arc to the reset
//!   buffer (sphere tracing on `Space::clearance`), not OpenRDW2's per-segment formulas (its
//!   line distance divides by an angle and its arc distance subtracts 1.5 buffers).
//! - Squares are the 0.5 m grid over the room's bounding box in the room's own frame (not
//!   OpenRDW2's hard-coded per-avatar origins), kept when their centre is farther than the
//!   buffer from every wall and obstacle; they are computed once per room at the first
//!   decision (a moving obstacle's later places are not in them). A target square is judged by
//!   the end point of each option at 5 distances, not by a separate reachability search.
//! - The decision is re-made when this user or a peer reaches a target (a peer's `remaining`
//!   grows) and at resets; between, the gains stay. `IsResetValuable` (a voluntary reset) is
//!   not used.
//! - The reset (OpenRDW2 `SeparateSpace_Resetter.cs`) turns to the chosen direction the long
//!   way, as every reset of this simulation does (`ResetStyle::FullTurn`); the resetter's
//!   extra turn of the virtual view toward the waypoint (`angle2Waypoint`) is not modelled:
//!   a reset here changes the physical heading only.
//! - Alone (no peers) the same rules hold with one user: it takes its furthest option at gain
//!   1.26 when it cannot reach its target, else steers to the safest square at the target.

use crate::error::Error;
use crate::geom::Space;
use crate::geom::math::dir;
use crate::registry::{Info, Registry};
use crate::sim::{Context, Gains, Redirector};
use crate::units::{MAX_CURVATURE, MAX_TRANSLATION, MIN_TRANSLATION, STEP};
use glam::Vec2;
use libm::{cosf, sinf};
use std::f32::consts::{PI, TAU};

/// Side of a position square (m), OpenRDW2's `SQUARELENGTH`.
pub const SQUARE: f32 = 0.5;
/// Arc radii per side, OpenRDW2's `K`.
pub const RADII: usize = 5;
/// Directions scanned at a reset and for a square's safety (every 12 degrees).
pub const DIRECTIONS: usize = 30;
/// Distances along the target-time interval tried per option.
const SAMPLES: usize = 5;

/// The steering options: curvature gain (radians per physical metre, positive clockwise),
/// straight first, then left and right for each radius `R / cos(i pi / 2K)`.
pub fn options() -> [f32; 1 + 2 * RADII] {
    let mut o = [0.0; 1 + 2 * RADII];
    for i in 0..RADII {
        let r = (1.0 / MAX_CURVATURE) / cosf(PI / (2 * RADII) as f32 * i as f32);
        o[1 + 2 * i] = -1.0 / r; // left: counter-clockwise
        o[2 + 2 * i] = 1.0 / r; // right: clockwise
    }
    o
}

/// Where a user at `p` heading `h` is after `s` physical metres at curvature gain `gc`
/// (libm's sine and cosine: the same bits native and in wasm32).
pub fn point_on(p: Vec2, h: f32, gc: f32, s: f32) -> Vec2 {
    if gc == 0.0 {
        return p + s * dir(h);
    }
    let k = -gc; // heading grows by k per metre
    let a = h + k * s;
    p + Vec2::new(sinf(a) - sinf(h), cosf(h) - cosf(a)) / k
}

/// Physical metres a user at `p` heading `h` can walk at curvature gain `gc` before coming
/// within `buffer` of a wall or obstacle of `space`, at most `cap` (0 if it is there already).
pub fn collision_distance(space: &Space, p: Vec2, h: f32, gc: f32, buffer: f32, cap: f32) -> f32 {
    const EPS: f32 = 1e-3;
    if space.clearance(p) <= buffer + EPS {
        return 0.0;
    }
    if gc == 0.0 {
        return space.free_length(p, dir(h), buffer, cap).min(cap);
    }
    let mut s = 0.0;
    for _ in 0..2000 {
        let m = space.clearance(point_on(p, h, gc, s)) - buffer;
        if m <= EPS {
            return s;
        }
        s += m;
        if s >= cap {
            return cap;
        }
    }
    s.min(cap)
}

/// The longest distance worth estimating in `space` (four diagonals).
fn cap_of(space: &Space) -> f32 {
    4.0 * space.diagonal()
}

/// Each option's collision distance from `p` heading `h` (in `options()` order).
pub fn collision_params(space: &Space, p: Vec2, h: f32, buffer: f32) -> [f32; 1 + 2 * RADII] {
    let cap = cap_of(space);
    options().map(|gc| collision_distance(space, p, h, gc, buffer, cap))
}

/// `(min, max)` of the collision distances (OpenRDW2 `GetDisRange`).
fn range(d: &[f32]) -> (f32, f32) {
    d.iter()
        .fold((f32::MAX, 0.0f32), |(lo, hi), &x| (lo.min(x), hi.max(x)))
}

/// The directions scanned at resets: every 12 degrees from angle 0.
fn direction(k: usize) -> f32 {
    TAU / DIRECTIONS as f32 * k as f32
}

/// The `(min, max)` collision distance over every direction a reset may turn to (directions
/// whose first step is blocked left out; OpenRDW2 `GetResetTimeRange`).
fn reset_range(space: &Space, p: Vec2, buffer: f32) -> (f32, f32) {
    let mut r = (f32::MAX, 0.0f32);
    for k in 0..DIRECTIONS {
        let h = direction(k);
        if !space.step_ok(p, dir(h), STEP, buffer) {
            continue;
        }
        let (lo, hi) = range(&collision_params(space, p, h, buffer));
        r = (r.0.min(lo), r.1.max(hi));
    }
    if r.0 > r.1 { (0.0, 0.0) } else { r }
}

/// The 0.5 m squares of a room with their safety (sum over 30 directions of 1 / furthest
/// collision distance; smaller is safer) and room (the largest furthest distance).
struct Squares {
    origin: Vec2,
    nx: usize,
    ny: usize,
    buffer: f32,
    cells: Vec<Option<(f32, f32)>>,
}

impl Squares {
    fn new(space: &Space, buffer: f32) -> Self {
        let (lo, hi) = space.bounds();
        let nx = ((hi.x - lo.x) / SQUARE).ceil().max(0.0) as usize;
        let ny = ((hi.y - lo.y) / SQUARE).ceil().max(0.0) as usize;
        let mut cells = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let c = lo + SQUARE * Vec2::new(i as f32 + 0.5, j as f32 + 0.5);
                if space.clearance(c) <= buffer {
                    cells.push(None);
                    continue;
                }
                let (mut safe, mut most) = (0.0f32, 0.0f32);
                for k in 0..DIRECTIONS {
                    let far = range(&collision_params(space, c, direction(k), buffer)).1;
                    safe += 1.0 / far.max(1e-3);
                    most = most.max(far);
                }
                cells.push(Some((safe, most)));
            }
        }
        Squares {
            origin: lo,
            nx,
            ny,
            buffer,
            cells,
        }
    }

    fn at(&self, p: Vec2) -> Option<(f32, f32)> {
        let q = (p - self.origin) / SQUARE;
        if !(q.x >= 0.0 && q.y >= 0.0) {
            return None;
        }
        let (i, j) = (q.x as usize, q.y as usize);
        if i >= self.nx || j >= self.ny {
            return None;
        }
        self.cells[j * self.nx + i]
    }
}

/// What a square is judged by: least safety value, or most room.
#[derive(Clone, Copy)]
enum Aim {
    Safe,
    Room,
}

/// A plan: heading (for a reset), curvature and translation gains.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Plan {
    heading: f32,
    curvature: f32,
    translation: f32,
}

/// The separate-space redirector (see the module).
#[derive(Default)]
pub struct SeparateSpace {
    squares: Option<Squares>,
    plan: Option<Plan>,
    last_remaining: f32,
    peer_remaining: Vec<(usize, f32)>,
    /// A reset made the plan of this cycle: the gains keep it.
    fresh: bool,
}

/// One user's state as the decision needs it.
struct Who<'a> {
    space: &'a Space,
    pos: Vec2,
    heading: f32,
    remaining: f32,
    buffer: f32,
}

impl SeparateSpace {
    pub fn new() -> Self {
        Self::default()
    }

    fn squares(&mut self, space: &Space, buffer: f32) -> &Squares {
        let stale = self.squares.as_ref().is_none_or(|s| {
            s.buffer != buffer
                || s.origin != space.bounds().0
                || s.nx != ((space.bounds().1.x - s.origin.x) / SQUARE).ceil() as usize
        });
        if stale {
            self.squares = Some(Squares::new(space, buffer));
        }
        self.squares.as_ref().expect("set above")
    }

    fn everyone<'a>(ctx: &Context<'a>) -> (Who<'a>, Vec<Who<'a>>) {
        let u = ctx.user();
        let me = Who {
            space: ctx.space(),
            pos: u.phys_pos,
            heading: u.phys_heading,
            remaining: u.remaining,
            buffer: ctx.reset_buffer(),
        };
        let peers = ctx
            .peers()
            .iter()
            .map(|p| Who {
                space: p.space,
                pos: p.pos,
                heading: p.heading,
                remaining: p.remaining,
                buffer: p.buffer,
            })
            .collect();
        (me, peers)
    }

    /// The common decision (`SeparateSpaceDecision`) for this user. `at_reset`: over every
    /// reset direction (the heading is chosen), else along the current heading.
    fn decide(&mut self, ctx: &Context, at_reset: bool) -> Plan {
        let (me, peers) = Self::everyone(ctx);
        let latest = |w: &Who| {
            if at_reset {
                reset_range(w.space, w.pos, w.buffer).1
            } else {
                range(&collision_params(w.space, w.pos, w.heading, w.buffer)).1
            }
        };
        // Must reset: even the furthest option at the largest gain ends short of the target.
        let must = |w: &Who, far: f32| far * MAX_TRANSLATION < w.remaining;
        let mine = latest(&me);
        let mut t_star = if must(&me, mine) { mine } else { f32::MAX };
        for w in &peers {
            let far = latest(w);
            if must(w, far) {
                t_star = t_star.min(far);
            }
        }
        let headings: Vec<f32> = if at_reset {
            (0..DIRECTIONS)
                .map(direction)
                .filter(|h| me.space.step_ok(me.pos, dir(*h), STEP, me.buffer))
                .collect()
        } else {
            vec![me.heading]
        };
        let furthest = || {
            let mut best = (f32::MIN, me.heading, 0.0);
            for &h in &headings {
                let d = collision_params(me.space, me.pos, h, me.buffer);
                for (gc, far) in options().into_iter().zip(d) {
                    if far > best.0 {
                        best = (far, h, gc);
                    }
                }
            }
            Plan {
                heading: best.1,
                curvature: best.2,
                translation: MAX_TRANSLATION,
            }
        };
        if t_star == f32::MAX {
            // Nobody must reset: the safest square at the target.
            let lo = me.remaining / MAX_TRANSLATION;
            let hi = me.remaining / MIN_TRANSLATION;
            let guided = self.guide(&me, &headings, lo, hi, Aim::Safe, None);
            return guided.unwrap_or_else(furthest);
        }
        if must(&me, mine) && mine == t_star {
            return furthest();
        }
        // Be where there is most room at t* (or at the target, if that comes first).
        let s = t_star.min(me.remaining / MAX_TRANSLATION);
        self.guide(&me, &headings, s, s, Aim::Room, Some(MAX_TRANSLATION))
            .unwrap_or_else(furthest)
    }

    /// The best square reachable from `me` along an option of one of `headings` after `lo..=hi`
    /// physical metres without a collision; the gain is `gain`, or the one that makes the
    /// distance meet the target (`remaining / s`).
    fn guide(
        &mut self,
        me: &Who,
        headings: &[f32],
        lo: f32,
        hi: f32,
        aim: Aim,
        gain: Option<f32>,
    ) -> Option<Plan> {
        let squares = self.squares(me.space, me.buffer);
        let mut best: Option<(f32, Plan)> = None;
        for &h in headings {
            let d = collision_params(me.space, me.pos, h, me.buffer);
            for (gc, far) in options().into_iter().zip(d) {
                for k in 0..SAMPLES {
                    let s = lo + (hi - lo) * k as f32 / (SAMPLES - 1) as f32;
                    if s > far {
                        break;
                    }
                    let Some((safe, room)) = squares.at(point_on(me.pos, h, gc, s)) else {
                        continue;
                    };
                    let score = match aim {
                        Aim::Safe => safe,
                        Aim::Room => -room,
                    };
                    if best.is_none_or(|(b, _)| score < b) {
                        let gt = gain.unwrap_or(if s > 0.0 { me.remaining / s } else { 1.0 });
                        let plan = Plan {
                            heading: h,
                            curvature: gc,
                            translation: gt.clamp(MIN_TRANSLATION, MAX_TRANSLATION),
                        };
                        best = Some((score, plan));
                    }
                }
            }
        }
        best.map(|b| b.1)
    }

    /// Whether a target was reached since the last decision, by this user or a peer.
    fn event(&mut self, ctx: &Context) -> bool {
        let mut ev = self.plan.is_none();
        let rem = ctx.user().remaining;
        ev |= rem > self.last_remaining + 1e-6;
        self.last_remaining = rem;
        for p in ctx.peers() {
            match self.peer_remaining.iter_mut().find(|(id, _)| *id == p.id) {
                Some((_, last)) => {
                    ev |= p.remaining > *last + 1e-6;
                    *last = p.remaining;
                }
                None => {
                    ev = true;
                    self.peer_remaining.push((p.id, p.remaining));
                }
            }
        }
        ev
    }
}

impl Redirector for SeparateSpace {
    fn gains(&mut self, ctx: &Context) -> Result<Gains, Error> {
        let ev = self.event(ctx);
        if !std::mem::take(&mut self.fresh) && ev {
            self.plan = Some(self.decide(ctx, false));
        }
        let p = self.plan.unwrap_or(Plan {
            heading: 0.0,
            curvature: 0.0,
            translation: 1.0,
        });
        Ok(Gains {
            translation: p.translation,
            curvature: p.curvature,
        })
    }

    fn reset_heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        let mut plan = self.decide(ctx, true);
        if !ctx.space().step_ok(
            ctx.user().phys_pos,
            dir(plan.heading),
            STEP,
            ctx.reset_buffer(),
        ) {
            // No direction is free at all: T2F's, straight.
            plan.heading = ctx
                .space()
                .furthest_free(ctx.user().phys_pos, ctx.reset_buffer())
                .0;
            plan.curvature = 0.0;
        }
        self.plan = Some(plan);
        self.fresh = true;
        Ok(plan.heading)
    }

    fn restart(&mut self) {
        *self = Self::default();
    }
}

pub(crate) fn register(r: &mut Registry) {
    r.register_redirector(
        Info::new(
            "separate-space",
            "separate rooms: steer (straight or arcs, gain 0.86-1.26) so the users' next collisions come at one time, reset all together toward the roomiest reachable square",
            "Xu et al. 2023 (IEEE TVCG); OpenRDW2 SeparateSpace_Redirector.cs",
        ),
        || Box::new(SeparateSpace::new()),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::RoomShape;

    fn room5() -> Space {
        Space::new(&RoomShape::Rect {
            width: 5.0,
            depth: 5.0,
        })
        .unwrap()
    }

    /// From the centre of a 5 x 5 room (walls at +-2.5) facing +x with a 0.4 m buffer: the
    /// straight line meets the buffer after 2.5 - 0.4 = 2.1 m.
    #[test]
    fn straight_collision_is_the_distance_to_the_buffer() {
        let d = collision_distance(&room5(), Vec2::ZERO, 0.0, 0.0, 0.4, 100.0);
        assert!((d - 2.1).abs() < 1e-3, "{d}");
        // Facing the corner: 2.1 sqrt 2.
        let d = collision_distance(&room5(), Vec2::ZERO, PI / 4.0, 0.0, 0.4, 100.0);
        assert!((d - 2.1 * 2f32.sqrt()).abs() < 2e-3, "{d}");
    }

    /// The left arc of radius 7.5 from the centre facing +x: centre (0, 7.5), x = 7.5 sin a,
    /// reaching x = 2.1 at sin a = 0.28 (y = 7.5 (1 - cos a) = 0.30 < 2.1, so the east wall
    /// is the one met): arc length 7.5 asin 0.28 = 2.1286 m. The right arc is its mirror.
    #[test]
    fn arc_collision_is_the_arc_length_to_the_buffer() {
        let gc = -MAX_CURVATURE;
        let d = collision_distance(&room5(), Vec2::ZERO, 0.0, gc, 0.4, 100.0);
        let want = 7.5 * 0.28f32.asin();
        assert!((d - want).abs() < 2e-3, "{d} vs {want}");
        let r = collision_distance(&room5(), Vec2::ZERO, 0.0, -gc, 0.4, 100.0);
        assert!((r - want).abs() < 2e-3, "{r} vs {want}");
        // And the end point is where the hand computation puts it.
        let e = point_on(Vec2::ZERO, 0.0, gc, want);
        assert!(
            (e - Vec2::new(2.1, 7.5 * (1.0 - 0.96f32))).length() < 1e-3,
            "{e}"
        );
        // The options: straight, then 7.5 m left and right first.
        let o = options();
        assert_eq!(o[0], 0.0);
        assert!((o[1] + MAX_CURVATURE).abs() < 1e-7 && (o[2] - MAX_CURVATURE).abs() < 1e-7);
        assert!(o[9].abs() < o[7].abs() && o[9] < 0.0);
    }

    fn ctx_plan(me: &crate::sim::User, peers: &[crate::sim::Peer], at_reset: bool) -> Plan {
        let space = room5();
        let history = std::collections::VecDeque::new();
        let ctx = Context::new(me, &space, 0.4, 0, (1.0, 0.0), &history).with_peers(peers);
        SeparateSpace::new().decide(&ctx, at_reset)
    }

    /// The common time: alone and far from its target, the user takes its furthest option at
    /// gain 1.26; with a peer whose latest collision comes sooner, it instead steers so that
    /// at that time (the peer's latest collision) it stands where there is most room, on an
    /// option free at least that far.
    #[test]
    fn a_sooner_peer_sets_the_common_time() {
        let space = room5();
        let mut me = crate::sim::User::at(Vec2::ZERO, 0.0);
        me.remaining = 100.0;
        let d = collision_params(&space, Vec2::ZERO, 0.0, 0.4);
        let (_, mine) = range(&d);
        let alone = ctx_plan(&me, &[], false);
        let best = options()[d.iter().position(|x| *x == mine).unwrap()];
        assert_eq!(
            (alone.curvature, alone.translation),
            (best, MAX_TRANSLATION)
        );

        let peer_pos = Vec2::new(1.5, 1.0);
        let peer = crate::sim::Peer {
            id: 1,
            pos: peer_pos,
            heading: 0.0,
            dir: Vec2::X,
            space: &space,
            remaining: 100.0,
            buffer: 0.4,
        };
        let t = range(&collision_params(&space, peer_pos, 0.0, 0.4)).1;
        assert!(t < mine, "{t} {mine}");
        let p = ctx_plan(&me, &[peer], false);
        let k = options().iter().position(|g| *g == p.curvature).unwrap();
        assert!(d[k] >= t, "the option is free to t*: {} < {t}", d[k]);
        let sq = Squares::new(&space, 0.4);
        let room = |k: usize| {
            sq.at(point_on(Vec2::ZERO, 0.0, options()[k], t))
                .map(|c| c.1)
        };
        let most = (0..options().len())
            .filter(|k| d[*k] >= t)
            .filter_map(room)
            .fold(0.0f32, f32::max);
        assert_eq!(room(k), Some(most));
        assert_eq!(p.translation, MAX_TRANSLATION);

        // Nobody must reset (the targets are near): the gain meets the target at the square.
        me.remaining = 1.0;
        let mut near = peer;
        near.remaining = 0.5;
        let p = ctx_plan(&me, &[near], false);
        assert!(p.translation >= MIN_TRANSLATION && p.translation <= MAX_TRANSLATION);
        // At a reset the heading is one of the 30 directions and its first step is free.
        let r = ctx_plan(&me, &[near], true);
        let k = (r.heading / (TAU / DIRECTIONS as f32)).round();
        assert!((r.heading - k * TAU / DIRECTIONS as f32).abs() < 1e-5);
        assert!(space.step_ok(Vec2::ZERO, dir(r.heading), STEP, 0.4));
    }
}
