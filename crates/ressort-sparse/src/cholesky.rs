//! Sparse Cholesky solve of a symmetric positive definite block matrix (faer), with the same constraint
//! filter as CG.
//!
//! The scalar lower-triangle pattern and its symbolic factorisation (fill-reducing ordering, elimination
//! tree) are computed once from the block pattern; each solve re-assembles the values by slot and
//! factors numerically. Constraints are exact: with the filter's projections `S`, the system solved is
//! `(S A S + (I − S)) x = S b`, which is SPD when `A` is, and whose solution has `(I − S) x = 0` (pinned
//! points get exactly zero). Sequential, so the result does not depend on the thread count.

use faer::linalg::solvers::Solve;
use faer::reborrow::Reborrow;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{MatMut, Side};
use glam::{DMat3, DVec3};

use crate::{BlockMatrix, BlockPattern, Filter};

/// Why a Cholesky solve failed.
#[derive(Clone, Debug, PartialEq)]
pub enum CholeskyError {
    /// The symbolic factorisation could not be built (out of memory).
    Symbolic(String),
    /// The matrix is not positive definite on the free rows.
    NotPositiveDefinite,
    /// The right-hand side or the matrix holds NaN or infinity.
    NonFinite,
}

impl std::fmt::Display for CholeskyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Symbolic(e) => write!(f, "sparse Cholesky: symbolic factorisation failed ({e})"),
            Self::NotPositiveDefinite => write!(f, "sparse Cholesky: the matrix is not positive definite"),
            Self::NonFinite => write!(f, "sparse Cholesky: non-finite value in the matrix or the right-hand side"),
        }
    }
}

impl std::error::Error for CholeskyError {}

/// Where a scalar entry of the lower triangle comes from: block slot, row and column inside the block.
#[derive(Clone, Copy, Debug)]
struct EntrySource {
    slot: usize,
    row: usize,
    col: usize,
}

impl EntrySource {
    fn value(&self, blocks: &[DMat3]) -> f64 {
        blocks[self.slot].col(self.col)[self.row]
    }
}

/// A reusable sparse Cholesky solver for matrices on one block pattern.
#[derive(Debug)]
pub struct BlockCholesky {
    pattern_rows: usize,
    symbolic_matrix: SymbolicSparseColMat<usize>,
    symbolic: SymbolicLlt<usize>,
    sources: Vec<EntrySource>,
    values: Vec<f64>,
    factor: Option<Llt<usize, f64>>,
    blocks: Vec<DMat3>,
    rhs: Vec<f64>,
}

impl BlockCholesky {
    /// Builds the scalar lower-triangle pattern of `pattern` and its symbolic factorisation.
    pub fn new(pattern: &BlockPattern) -> Result<Self, CholeskyError> {
        let n = pattern.row_count();
        let mut col_ptr = Vec::with_capacity(3 * n + 1);
        let mut row_idx = Vec::new();
        let mut sources = Vec::new();
        col_ptr.push(0);
        // Scalar column 3j + c holds the entries (3i + r, 3j + c) with 3i + r ≥ 3j + c. By symmetry they are
        // read from the blocks of row j: A_ij = A_jiᵀ, so entry (r, c) of A_ij is entry (c, r) of A_ji.
        for j in 0..n {
            for c in 0..3 {
                for slot in pattern.row_slots(j) {
                    let i = pattern.column_of(slot);
                    for r in 0..3 {
                        if 3 * i + r >= 3 * j + c {
                            row_idx.push(3 * i + r);
                            sources.push(EntrySource { slot, row: c, col: r });
                        }
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        let symbolic_matrix = SymbolicSparseColMat::new_checked(3 * n, 3 * n, col_ptr, None, row_idx);
        let symbolic = SymbolicLlt::try_new(symbolic_matrix.rb(), Side::Lower)
            .map_err(|e| CholeskyError::Symbolic(format!("{e:?}")))?;
        let values = vec![0.0; sources.len()];
        Ok(Self {
            pattern_rows: n,
            symbolic_matrix,
            symbolic,
            sources,
            values,
            factor: None,
            blocks: Vec::new(),
            rhs: vec![0.0; 3 * n],
        })
    }

    /// Factors `S A S + (I − S)` (values only; the symbolic factorisation is reused).
    pub fn factor(&mut self, a: &BlockMatrix, filter: &Filter) -> Result<(), CholeskyError> {
        let pattern = a.pattern();
        debug_assert_eq!(pattern.row_count(), self.pattern_rows);
        // Filtered blocks S_j A_ji S_i of every slot of row j, plus (I − S_j) on the diagonal.
        self.blocks.resize(pattern.block_count(), DMat3::ZERO);
        for j in 0..self.pattern_rows {
            let s_j = filter.projection(j);
            for slot in pattern.row_slots(j) {
                let i = pattern.column_of(slot);
                let mut block = s_j * a.at(slot) * filter.projection(i);
                if i == j {
                    block += DMat3::IDENTITY - s_j;
                }
                self.blocks[slot] = block;
            }
        }
        for (value, source) in self.values.iter_mut().zip(&self.sources) {
            *value = source.value(&self.blocks);
        }
        if self.values.iter().any(|v| !v.is_finite()) {
            return Err(CholeskyError::NonFinite);
        }
        let matrix = SparseColMatRef::new(self.symbolic_matrix.rb(), &self.values);
        self.factor = Some(
            Llt::try_new_with_symbolic(self.symbolic.clone(), matrix, Side::Lower)
                .map_err(|_| CholeskyError::NotPositiveDefinite)?,
        );
        Ok(())
    }

    /// Solves with the last factorisation: `x = (S A S + (I − S))⁻¹ S b`.
    pub fn solve(&mut self, b: &[DVec3], filter: &Filter, x: &mut [DVec3]) -> Result<(), CholeskyError> {
        let factor = self.factor.as_ref().ok_or(CholeskyError::NotPositiveDefinite)?;
        for (i, bi) in b.iter().enumerate() {
            let s = filter.projection(i) * *bi;
            self.rhs[3 * i..3 * i + 3].copy_from_slice(&s.to_array());
        }
        if self.rhs.iter().any(|v| !v.is_finite()) {
            return Err(CholeskyError::NonFinite);
        }
        let n = self.rhs.len();
        factor.solve_in_place(MatMut::from_column_major_slice_mut(&mut self.rhs, n, 1));
        for (i, xi) in x.iter_mut().enumerate() {
            *xi = DVec3::from_slice(&self.rhs[3 * i..3 * i + 3]);
        }
        Ok(())
    }
}
