//! The simulated user and a remembered pose.

use crate::geom::math::dir;
use glam::Vec2;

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
        self.phys_heading = crate::geom::math::wrap_angle(a);
        self.phys_dir = dir(self.phys_heading);
    }

    /// The move of one step (SPEC section 2, step 3) with gains `gt` (clamped, nonzero) and
    /// `gc`: 0.1 m virtual toward the target (less if it is nearer), `virtual / gt` physical
    /// along the heading, then the heading bent by `gc` per physical metre (positive
    /// clockwise). Returns (physical, virtual) metres. The simulation's step and the driven
    /// core's simulated walker both move by it.
    #[inline]
    pub fn walk(&mut self, gt: f32, gc: f32) -> (f32, f32) {
        let vd = (gt * crate::units::STEP).min(self.remaining);
        let pd = vd / gt;
        self.phys_pos += pd * self.phys_dir;
        let frac = vd / self.remaining;
        self.remaining -= vd;
        if self.remaining <= REACHED {
            self.virt_pos = self.target;
            self.remaining = 0.0;
        } else {
            self.virt_pos += (self.target - self.virt_pos) * frac;
        }
        // Positive curvature turns clockwise, i.e. decreases the heading.
        self.set_phys_heading(self.phys_heading - gc * pd);
        (pd, vd)
    }
}

/// Distance (m) at which the user counts as having reached the virtual target.
pub(crate) const REACHED: f32 = 1e-5;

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
