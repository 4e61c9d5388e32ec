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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    #[test]
    fn action_mappings() {
        assert!((curvature_from_action(1.0) - MAX_CURVATURE).abs() < 1e-7);
        assert!((translation_from_action(-1.0) - 0.86).abs() < 1e-6);
        assert!((translation_from_action(5.0) - 1.26).abs() < 1e-6);
        assert!((reset_turn_from_action(0.5) - FRAC_PI_2).abs() < 1e-6);
    }
}
