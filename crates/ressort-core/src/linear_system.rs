//! The lecture's matrix form `U' = A U + b` (§2), on the flat unknowns `U = (x₀ … x_{n−1}, v₀ … v_{n−1})`.
//!
//! Free fall is `A = [[0, I], [0, 0]]`, `b = (0, g)`; a 1D spring adds `−k/m` below the diagonal.
//! Implicit Euler solves this form exactly: `U^{k+1} = (I − Δt A)⁻¹ (U^k + Δt b)`.

use crate::dense::DenseMatrix;
use crate::math::{DVec3, Real};
use crate::state::{State, StateDot};
use crate::system::{Linear, System};

/// Why a linear system could not be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum LinearSystemError {
    /// `A` is not `6n × 6n` or `b` is not of length `6n`.
    Shape { expected: usize, matrix: (usize, usize), offset: usize },
    /// An entry of `A` or `b` is NaN or infinite.
    NonFinite { what: &'static str, index: usize },
}

impl std::fmt::Display for LinearSystemError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Shape { expected, matrix, offset } => write!(
                f,
                "linear system: A is {}×{} and b has {offset} entries, but the state has {expected} unknowns \
                 (3 positions + 3 velocities per point); A must be {expected}×{expected} and b of length {expected}",
                matrix.0, matrix.1
            ),
            Self::NonFinite { what, index } => write!(f, "linear system: {what}[{index}] is not finite"),
        }
    }
}

impl std::error::Error for LinearSystemError {}

/// `U' = A U + b` with constant `A` and `b`.
#[derive(Clone, Debug)]
pub struct LinearSystem {
    particle_count: usize,
    matrix: DenseMatrix,
    offset: Vec<Real>,
}

impl LinearSystem {
    /// `a` is row-major `6n × 6n`, `b` of length `6n`, for `n = particle_count`.
    pub fn new(particle_count: usize, a: Vec<Real>, a_rows: usize, b: Vec<Real>) -> Result<Self, LinearSystemError> {
        let m = 6 * particle_count;
        let a_cols = a.len().checked_div(a_rows).unwrap_or(0);
        if a_rows != m || a.len() != m * m || b.len() != m {
            return Err(LinearSystemError::Shape { expected: m, matrix: (a_rows, a_cols), offset: b.len() });
        }
        if let Some(index) = a.iter().position(|v| !v.is_finite()) {
            return Err(LinearSystemError::NonFinite { what: "A", index });
        }
        if let Some(index) = b.iter().position(|v| !v.is_finite()) {
            return Err(LinearSystemError::NonFinite { what: "b", index });
        }
        Ok(Self { particle_count, matrix: DenseMatrix { size: m, data: a }, offset: b })
    }

    fn rate_flat(&self, state: &State) -> Vec<Real> {
        let u = state.to_flat();
        let mut du = vec![0.0; u.len()];
        self.matrix.multiply(&u, &mut du);
        for (d, b) in du.iter_mut().zip(&self.offset) {
            *d += b;
        }
        du
    }
}

impl System for LinearSystem {
    fn particle_count(&self) -> usize {
        self.particle_count
    }

    fn eval(&self, state: &State, rate: &mut StateDot) {
        let du = self.rate_flat(state);
        let n = self.particle_count;
        for i in 0..n {
            rate.points.dx[i] = DVec3::from_slice(&du[3 * i..3 * i + 3]);
            rate.points.dv[i] = DVec3::from_slice(&du[3 * (n + i)..3 * (n + i) + 3]);
        }
    }

    fn position_rate(&self, state: &State, _h: Real, rate: &mut StateDot) {
        let du = self.rate_flat(state);
        for (i, dxi) in rate.points.dx.iter_mut().enumerate() {
            *dxi = DVec3::from_slice(&du[3 * i..3 * i + 3]);
        }
    }

    fn linear(&self) -> Option<&dyn Linear> {
        Some(self)
    }
}

impl Linear for LinearSystem {
    fn matrix(&self) -> &DenseMatrix {
        &self.matrix
    }

    fn offset(&self) -> &[Real] {
        &self.offset
    }
}
