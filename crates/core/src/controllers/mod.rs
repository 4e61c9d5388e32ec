//! The field's methods, one file each, each with its own `register` (names, descriptions,
//! citations); `register` below calls them in the order the menus list them. Adding a method
//! is one file here, its `mod` line and its `register` line.

pub mod apf;
pub mod arc;
pub mod constant;
pub mod crowd_apf;
#[cfg(test)]
mod paper_tests;
#[cfg(test)]
mod reset_tests;
pub mod resets;
pub mod separate;
pub mod steering;
pub mod translation;
pub mod turns;
pub mod vispoly;

use crate::registry::{Info, Registry};
use crate::scenario::ControllerSpec;

/// Every built-in method and the presets `heuristic` and `none`.
pub fn register(r: &mut Registry) {
    translation::register(r);
    turns::register(r);
    steering::register(r);
    r.register_preset(
        Info::new(
            "heuristic",
            "the paper's best heuristic (ACTG, T2F, S2C)",
            "Chang et al. 2021",
        ),
        ControllerSpec::parts("actg", "t2f", "s2c"),
    );
    r.register_preset(
        Info::new("none", "no gains, 2:1 resets", "Williams et al. 2007"),
        ControllerSpec::parts("none", "2to1", "none"),
    );
    apf::register(r);
    resets::register(r);
    arc::register(r);
    vispoly::register(r);
    constant::register(r);
    crowd_apf::register(r);
    separate::register(r);
}

impl Registry {
    /// The heuristics of the paper and of the field, and the presets `heuristic` and `none`
    /// (`register` on an empty registry).
    pub fn builtin() -> Self {
        let mut r = Registry::empty();
        register(&mut r);
        r
    }
}
