//! Preconditioned conjugate gradient with constraint filtering.
//!
//! The modified PCG of Baraff & Witkin (1998), §5.3: solve `A x = b` for `x` in the range of the filter
//! `S` (pinned rows stay at their start value). Every search direction is filtered, so the iterates obey
//! the constraints exactly. Reductions are summed over fixed-size chunks in a fixed order: the result is
//! bitwise identical at any thread count.

use glam::DVec3;
use rayon::prelude::*;

use crate::{BlockJacobi, Filter, LinearOperator, PARALLEL_MIN_ROWS};

/// Stopping rule of [`solve_cg`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CgParams {
    /// Stop when `‖S(b − A x)‖ ≤ tolerance · ‖S b‖` (relative residual).
    pub tolerance: f64,
    /// Give up after this many iterations with [`CgError::NoConvergence`].
    pub max_iterations: usize,
}

impl Default for CgParams {
    fn default() -> Self {
        Self { tolerance: 1e-6, max_iterations: 500 }
    }
}

/// What a converged solve did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CgReport {
    /// Iterations run (0 when the initial guess already met the tolerance).
    pub iterations: usize,
    /// Final `‖S(b − A x)‖ / ‖S b‖`.
    pub relative_residual: f64,
}

/// Why a solve failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CgError {
    /// A search direction `c` had `cᵀ A c ≤ 0`: the matrix is not positive definite on the free rows.
    NotPositiveDefinite { iteration: usize, curvature: f64 },
    /// The tolerance was not met within `max_iterations`.
    NoConvergence { iterations: usize, relative_residual: f64 },
    /// The right-hand side, the matrix or an iterate holds NaN or infinity.
    NonFinite { iteration: usize },
}

impl std::fmt::Display for CgError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            CgError::NotPositiveDefinite { iteration, curvature } => write!(
                f,
                "conjugate gradient: matrix is not positive definite (cᵀAc = {curvature:e} at iteration {iteration})"
            ),
            CgError::NoConvergence { iterations, relative_residual } => write!(
                f,
                "conjugate gradient did not converge: relative residual {relative_residual:e} after {iterations} iterations \
                 (raise max_iterations or tolerance, or take a smaller time step)"
            ),
            CgError::NonFinite { iteration } => {
                write!(f, "conjugate gradient: non-finite value at iteration {iteration}")
            }
        }
    }
}

impl std::error::Error for CgError {}

/// Scratch vectors of a solve, owned by the caller so repeated solves do not allocate.
#[derive(Clone, Debug, Default)]
pub struct CgWorkspace {
    r: Vec<DVec3>,
    c: Vec<DVec3>,
    q: Vec<DVec3>,
    s: Vec<DVec3>,
}

impl CgWorkspace {
    fn resize(&mut self, n: usize) {
        for v in [&mut self.r, &mut self.c, &mut self.q, &mut self.s] {
            v.clear();
            v.resize(n, DVec3::ZERO);
        }
    }
}

const REDUCTION_CHUNK: usize = 1024;

/// `Σ aᵢ·bᵢ`, summed per fixed chunk then across chunks in order (deterministic at any thread count).
fn dot(a: &[DVec3], b: &[DVec3]) -> f64 {
    let chunk_dot = |(x, y): (&[DVec3], &[DVec3])| x.iter().zip(y).map(|(p, q)| p.dot(*q)).sum::<f64>();
    if a.len() < PARALLEL_MIN_ROWS {
        a.chunks(REDUCTION_CHUNK).zip(b.chunks(REDUCTION_CHUNK)).map(chunk_dot).sum()
    } else {
        let partial: Vec<f64> =
            a.par_chunks(REDUCTION_CHUNK).zip(b.par_chunks(REDUCTION_CHUNK)).map(chunk_dot).collect();
        partial.iter().sum()
    }
}

/// Solves `A x = b` restricted to the range of `filter`, starting from `x` (a warm start; the filtered
/// part of `x` is kept as the prescribed value, zero for pins).
pub fn solve_cg(
    a: &dyn LinearOperator,
    b: &[DVec3],
    x: &mut [DVec3],
    preconditioner: &BlockJacobi,
    filter: &Filter,
    params: CgParams,
    ws: &mut CgWorkspace,
) -> Result<CgReport, CgError> {
    let n = a.row_count();
    debug_assert!(b.len() == n && x.len() == n && filter.row_count() == n);
    ws.resize(n);
    let CgWorkspace { r, c, q, s } = ws;

    // The constrained rows of x keep their value (zero for pins): only free directions are solved.
    filter.apply(x);
    let mut b_filtered = b.to_vec();
    filter.apply(&mut b_filtered);
    let b_norm = dot(&b_filtered, &b_filtered).sqrt();
    if !b_norm.is_finite() {
        return Err(CgError::NonFinite { iteration: 0 });
    }

    // r = S (b − A x)
    a.apply(x, q);
    for ((ri, bi), qi) in r.iter_mut().zip(b).zip(q.iter()) {
        *ri = *bi - *qi;
    }
    filter.apply(r);
    let target = params.tolerance * b_norm;
    let mut r_norm = dot(r, r).sqrt();
    if !r_norm.is_finite() {
        return Err(CgError::NonFinite { iteration: 0 });
    }
    let relative = |r_norm: f64| if b_norm > 0.0 { r_norm / b_norm } else { 0.0 };
    if r_norm <= target || b_norm == 0.0 && r_norm == 0.0 {
        return Ok(CgReport { iterations: 0, relative_residual: relative(r_norm) });
    }

    // c = S P⁻¹ r
    preconditioner.apply(r, c);
    filter.apply(c);
    let mut delta = dot(r, c);

    for iteration in 1..=params.max_iterations {
        a.apply(c, q);
        filter.apply(q);
        let curvature = dot(c, q);
        if !curvature.is_finite() {
            return Err(CgError::NonFinite { iteration });
        }
        if curvature <= 0.0 {
            return Err(CgError::NotPositiveDefinite { iteration, curvature });
        }
        let alpha = delta / curvature;
        for (xi, ci) in x.iter_mut().zip(c.iter()) {
            *xi += alpha * *ci;
        }
        for (ri, qi) in r.iter_mut().zip(q.iter()) {
            *ri -= alpha * *qi;
        }
        r_norm = dot(r, r).sqrt();
        if !r_norm.is_finite() {
            return Err(CgError::NonFinite { iteration });
        }
        if r_norm <= target {
            return Ok(CgReport { iterations: iteration, relative_residual: relative(r_norm) });
        }
        preconditioner.apply(r, s);
        let delta_new = dot(r, s);
        let beta = delta_new / delta;
        delta = delta_new;
        for (ci, si) in c.iter_mut().zip(s.iter()) {
            *ci = *si + beta * *ci;
        }
        filter.apply(c);
    }
    Err(CgError::NoConvergence { iterations: params.max_iterations, relative_residual: relative(r_norm) })
}
