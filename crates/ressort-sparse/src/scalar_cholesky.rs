//! Sparse Cholesky of a scalar SPD matrix given by its diagonal and symmetric off-diagonal couplings,
//! solved for several right-hand sides at once (faer).
//!
//! For block matrices that are a scalar matrix times the 3×3 identity (a spring Laplacian plus lumped
//! masses), the three coordinates decouple: factoring the `n × n` scalar matrix once and solving the x, y
//! and z columns together is several times cheaper than the `3n × 3n` block factorisation. Fixed rows are
//! eliminated exactly: their row and column become the identity, so their unknowns come out zero.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::reborrow::Reborrow;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Par, Side};
use glam::DVec3;

use crate::CholeskyError;

/// A factored scalar matrix `P A Pᵀ = L Lᵀ`: the fill-reducing permutation `P` (approximate minimum degree)
/// and the simplicial factor `L` by columns (diagonal first in each), as faer computes them.
///
/// The solves are ours: one pass over `L` moves all three coordinates (`DVec3` unknowns), where a solve with
/// three right-hand-side columns would read `L` three times or run dense micro-kernels on narrow blocks.
#[derive(Debug)]
pub struct ScalarCholesky {
    /// `order[k]`: the row of `A` that is row `k` of `P A Pᵀ`.
    order: Vec<usize>,
    col_ptr: Vec<usize>,
    row_idx: Vec<u32>,
    values: Vec<f64>,
    fixed: Vec<bool>,
    permuted: Vec<DVec3>,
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
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
            ..Default::default()
        };
        let analysis = factorize_symbolic_cholesky(symbolic.rb(), Side::Lower, SymmetricOrdering::Amd, params)
            .map_err(|e| CholeskyError::Symbolic(format!("{e:?}")))?;
        let mut values_l = vec![0.0; analysis.len_val()];
        let mut scratch = MemBuffer::new(analysis.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()));
        analysis
            .factorize_numeric_llt(
                &mut values_l,
                SparseColMatRef::new(symbolic.rb(), &values),
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut scratch),
                Default::default(),
            )
            .map_err(|_| CholeskyError::NotPositiveDefinite)?;
        let SymbolicCholeskyRaw::Simplicial(factor) = analysis.raw() else {
            return Err(CholeskyError::Symbolic(
                "faer chose a supernodal factor where a simplicial one was asked".into(),
            ));
        };
        let order = analysis.perm().map_or_else(|| (0..n).collect(), |p| p.arrays().0.to_vec());
        let row_idx = factor.row_idx().iter().map(|&r| u32::try_from(r).expect("fewer than 2³² rows")).collect();
        Ok(Self {
            order,
            col_ptr: factor.col_ptr().to_vec(),
            row_idx,
            values: values_l,
            fixed: fixed.to_vec(),
            permuted: vec![DVec3::ZERO; n],
        })
    }

    /// Entries stored in the factor `L` (its fill).
    pub fn factor_nonzeros(&self) -> usize {
        self.values.len()
    }

    /// Solves `A x = b` for the three coordinates of `b` at once; fixed rows get exactly zero.
    pub fn solve(&mut self, b: &[DVec3], x: &mut [DVec3]) -> Result<(), CholeskyError> {
        let z = &mut self.permuted;
        for (zk, &row) in z.iter_mut().zip(&self.order) {
            *zk = if self.fixed[row] { DVec3::ZERO } else { b[row] };
        }
        if z.iter().any(|v| !v.is_finite()) {
            return Err(CholeskyError::NonFinite);
        }
        // L w = z, by columns: w_j = z_j / L_jj, then z_i −= L_ij w_j below the diagonal.
        for j in 0..z.len() {
            let (diagonal, below) = (self.col_ptr[j], self.col_ptr[j] + 1..self.col_ptr[j + 1]);
            let wj = z[j] / self.values[diagonal];
            z[j] = wj;
            for (&i, &l) in self.row_idx[below.clone()].iter().zip(&self.values[below]) {
                z[i as usize] -= l * wj;
            }
        }
        // Lᵀ y = w, backwards: y_j = (w_j − Σ_{i>j} L_ij y_i) / L_jj.
        for j in (0..z.len()).rev() {
            let (diagonal, below) = (self.col_ptr[j], self.col_ptr[j] + 1..self.col_ptr[j + 1]);
            let mut sum = z[j];
            for (&i, &l) in self.row_idx[below.clone()].iter().zip(&self.values[below]) {
                sum -= l * z[i as usize];
            }
            z[j] = sum / self.values[diagonal];
        }
        for (zk, &row) in z.iter().zip(&self.order) {
            x[row] = *zk;
        }
        Ok(())
    }
}
