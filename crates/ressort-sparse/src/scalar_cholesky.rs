//! Sparse Cholesky of a scalar SPD matrix given by its diagonal and symmetric off-diagonal couplings,
//! solved for several right-hand sides at once (faer).
//!
//! For block matrices that are a scalar matrix times the 3×3 identity (a spring Laplacian plus lumped
//! masses), the three coordinates decouple: factoring the `n × n` scalar matrix once and solving the x, y
//! and z columns together is several times cheaper than the `3n × 3n` block factorisation. Fixed rows are
//! eliminated exactly: their row and column become the identity, so their unknowns come out zero.

use faer::linalg::solvers::Solve;
use faer::reborrow::Reborrow;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{MatMut, Side};
use glam::DVec3;

use crate::CholeskyError;

/// A factored scalar matrix.
#[derive(Debug)]
pub struct ScalarCholesky {
    n: usize,
    factor: Llt<usize, f64>,
    fixed: Vec<bool>,
    rhs: Vec<f64>,
}

impl ScalarCholesky {
    /// Factors `A` with `A_ii = diagonal[i]`, `A_ij = A_ji = value` for each `(i, j, value)` of `couplings`
    /// (duplicates add up), and the rows of `fixed` replaced by identity rows and columns.
    pub fn new(diagonal: &[f64], couplings: &[(usize, usize, f64)], fixed: &[bool]) -> Result<Self, CholeskyError> {
        let n = diagonal.len();
        let mut columns: Vec<Vec<(usize, f64)>> =
            (0..n).map(|i| vec![(i, if fixed[i] { 1.0 } else { diagonal[i] })]).collect();
        for &(i, j, value) in couplings {
            if i == j || fixed[i] || fixed[j] {
                continue;
            }
            let (row, col) = (i.max(j), i.min(j));
            columns[col].push((row, value));
        }
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        let mut values = Vec::new();
        for column in &mut columns {
            column.sort_by_key(|&(row, _)| row);
            let mut last: Option<usize> = None;
            for &(row, value) in column.iter() {
                if last == Some(row) {
                    *values.last_mut().expect("an entry was pushed") += value;
                } else {
                    row_idx.push(row);
                    values.push(value);
                    last = Some(row);
                }
            }
            col_ptr.push(row_idx.len());
        }
        if values.iter().any(|v: &f64| !v.is_finite()) {
            return Err(CholeskyError::NonFinite);
        }
        let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let analysis =
            SymbolicLlt::try_new(symbolic.rb(), Side::Lower).map_err(|e| CholeskyError::Symbolic(format!("{e:?}")))?;
        let matrix = SparseColMatRef::new(symbolic.rb(), &values);
        let factor = Llt::try_new_with_symbolic(analysis, matrix, Side::Lower)
            .map_err(|_| CholeskyError::NotPositiveDefinite)?;
        Ok(Self { n, factor, fixed: fixed.to_vec(), rhs: vec![0.0; 3 * n] })
    }

    /// Solves `A x = b` for the three coordinates of `b` at once; fixed rows get exactly zero.
    pub fn solve(&mut self, b: &[DVec3], x: &mut [DVec3]) -> Result<(), CholeskyError> {
        let n = self.n;
        for (i, bi) in b.iter().enumerate() {
            let value = if self.fixed[i] { DVec3::ZERO } else { *bi };
            for c in 0..3 {
                self.rhs[c * n + i] = value[c];
            }
        }
        if self.rhs.iter().any(|v| !v.is_finite()) {
            return Err(CholeskyError::NonFinite);
        }
        self.factor.solve_in_place(MatMut::from_column_major_slice_mut(&mut self.rhs, n, 3));
        for (i, xi) in x.iter_mut().enumerate() {
            *xi = DVec3::new(self.rhs[i], self.rhs[n + i], self.rhs[2 * n + i]);
        }
        Ok(())
    }
}
