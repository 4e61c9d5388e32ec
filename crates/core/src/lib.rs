//! `rdw-core`: the redirected-walking simulation of Chang et al., "Redirection Controller Using
//! Reinforcement Learning" (IEEE Access 2021), with every heuristic controller of the paper
//! and of the field, the paper's RL observation and reward, and a gym-like environment.
//!
//! No web dependency: the same code runs natively and on wasm32, giving the same numbers
//! bit for bit for a seed (`libm` for transcendental functions).
//!
//! The layers, each importing only from those before it (`cargo xtask test` checks it):
//! `units` and `error` < `geom` < `scenario` < `sim` < `registry` < `controllers` < `rl`.
//! A [`Registry`] turns a [`Scenario`] into a [`Journey`] (a [`Sim`], a [`Controller`] and a
//! stop rule); `Sim::step` takes the [`Redirector`] that decides and an [`Observer`] that
//! watches.

pub mod error;
pub mod hash;
pub mod units;

pub mod geom;

pub mod scenario;

pub mod sim;

pub mod registry;

pub mod controllers;

pub mod rl;

#[cfg(test)]
mod testing;

pub use error::Error;
pub use geom::{Obstacle, RoomShape, Space};
pub use glam::Vec2;
pub use registry::{Info, Part, Registry, Resolver};
pub use rl::{Component, Env, OBS_SIZE};
pub use scenario::{ControllerSpec, Scenario, Slot, Stop};
pub use sim::{
    Context, Controller, CurvatureGain, Decision, Gains, Journey, Leg, Metrics, Observer, Parts,
    PathModel, Pose, Redirector, ResetEvent, ResetPolicy, Sim, StepEvent, StepInfo, Summary,
    TraceRecorder, TraceRow, TranslationGain, User, World,
};
pub use units::{RAYS, STEP};
