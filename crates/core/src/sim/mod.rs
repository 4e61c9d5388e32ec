//! The simulation layer (SPEC section 2): the user, the decision `Context`, the `Redirector`
//! and part traits, the step, observers and metrics, journeys, paths, the virtual world and
//! the placement of random obstacles. It reads the scenario and the geometry below it.

pub mod context;
pub mod crowd;
pub mod driven;
pub mod journey;
pub mod layout;
pub mod metrics;
pub mod observe;
pub mod others;
pub mod path;
pub mod redirector;
pub mod session;
pub mod step;
pub mod thresholds;
pub mod user;
pub mod walker;
pub mod world;

pub use context::{Context, Peer, rays};
pub use driven::{Driven, Frame, HeadPose, ResetPhase, WorldTransform};
pub use journey::Journey;
pub use metrics::{Metrics, Summary};
pub use observe::{Observer, ResetEvent, StepEvent, TraceRecorder, TraceRow};
pub use path::{Leg, PathModel};
pub use redirector::{
    Controller, CurvatureGain, Gains, Parts, Redirector, ResetPolicy, ResetStyle, TranslationGain,
};
pub use session::{Session, SessionLog};
pub use step::{Decided, Decision, Sim, StepInfo};
pub use user::{Pose, User};
pub use walker::Walker;
pub use world::World;
