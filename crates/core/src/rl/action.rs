//! Actions in [-1, 1] to gains and turns (SPEC section 6): the one mapping the env, the
//! trainer and the policies use.

use crate::units::MAX_CURVATURE;
use std::f32::consts::PI;

/// Maps an action in [-1, 1] (clipped) to a translation gain.
pub fn translation_from_action(a: f32) -> f32 {
    1.06 + 0.2 * a.clamp(-1.0, 1.0)
}

/// Maps an action in [-1, 1] (clipped) to a reset turn, radians counter-clockwise.
pub fn reset_turn_from_action(a: f32) -> f32 {
    PI * a.clamp(-1.0, 1.0)
}

/// Maps an action in [-1, 1] (clipped) to a curvature gain.
pub fn curvature_from_action(a: f32) -> f32 {
    MAX_CURVATURE * a.clamp(-1.0, 1.0)
}
