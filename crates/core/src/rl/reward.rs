//! The paper's per-step reward (SPEC section 6): the reset penalty, the near-obstacle term and
//! the gain-change penalty, for the part the policy controls.

use crate::rl::action::Component;
use crate::units::{MAX_CURVATURE, RAYS};

/// Reward of one reset.
pub const RESET_REWARD: f32 = -45.0;

/// The inputs of one step's reward.
#[derive(Clone, Copy, Debug)]
pub struct RewardInput<'a> {
    pub curvature: f32,
    pub last_curvature: f32,
    pub translation: f32,
    pub last_translation: f32,
    /// Whether a reset happened (or became due) in this step.
    pub reset: bool,
    /// The rays after the step.
    pub rays: &'a [f32; RAYS],
    /// The weight of the gain-change term |delta g| (the paper's 0.1, [`DELTA_PENALTY`]).
    pub delta_weight: f32,
}

/// The paper's weight of the gain-change penalty (SPEC section 6: -0.1 |delta g|, gains
/// normalised to [-1, 1]). A trainer may raise it for smoother gains (issue "RL past the
/// paper": the field's penalty on |delta g|).
pub const DELTA_PENALTY: f32 = 0.1;

/// The near-obstacle term: 0.2 (d_min / d_max - 1) over the 60 rays, in [-0.2, 0].
pub fn near_obstacle_reward(rays: &[f32; RAYS]) -> f32 {
    let (mn, mx) = rays
        .iter()
        .fold((f32::MAX, 0.0f32), |(a, b), &r| (a.min(r), b.max(r)));
    if mx <= 0.0 {
        -0.2
    } else {
        0.2 * (mn / mx - 1.0)
    }
}

/// The per-step reward of SPEC section 6 for the part `component` controls.
pub fn reward(component: Component, r: &RewardInput) -> f32 {
    let mut total = near_obstacle_reward(r.rays);
    if r.reset {
        total += RESET_REWARD;
    }
    match component {
        Component::Curvature => {
            let g = r.curvature / MAX_CURVATURE;
            let dg = (r.curvature - r.last_curvature) / MAX_CURVATURE;
            total += -0.01 * g * g - r.delta_weight * dg.abs();
        }
        Component::Translation => {
            let g = (r.translation - 1.0) / 0.26;
            let dg = (r.translation - r.last_translation) / 0.26;
            total += -0.01 * g * g - r.delta_weight * dg.abs();
        }
        Component::Reset => {}
        // Both gains' terms: the joint policy sets both.
        Component::Joint => {
            for c in [Component::Curvature, Component::Translation] {
                total +=
                    reward(c, &RewardInput { reset: false, ..*r }) - near_obstacle_reward(r.rays);
            }
        }
    }
    total
}
