//! The simulated walker as one pose source of the driven core: it walks the simulation's
//! path (the same legs from the same seed) and moves by the gains the session decides, one
//! 0.1 s pose per step, turning on the spot at once to a reset's target. For the paper's
//! preset the session then makes the simulation's resets at the same steps and its gains
//! bit for bit (`tests/driven.rs`); it is also how the committed head tracks were made.

use crate::error::Error;
use crate::geom::math::{dir, wrap_angle};
use crate::sim::User;
use crate::sim::driven::{HeadPose, ResetPhase};
use crate::sim::path::PathGen;
use crate::sim::session::Session;
use crate::sim::user::REACHED;
use crate::sim::world::WorldWalk;
use crate::units::STEP_SECONDS;
use glam::Vec2;
use rand_pcg::Pcg64Mcg;

/// The simulation's walker, driving a session.
pub struct Walker {
    user: User,
    path: PathGen,
    world: Option<WorldWalk>,
    rng: Pcg64Mcg,
    step: u64,
    physical_m: f64,
    virtual_m: f64,
}

/// What one step of the walker met.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkerStep {
    /// The reset made before the move: the heading turned to (radians), and the turn in
    /// degrees [0, 360) as the simulation's `ResetEvent` gives it.
    pub reset_heading: Option<f32>,
    pub reset_angle_deg: Option<f32>,
    /// The gains moved by.
    pub translation: f32,
    pub curvature: f32,
    /// Metres moved, physically and virtually.
    pub physical_m: f32,
    pub virtual_m: f32,
}

impl Walker {
    /// A walker at the scenario's start, with its path and random stream.
    pub(crate) fn new(
        start: (Vec2, f32),
        virt_start: Vec2,
        path: PathGen,
        world: Option<WorldWalk>,
        rng: Pcg64Mcg,
    ) -> Self {
        let mut user = User::at(start.0, start.1);
        user.virt_pos = virt_start;
        user.virt_heading = std::f32::consts::FRAC_PI_2;
        Walker {
            user,
            path,
            world,
            rng,
            step: 0,
            physical_m: 0.0,
            virtual_m: 0.0,
        }
    }
    /// The walker's own state (its physical pose is what the session was last given).
    pub fn user(&self) -> &User {
        &self.user
    }
    pub fn steps(&self) -> u64 {
        self.step
    }
    /// The pose the next step starts at.
    pub fn pose(&self) -> HeadPose {
        HeadPose::new(
            self.step as f64 * STEP_SECONDS,
            self.user.phys_pos.x,
            self.user.phys_pos.y,
            self.user.phys_heading,
        )
    }
    /// Metres walked, physically and virtually (the simulation's sums).
    pub fn walked(&self) -> (f64, f64) {
        (self.physical_m, self.virtual_m)
    }

    /// One step: the next target if the last was reached (the turn to it made at once, as the
    /// simulation's instant turn), the pose given to the session, a reset's turn if it asks
    /// one, then the move by the session's gains.
    pub fn step(&mut self, s: &mut Session) -> Result<WalkerStep, Error> {
        let u = &mut self.user;
        if u.remaining <= REACHED {
            let leg = match &mut self.world {
                Some(w) => w.next_leg(u.virt_pos, u.virt_heading, &mut self.rng),
                None => self.path.next_leg(&mut self.rng),
            };
            let turn_to = wrap_angle(u.virt_heading + leg.turn);
            if leg.turn != 0.0 {
                // The turn the session's held rotation gain will see through.
                let g = s.driven.held().rotation;
                u.virt_heading = turn_to;
                u.set_phys_heading(u.phys_heading + leg.turn / g);
            }
            u.target = u.virt_pos + leg.distance * dir(turn_to);
            u.remaining = leg.distance;
            s.set_target(Some(u.target))?;
        }
        let mut f = s.update(self.pose())?;
        let (mut reset_heading, mut reset_angle_deg) = (None, None);
        if f.reset == ResetPhase::Due {
            let target = f.reset_target.unwrap_or(self.user.phys_heading);
            let turn = wrap_angle(target - self.user.phys_heading);
            reset_angle_deg = Some(crate::geom::math::wrap_deg_360(turn.to_degrees()));
            self.user.set_phys_heading(target);
            reset_heading = Some(target);
            f = s.update(self.pose())?;
            if f.reset != ResetPhase::Done {
                return Err(Error::invalid(
                    "walker",
                    format!("the reset did not end after the turn to {target} rad"),
                ));
            }
        }
        let (gt, gc) = (f.gains.translation, f.gains.curvature);
        let (pd, vd) = self.user.walk(gt, gc);
        self.step += 1;
        self.physical_m += pd as f64;
        self.virtual_m += vd as f64;
        Ok(WalkerStep {
            reset_heading,
            reset_angle_deg,
            translation: gt,
            curvature: gc,
            physical_m: pd,
            virtual_m: vd,
        })
    }
}

/// A simulated person, the second pose source: head poses at a headset's rate (90 Hz), walking
/// at 1 m/s toward the session's virtual target as the world transform shows it in the room,
/// turning on the spot at 90 degrees per second (OpenRDW's simulated walker's speeds) when it
/// lies more than 20 degrees off, and turning the way the prompt asks at a reset. What a
/// person in a headset gives the driven core, with turns that take time: the committed head
/// track (`tests/data/head-track.csv`) and the cross-language tests are made by it.
pub struct Person {
    pose: HeadPose,
    /// Seconds per frame.
    dt: f64,
    walk_speed: f32,
    turn_speed: f32,
    frame: u64,
}

/// The simulated person's walking speed, m/s.
pub const PERSON_WALK_M_S: f32 = 1.0;
/// The simulated person's turning speed, degrees per second.
pub const PERSON_TURN_DEG_S: f32 = 90.0;
/// Off-target angle (degrees) beyond which the person stops to turn on the spot.
pub const PERSON_TURN_BEYOND_DEG: f32 = 20.0;

impl Person {
    /// A person at `pos` facing `yaw`, sending `hz` poses a second.
    pub fn new(pos: Vec2, yaw: f32, hz: f64) -> Self {
        Person {
            pose: HeadPose::new(0.0, pos.x, pos.y, wrap_angle(yaw)),
            dt: 1.0 / hz.max(1.0),
            walk_speed: PERSON_WALK_M_S,
            turn_speed: PERSON_TURN_DEG_S.to_radians(),
            frame: 0,
        }
    }
    pub fn pose(&self) -> HeadPose {
        self.pose
    }

    /// One frame: the pose given to the session, then the person's next move from what the
    /// session says (its reset prompt, or its target seen in the room).
    pub fn step(&mut self, s: &mut Session) -> Result<crate::sim::Frame, Error> {
        let f = s.update(self.pose)?;
        let turn_step = self.turn_speed * self.dt as f32;
        let p = self.pose.pos();
        let mut yaw = self.pose.yaw;
        let mut pos = p;
        match f.reset {
            ResetPhase::Due | ResetPhase::Turning => {
                let left = f.reset_turn.unwrap_or(0.0);
                yaw += left.signum() * turn_step.min(left.abs());
            }
            ResetPhase::None | ResetPhase::Done => {
                let target = f.transform.inverse().apply(s.driven.user().target);
                let to = target - p;
                if to.length() > 1e-3 {
                    let off = wrap_angle(crate::geom::math::angle_of(to) - yaw);
                    yaw += off.clamp(-turn_step, turn_step);
                    if off.abs() <= PERSON_TURN_BEYOND_DEG.to_radians() {
                        pos += (self.walk_speed * self.dt as f32) * dir(yaw);
                    }
                }
            }
        }
        self.frame += 1;
        // Times as frame counts over the rate, not sums: no drift, and exact in the track.
        self.pose = HeadPose::new(self.frame as f64 * self.dt, pos.x, pos.y, wrap_angle(yaw));
        Ok(f)
    }
}

/// The header of a head track file.
pub const HEAD_TRACK_HEADER: &str = "t,x,z,yaw";

/// A head track as a file: `t,x,z,yaw` per line after the header, each the shortest decimal
/// that reads back to the same bits.
pub fn head_track_csv(poses: &[HeadPose]) -> String {
    let mut out = String::with_capacity(poses.len() * 40);
    out.push_str(HEAD_TRACK_HEADER);
    out.push('\n');
    for p in poses {
        out.push_str(&format!("{},{},{},{}\n", p.t, p.x, p.z, p.yaw));
    }
    out
}

/// Reads a head track file (`head_track_csv`'s format; blank lines ignored); a problem
/// names its line. At most `MAX_LOG_ROWS` poses.
pub fn parse_head_track(name: &str, text: &str) -> Result<Vec<HeadPose>, Error> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim() == HEAD_TRACK_HEADER => {}
        _ => {
            return Err(Error::invalid(
                format!("{name} line 1"),
                format!("expected the header '{HEAD_TRACK_HEADER}'"),
            ));
        }
    }
    let mut out = Vec::new();
    for (i, line) in lines {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let at = || format!("{name} line {}", i + 1);
        if out.len() >= crate::sim::session::MAX_LOG_ROWS {
            return Err(Error::invalid(at(), "too many poses"));
        }
        let c: Vec<&str> = line.split(',').map(str::trim).collect();
        let bad = || {
            Error::invalid(
                at(),
                format!("expected 't,x,z,yaw' (four numbers), found '{line}'"),
            )
        };
        if c.len() != 4 {
            return Err(bad());
        }
        let t: f64 = c[0].parse().map_err(|_| bad())?;
        let v: Vec<f32> = c[1..]
            .iter()
            .map(|s| s.parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        out.push(HeadPose::new(t, v[0], v[1], v[2]));
    }
    Ok(out)
}
