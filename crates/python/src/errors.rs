//! Arguments in, errors out: the core's errors as Python exceptions (never a panic across
//! the FFI) and the checked conversion of Python integers.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rdw_core::Error;

/// The core's error as a Python exception: ValueError for bad input, RuntimeError else.
pub fn err(e: Error) -> PyErr {
    match e {
        Error::Invalid { .. } | Error::Placement { .. } => PyValueError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// A ValueError naming `field`.
pub fn invalid(field: &str, msg: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{field}: {msg}"))
}

/// A non-negative integer argument, or a ValueError naming the field.
pub fn count(field: &str, v: Option<i128>) -> PyResult<Option<u64>> {
    v.map(|x| {
        u64::try_from(x).map_err(|_| invalid(field, format!("must be in 0..=2^64-1, got {x}")))
    })
    .transpose()
}
