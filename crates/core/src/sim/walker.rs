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
