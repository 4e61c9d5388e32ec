//! The paper's 64-value observation (SPEC section 6): position in the room's box, the angle
//! to the centre, the 60 ray distances, the previous action.

use crate::geom::Space;
use crate::geom::math::signed_angle;
use crate::sim::{User, rays};
use crate::units::RAYS;
use std::f32::consts::PI;

/// Observation length.
pub const OBS_SIZE: usize = 64;
/// The observation of SPEC section 6 from precomputed rays.
pub fn observe_with(
    space: &Space,
    user: &User,
    rays: &[f32; RAYS],
    prev_action: f32,
) -> [f32; OBS_SIZE] {
    let (lo, hi) = space.bounds();
    let mid = (lo + hi) / 2.0;
    let half = (hi - lo) / 2.0;
    let mut o = [0.0f32; OBS_SIZE];
    o[0] = (user.phys_pos.x - mid.x) / half.x;
    o[1] = (user.phys_pos.y - mid.y) / half.y;
    let to_c = space.centre() - user.phys_pos;
    o[2] = if to_c.length_squared() < 1e-12 {
        0.0
    } else {
        signed_angle(to_c, user.phys_dir()) / PI
    };
    let diag = space.diagonal();
    for k in 0..RAYS {
        o[3 + k] = rays[k] / diag;
    }
    o[63] = prev_action;
    o
}

/// The 64-value observation: position, angle to the centre, 60 rays, previous action.
pub fn observe(space: &Space, user: &User, prev_action: f32) -> [f32; OBS_SIZE] {
    observe_with(space, user, &rays(space, user), prev_action)
}
