//! Array conversions between numpy / Python sequences and the engine's types, with messages that name
//! the argument, the element index and what would be valid.

use glam::DVec3;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray2, PyArrayLikeDyn};
use pyo3::prelude::*;

use crate::errors::parameter_error;

fn as_float_array<'py>(obj: &Bound<'py, PyAny>, field: &str) -> PyResult<PyArrayLikeDyn<'py, f64, AllowTypeChange>> {
    obj.extract::<PyArrayLikeDyn<'py, f64, AllowTypeChange>>()
        .map_err(|_| parameter_error(format!("{field}: expected numbers (a numpy array or nested sequences)")))
}

/// An `(n, 3)` array of finite coordinates.
pub fn points(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<DVec3>> {
    let array = as_float_array(obj, field)?;
    let view = array.as_array();
    let shape = view.shape().to_vec();
    if shape.len() == 1 && shape[0] == 0 {
        return Ok(Vec::new());
    }
    if shape.len() != 2 || shape[1] != 3 {
        return Err(parameter_error(format!("{field}: expected an (n, 3) array, got shape {shape:?}")));
    }
    let mut out = Vec::with_capacity(shape[0]);
    for (i, row) in view.outer_iter().enumerate() {
        let p = DVec3::new(row[0], row[1], row[2]);
        if !p.is_finite() {
            return Err(parameter_error(format!("{field}[{i}] = {:?} is not finite", p.to_array())));
        }
        out.push(p);
    }
    Ok(out)
}

/// A 3-vector of finite numbers.
pub fn vec3(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<DVec3> {
    let array = as_float_array(obj, field)?;
    let view = array.as_array();
    if view.shape() != [3] {
        return Err(parameter_error(format!("{field}: expected 3 numbers (x, y, z), got shape {:?}", view.shape())));
    }
    let v = DVec3::new(view[[0]], view[[1]], view[[2]]);
    if !v.is_finite() {
        return Err(parameter_error(format!("{field} = {:?} is not finite", v.to_array())));
    }
    Ok(v)
}

/// A scalar broadcast to `count` items, or a 1-D array of exactly `count` values.
pub fn per_item(obj: &Bound<'_, PyAny>, count: usize, field: &str, item: &str) -> PyResult<Vec<f64>> {
    if let Ok(value) = obj.extract::<f64>() {
        return Ok(vec![value; count]);
    }
    let array = as_float_array(obj, field)?;
    let view = array.as_array();
    if view.ndim() != 1 || view.len() != count {
        return Err(parameter_error(format!(
            "{field}: expected a number or one value per {item} ({count}), got shape {:?}",
            view.shape()
        )));
    }
    Ok(view.iter().copied().collect())
}

/// A 1-D array of non-negative integers (integral floats are accepted).
pub fn indices(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<usize>> {
    let array = as_float_array(obj, field)?;
    let view = array.as_array();
    if view.ndim() > 1 {
        return Err(parameter_error(format!("{field}: expected a 1-D list of indices, got shape {:?}", view.shape())));
    }
    view.iter().enumerate().map(|(k, &v)| to_index(v, &format!("{field}[{k}]"))).collect()
}

/// An `(m, 2)` array of index pairs.
pub fn index_pairs(obj: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<[usize; 2]>> {
    let array = as_float_array(obj, field)?;
    let view = array.as_array();
    let shape = view.shape().to_vec();
    if shape.len() == 1 && shape[0] == 0 {
        return Ok(Vec::new());
    }
    if shape.len() != 2 || shape[1] != 2 {
        return Err(parameter_error(format!(
            "{field}: expected an (m, 2) array of point index pairs, got shape {shape:?}"
        )));
    }
    view.outer_iter()
        .enumerate()
        .map(|(k, row)| {
            Ok([to_index(row[0], &format!("{field}[{k}][0]"))?, to_index(row[1], &format!("{field}[{k}][1]"))?])
        })
        .collect()
}

fn to_index(v: f64, field: &str) -> PyResult<usize> {
    if v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v < 9.0e15 {
        Ok(v as usize)
    } else {
        Err(parameter_error(format!("{field} = {v}: expected a non-negative integer index")))
    }
}

/// `(n, 3)` float64 numpy array of points.
pub fn points_to_numpy<'py>(py: Python<'py>, points: &[DVec3]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = points.iter().flat_map(|p| p.to_array()).collect();
    Array2::from_shape_vec((points.len(), 3), flat).expect("3 values per point").into_pyarray(py)
}

/// Step statistics as a dict: steps_accepted, steps_rejected, function_evaluations, cg_iterations,
/// cg_relative_residual, last_dt.
pub fn stats_dict<'py>(py: Python<'py>, s: &ressort_core::StepReport) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let d = pyo3::types::PyDict::new(py);
    d.set_item("steps_accepted", s.steps_accepted)?;
    d.set_item("steps_rejected", s.steps_rejected)?;
    d.set_item("function_evaluations", s.function_evaluations)?;
    d.set_item("cg_iterations", s.cg_iterations)?;
    d.set_item("cg_relative_residual", s.cg_relative_residual)?;
    d.set_item("last_dt", s.last_dt)?;
    Ok(d)
}

/// The stability advisor's figures as a dict: omega_max, omega_bound, omega_estimate, damping_rate_max,
/// max_dt_symplectic_euler, max_dt_rk4, and the advice for `kind` at step `dt`.
pub fn stability_dict<'py>(
    py: Python<'py>,
    a: &ressort_core::StabilityAdvice,
    kind: ressort_core::IntegratorKind,
    dt: f64,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let d = pyo3::types::PyDict::new(py);
    d.set_item("omega_max", a.omega_max)?;
    d.set_item("omega_bound", a.omega_bound)?;
    d.set_item("omega_estimate", a.omega_estimate)?;
    d.set_item("damping_rate_max", a.damping_rate_max)?;
    for k in [ressort_core::IntegratorKind::SymplecticEuler, ressort_core::IntegratorKind::Rk4] {
        d.set_item(format!("max_dt_{}", k.name()), a.max_stable_dt(k))?;
    }
    d.set_item("advice", a.advise(kind, dt))?;
    Ok(d)
}

/// A numpy vector.
pub type Vector<'py> = Bound<'py, numpy::PyArray1<f64>>;

/// `v` as a numpy vector `(3,)`.
pub fn vector(py: Python<'_>, v: DVec3) -> Vector<'_> {
    numpy::PyArray1::from_vec(py, v.to_array().to_vec())
}

/// A unit quaternion as a numpy vector `(4,)` in the scene format's w, x, y, z order.
pub fn quaternion_wxyz(py: Python<'_>, q: glam::DQuat) -> Vector<'_> {
    numpy::PyArray1::from_vec(py, vec![q.w, q.x, q.y, q.z])
}
