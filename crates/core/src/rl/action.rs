//! Actions in [-1, 1] to gains and turns (SPEC section 6): the one mapping the env, the
//! trainer and the policies use.

use crate::error::Error;
use crate::scenario::{ControllerSpec, Slot};
use crate::sim::Context;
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

/// How a reset action in [-1, 1] becomes a heading: the layout a model names in its metadata
/// (`rdw.reset_action`; absent: `Turn`, the paper's). The one rule the env, the trainer and
/// the `rl:` parts use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ResetAction {
    /// The paper's (SPEC section 6): a turn of `180 a` degrees from the current heading.
    #[default]
    #[serde(rename = "turn")]
    Turn,
    /// An offset of `90 a` degrees from T2F's heading (the longest free line; issue 28 item
    /// 2): a = 0 is T2F, so an untrained head starts from the paper's best heuristic reset
    /// and learns where to leave it, within a quarter turn either side.
    #[serde(rename = "t2f-offset")]
    T2fOffset,
}

impl ResetAction {
    pub const ALL: [ResetAction; 2] = [ResetAction::Turn, ResetAction::T2fOffset];
    /// Its name in configurations and model metadata.
    pub fn name(self) -> &'static str {
        match self {
            ResetAction::Turn => "turn",
            ResetAction::T2fOffset => "t2f-offset",
        }
    }
    /// The layout of that name (errors name `field`).
    pub fn from_name(field: &str, s: &str) -> Result<Self, Error> {
        Self::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| {
                Error::invalid(
                    field,
                    format!(
                        "unknown reset action '{s}' (allowed: {})",
                        Self::ALL.map(ResetAction::name).join(", ")
                    ),
                )
            })
    }
    /// The heading (radians) action `a` (clipped to [-1, 1]) resets to, from `ctx`'s user.
    pub fn heading(self, a: f32, ctx: &Context) -> f32 {
        let a = a.clamp(-1.0, 1.0);
        match self {
            ResetAction::Turn => ctx.user().phys_heading + reset_turn_from_action(a),
            ResetAction::T2fOffset => {
                let (t2f, _) = ctx
                    .space()
                    .furthest_free(ctx.user().phys_pos, ctx.reset_buffer());
                t2f + std::f32::consts::FRAC_PI_2 * a
            }
        }
    }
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
    /// The heading a reset turns to from `heading` (radians), the paper's turn.
    pub fn reset_heading(self, heading: f32) -> f32 {
        heading + reset_turn_from_action(self.reset)
    }
    /// The heading its reset action gives under `layout`.
    pub fn reset_heading_as(self, layout: ResetAction, ctx: &Context) -> f32 {
        layout.heading(self.reset, ctx)
    }
}

/// Which part the RL policy controls: one of the three slots (in `Slot`'s order), or all
/// three. Its serde names are the slots' names and `joint`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Component {
    Translation,
    Reset,
    Curvature,
    /// All three at once (the paper's future work): actions in `JointAction`'s order, the
    /// layout of a joint ONNX model (`rdw_policy::Joint`). A step's curvature and
    /// translation actions are its gains; at a reset, a decision of its own whose reset
    /// action is the heading (a semi-MDP: that decision covers no walking step).
    Joint,
}

impl Component {
    /// Every component: the three slots, then `joint`.
    pub const ALL: [Component; 4] = [
        Component::Translation,
        Component::Reset,
        Component::Curvature,
        Component::Joint,
    ];
    /// The component of that name.
    pub fn from_name(s: &str) -> Result<Self, Error> {
        Self::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                Error::invalid(
                    "component",
                    format!(
                        "unknown component '{s}' (allowed: {})",
                        Self::ALL.map(Component::name).join(", ")
                    ),
                )
            })
    }
    /// Its name: the slot's, or `joint`.
    pub fn name(self) -> &'static str {
        self.slot().map_or("joint", Slot::name)
    }
    /// The actions a policy for this part gives: 1, or 3 for `Joint`.
    pub fn actions(self) -> usize {
        if self == Component::Joint {
            JointAction::LEN
        } else {
            1
        }
    }
    /// The slot this part fills (`None`: the joint model fills all three).
    pub fn slot(self) -> Option<Slot> {
        match self {
            Component::Curvature => Some(Slot::Curvature),
            Component::Translation => Some(Slot::Translation),
            Component::Reset => Some(Slot::Reset),
            Component::Joint => None,
        }
    }
    /// The heuristic (ACTG, T2F, S2C) with this part replaced by `name` (paper Table
    /// "Algorithm used"): the one rule the trainer, the CLI's experiments and the page use.
    /// A joint model is all three parts (the same `rl:FILE` in each slot).
    pub fn with_heuristic(self, name: &str) -> ControllerSpec {
        match self.slot() {
            Some(slot) => ControllerSpec::default().with(slot, name),
            None => ControllerSpec::parts(name, name, name),
        }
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
