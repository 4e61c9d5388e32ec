//! The paper's RL interface (SPEC section 6): the action mappings, the 64-value observation,
//! the per-step reward and a gym-like environment for one RL-controlled part or all three.
//! These are the only definitions: the trainer, the RL parts and the page use them.

pub mod action;
pub mod env;

pub use action::{
    JointAction, curvature_from_action, reset_turn_from_action, translation_from_action,
};
pub use env::*;
