//! `rdw-core`: the redirected-walking simulation of Chang et al., "Redirection Controller
//! Using Reinforcement Learning" (IEEE Access 2021), with every heuristic controller of the
//! paper and of the field, the paper's RL observation and reward, and a gym-like environment.
//!
//! No web dependency: the same code runs natively and on wasm32, giving the same numbers
//! bit for bit for a seed (`libm` for transcendental functions).
//!
//! The shape: a [`Registry`] turns a [`Scenario`] into a [`Journey`] (a [`Sim`], a
//! [`Controller`] and a stop rule); `Sim::step` takes the [`Redirector`] that decides and an
//! [`Observer`] that watches.

pub mod apf;
pub mod arc;
pub mod controller;
pub mod error;
pub mod hash;
pub mod layout;
pub mod math;
pub mod metrics;
pub mod observe;
pub mod path;
pub mod redirector;
pub mod registry;
pub mod resets;
pub mod rl;
pub mod scenario;
pub mod sim;
pub mod space;
#[cfg(test)]
mod testing;
pub mod thresholds;
pub mod vispoly;
pub mod world;

pub use controller::{Context, CurvatureGain, Pose, ResetPolicy, TranslationGain, User};
pub use error::Error;
pub use glam::Vec2;
pub use metrics::{Metrics, Summary};
pub use observe::{Observer, ResetEvent, StepEvent, TraceRecorder, TraceRow};
pub use path::{Leg, PathModel};
pub use redirector::{Controller, Gains, Parts, Redirector};
pub use registry::{Info, Journey, Part, Registry, Resolver, Slot};
pub use rl::{Component, Env, OBS_SIZE, RAYS};
pub use scenario::{ControllerSpec, Scenario, Stop};
pub use sim::{Decision, STEP, Sim, StepInfo};
pub use space::{Obstacle, RoomShape, Space};
pub use world::World;
