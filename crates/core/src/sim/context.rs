//! What a decision may read: the `Context` the simulation builds per decision.

use crate::geom::Space;
use crate::sim::others::OtherUser;
use crate::sim::{Pose, User};
use crate::units::{RAYS, STEP_SECONDS};
use glam::Vec2;
use std::cell::OnceCell;
use std::collections::VecDeque;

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
    others: &'a [OtherUser],
    peers: &'a [Peer<'a>],
    rays: OnceCell<[f32; RAYS]>,
}

/// A user of another physical room of the same crowd (OpenRDW2's separate spaces, Xu et al.
/// 2023): where it stands in its own room's frame, that room, and how far it still walks
/// (virtual metres) to its current target. A decision sees the peers only in separate rooms.
#[derive(Clone, Copy)]
pub struct Peer<'a> {
    /// The user's index in the crowd.
    pub id: usize,
    /// Physical position in its own room's frame.
    pub pos: Vec2,
    /// Physical heading (radians).
    pub heading: f32,
    /// Unit physical direction.
    pub dir: Vec2,
    /// Its room (walls and obstacles, moving ones where they are).
    pub space: &'a Space,
    /// Virtual metres still to walk to its current target (`User::remaining`).
    pub remaining: f32,
    /// Its reset buffer (m).
    pub buffer: f32,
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
            others: &[],
            peers: &[],
            rays: OnceCell::new(),
        }
    }
    /// The same context with the other users in the room (the crowd simulation's).
    pub fn with_others(mut self, others: &'a [OtherUser]) -> Self {
        self.others = others;
        self
    }
    /// The other users in the same physical room (none when the user walks alone, and in
    /// separate rooms). A single-user method ignores them; resets keep the users apart.
    pub fn others(&self) -> &'a [OtherUser] {
        self.others
    }
    /// The same context with the users of the other rooms (the crowd simulation's, separate
    /// rooms only).
    pub fn with_peers(mut self, peers: &'a [Peer<'a>]) -> Self {
        self.peers = peers;
        self
    }
    /// The users of the other physical rooms, each with its room (separate rooms, OpenRDW2);
    /// none when the user walks alone or shares its room.
    pub fn peers(&self) -> &'a [Peer<'a>] {
        self.peers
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
        self.rays.get_or_init(|| {
            let mut r = rays(self.space, self.user);
            cut_at_users(&mut r, self.user, self.others);
            r
        })
    }
    /// Vector from the user to the room centre.
    pub fn to_centre(&self) -> Vec2 {
        self.space.centre() - self.user.phys_pos
    }
}

/// The radius (m) of the circle another user is to the range finder (issue 25: the rays see
/// other users as circles); about a person's half shoulder width.
pub const USER_BODY_RADIUS: f32 = 0.3;

/// Shortens each ray that meets another user's circle (`USER_BODY_RADIUS`) to that hit; a
/// user inside a circle sees it at distance 0. Nothing changes without other users.
pub fn cut_at_users(rays: &mut [f32; RAYS], user: &User, others: &[OtherUser]) {
    let r2 = USER_BODY_RADIUS * USER_BODY_RADIUS;
    for o in others {
        let c = o.pos - user.phys_pos;
        let far = c.length() - USER_BODY_RADIUS;
        if rays.iter().all(|d| *d <= far) {
            continue;
        }
        for (k, d) in rays.iter_mut().enumerate() {
            let a = user.phys_heading + (k as f32) * std::f32::consts::TAU / RAYS as f32;
            let u = crate::geom::math::dir(a);
            // |t u - c|^2 = r^2: t = u.c -+ sqrt((u.c)^2 - |c|^2 + r^2).
            let b = u.dot(c);
            let disc = b * b - c.length_squared() + r2;
            if disc < 0.0 {
                continue;
            }
            let s = disc.sqrt();
            let t = if b - s >= 0.0 {
                b - s
            } else if b + s >= 0.0 {
                0.0
            } else {
                continue;
            };
            if t < *d {
                *d = t;
            }
        }
    }
}

/// The 60 range-finder distances (metres), one every 6 degrees counter-clockwise from the
/// heading, capped at the room's diagonal.
pub fn rays(space: &Space, user: &User) -> [f32; RAYS] {
    space.ray_fan(user.phys_pos, user.phys_heading, space.diagonal())
}
