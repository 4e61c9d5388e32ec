//! `rdw-core`: the redirected-walking simulation of Chang et al., "Redirection Controller
//! Using Reinforcement Learning" (IEEE Access 2021), with every heuristic controller of the
//! paper and of the field, the paper's RL observation and reward, and a gym-like environment.
//!
//! No web dependency: the same code runs natively and on wasm32, giving the same numbers
//! bit for bit for a seed (`libm` for transcendental functions).

pub mod controller;
pub mod error;
pub mod math;
pub mod metrics;
pub mod parts;
pub mod path;
pub mod rl;
pub mod scenario;
pub mod sim;
pub mod space;

pub use controller::{Context, CurvatureGain, ResetPolicy, TranslationGain, User};
pub use error::Error;
pub use glam::Vec2;
pub use metrics::{Metrics, Summary};
pub use parts::Controller;
pub use path::{Leg, PathModel};
pub use rl::{Component, Env, OBS_SIZE, RAYS};
pub use scenario::Scenario;
pub use sim::{STEP, Sim, StepInfo, TraceRow};
pub use space::{Obstacle, RoomShape, Space};

/// Builds a simulation from a scenario whose path is a generated one (not a replay) and
/// whose controller parts are heuristics named in it.
pub fn sim_from_scenario(s: &Scenario) -> Result<Sim, Error> {
    let path = PathModel::from_name(&s.path)?;
    let c = Controller::from_names(
        &s.controller.translation,
        &s.controller.reset,
        &s.controller.curvature,
    )?;
    Sim::new(s, path, c)
}
