//! The core's one error type. Every message is one line that names the field at fault.

use thiserror::Error;

/// What can go wrong building or running a simulation.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A user-supplied value is out of range or malformed.
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    /// Random obstacles could not be placed clear of the user.
    #[error(
        "obstacles: could not place {count} obstacle(s) of {size} m clear of the user at ({x:.2}, {z:.2}) in {attempts} draws"
    )]
    Placement {
        count: usize,
        size: f32,
        x: f32,
        z: f32,
        attempts: usize,
    },
    /// A controller part failed (for example a policy produced NaN).
    #[error("{part} at step {step}: {message}")]
    Part {
        part: String,
        step: u64,
        message: String,
    },
    /// No heading leaves room for a single step (a pocket smaller than a step).
    #[error(
        "step {step}: the user at ({x:.2}, {z:.2}) is trapped: no heading leaves room for one step"
    )]
    Trapped { step: u64, x: f32, z: f32 },
}

impl Error {
    /// An `Invalid` error for `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }
}
