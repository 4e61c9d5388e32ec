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

/// A joint model's three actions in their output order (curvature, translation, reset): the
/// layout `Component::Joint` trains and `rdw_policy::Joint` reads, kept in this one place.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointAction {
    pub curvature: f32,
    pub translation: f32,
    pub reset: f32,
}

impl JointAction {
    /// Actions in a joint model's output.
    pub const LEN: usize = 3;

    /// The actions from a model's output row `[curvature, translation, reset]` (missing ones
    /// are 0).
    pub fn from_slice(a: &[f32]) -> Self {
        let at = |i: usize| a.get(i).copied().unwrap_or(0.0);
        JointAction {
            curvature: at(0),
            translation: at(1),
            reset: at(2),
        }
    }
    /// The translation gain `g_T` of this step.
    pub fn translation_gain(self) -> f32 {
        translation_from_action(self.translation)
    }
    /// The curvature gain `g_C` of this step.
    pub fn curvature_gain(self) -> f32 {
        curvature_from_action(self.curvature)
    }
    /// The heading a reset turns to from `heading` (radians).
    pub fn reset_heading(self, heading: f32) -> f32 {
        heading + reset_turn_from_action(self.reset)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    #[test]
    fn joint_action_layout() {
        let a = JointAction::from_slice(&[1.0, -1.0, 0.5]);
        assert_eq!(a.curvature_gain(), curvature_from_action(1.0));
        assert_eq!(a.translation_gain(), translation_from_action(-1.0));
        assert_eq!(a.reset_heading(0.25), 0.25 + reset_turn_from_action(0.5));
        assert_eq!(JointAction::from_slice(&[]), JointAction::default());
    }

    #[test]
    fn action_mappings() {
        assert!((curvature_from_action(1.0) - MAX_CURVATURE).abs() < 1e-7);
        assert!((translation_from_action(-1.0) - 0.86).abs() < 1e-6);
        assert!((translation_from_action(5.0) - 1.26).abs() < 1e-6);
        assert!((reset_turn_from_action(0.5) - FRAC_PI_2).abs() < 1e-6);
    }
}
