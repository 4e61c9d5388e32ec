//! The geometry layer: the tracked or virtual `Space` (a simple polygon room and its
//! obstacles) with its ray casts, the 60-ray fan and clearances; nearest points; visibility
//! polygons; angle helpers, a fast power and the fan's sines and cosines. It knows no user,
//! step or controller.

pub mod fastpow;
pub(crate) mod index;
pub mod math;
pub mod nearest;
pub(crate) mod sincos;
pub mod space;
pub mod visibility;

pub use space::{Obstacle, RoomShape, Space};
