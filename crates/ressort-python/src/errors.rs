//! The one place Rust errors become Python exceptions.
//!
//! The exception classes are defined in `ressort/errors.py` (so `ParameterError` can also be a
//! `ValueError`); this module looks them up by name when it raises one.
//!
//! ```text
//! RessortError
//! ├── ParameterError (also a ValueError)   bad arrays, options, names
//! └── StepError                            blow-ups, non-finite values, adaptive failures
//!     └── ConvergenceError                 implicit Euler's linear solve did not converge
//! ```

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyType;

fn raise(class: &str, message: String) -> PyErr {
    Python::attach(|py| {
        let found =
            py.import("ressort.errors").and_then(|m| m.getattr(class)).and_then(|c| Ok(c.cast_into::<PyType>()?));
        match found {
            Ok(class) => PyErr::from_type(class, message),
            Err(_) => PyRuntimeError::new_err(message),
        }
    })
}

/// An argument, array or option is invalid.
pub fn parameter_error(message: impl Into<String>) -> PyErr {
    raise("ParameterError", message.into())
}

/// A step failed; a linear-solve failure is a `ConvergenceError`.
pub fn step_error(error: ressort_core::StepError) -> PyErr {
    let class = match error {
        ressort_core::StepError::LinearSolve { .. } => "ConvergenceError",
        _ => "StepError",
    };
    raise(class, error.to_string())
}
