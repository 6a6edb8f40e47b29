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

fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyType>> {
    Ok(py.import("ressort.errors")?.getattr(name)?.cast_into::<PyType>()?)
}

fn raise(name: &str, message: String) -> PyErr {
    Python::attach(|py| match class(py, name) {
        Ok(class) => PyErr::from_type(class, message),
        Err(_) => PyRuntimeError::new_err(message),
    })
}

/// Issues a `ressort.StabilityWarning` (Python's warning machinery: shown once per place, filterable).
pub fn warn_stability(py: Python<'_>, message: &str) -> PyResult<()> {
    let text = std::ffi::CString::new(message.replace('\0', " ")).expect("no NUL left");
    PyErr::warn(py, class(py, "StabilityWarning")?.as_any(), &text, 1)
}

/// A `SceneError` whose message has one line per problem, with `.issues`: a list of dicts
/// `{file, line, column, path, message}`.
pub fn scene_error(error: &ressort_scene::SceneError) -> PyErr {
    Python::attach(|py| {
        let build = || -> PyResult<PyErr> {
            let instance = class(py, "SceneError")?.call1((error.to_string(),))?;
            let issues = pyo3::types::PyList::empty(py);
            for issue in &error.issues {
                let d = pyo3::types::PyDict::new(py);
                d.set_item("file", &error.file)?;
                d.set_item("line", issue.line)?;
                d.set_item("column", issue.column)?;
                d.set_item("path", &issue.path)?;
                d.set_item("message", &issue.message)?;
                issues.append(d)?;
            }
            instance.setattr("issues", issues)?;
            Ok(PyErr::from_value(instance))
        };
        build().unwrap_or_else(|e| e)
    })
}

/// A failed frame: `StepError` with `.frame`, `.substep`, `.object`, `.element`.
pub fn world_step_error(error: &ressort_core::WorldStepError) -> PyErr {
    Python::attach(|py| {
        let solve_failed = matches!(
            *error.error,
            ressort_core::StepError::LinearSolve { .. } | ressort_core::StepError::DirectSolve { .. }
        );
        let name = if solve_failed { "ConvergenceError" } else { "StepError" };
        let build = || -> PyResult<PyErr> {
            let instance = class(py, name)?.call1((error.to_string(),))?;
            instance.setattr("frame", error.frame)?;
            instance.setattr("substep", error.substep)?;
            instance.setattr("object", error.object.clone())?;
            instance.setattr("element", error.element)?;
            Ok(PyErr::from_value(instance))
        };
        build().unwrap_or_else(|e| e)
    })
}

/// Errors of the bake directory.
pub fn bake_error(error: &ressort_scene::bake::BakeError) -> PyErr {
    use ressort_scene::bake::BakeError;
    match error {
        BakeError::Scene(e) => scene_error(e),
        BakeError::Step(e) => world_step_error(e),
        other => raise("BakeError", other.to_string()),
    }
}

/// An argument, array or option is invalid.
pub fn parameter_error(message: impl Into<String>) -> PyErr {
    raise("ParameterError", message.into())
}

/// A step failed; a linear-solve failure is a `ConvergenceError`.
pub fn step_error(error: ressort_core::StepError) -> PyErr {
    let class = match error {
        ressort_core::StepError::LinearSolve { .. } | ressort_core::StepError::DirectSolve { .. } => "ConvergenceError",
        _ => "StepError",
    };
    raise(class, error.to_string())
}
