//! Block-3×3 sparse matrix values over a shared [`BlockPattern`], and the operator trait CG consumes.

use std::sync::Arc;

use glam::{DMat3, DVec3};
use rayon::prelude::*;

use crate::{BlockPattern, PARALLEL_MIN_ROWS};

/// Anything that applies `y = A x` to block vectors (one `DVec3` per block row).
pub trait LinearOperator: Sync {
    /// Number of block rows of `A`.
    fn row_count(&self) -> usize;
    /// `y = A x`; `x` and `y` both hold `row_count()` blocks.
    fn apply(&self, x: &[DVec3], y: &mut [DVec3]);
}

/// Values of a block matrix. Assembly writes blocks by slot (see [`BlockPattern::slot`]), so refilling the
/// values each step costs no search and no allocation.
#[derive(Clone, Debug)]
pub struct BlockMatrix {
    pattern: Arc<BlockPattern>,
    values: Vec<DMat3>,
}

impl BlockMatrix {
    /// All-zero matrix on `pattern`.
    pub fn zeros(pattern: Arc<BlockPattern>) -> Self {
        let values = vec![DMat3::ZERO; pattern.block_count()];
        Self { pattern, values }
    }

    /// The shared pattern.
    pub fn pattern(&self) -> &Arc<BlockPattern> {
        &self.pattern
    }

    /// Sets every block to zero, keeping the pattern.
    pub fn set_zero(&mut self) {
        self.values.fill(DMat3::ZERO);
    }

    /// Adds `block` to the block stored at `slot`.
    #[inline]
    pub fn add_at(&mut self, slot: usize, block: DMat3) {
        self.values[slot] += block;
    }

    /// The block stored at `slot`.
    #[inline]
    pub fn at(&self, slot: usize) -> DMat3 {
        self.values[slot]
    }

    /// All stored blocks, in slot order.
    pub fn values(&self) -> &[DMat3] {
        &self.values
    }

    /// All stored blocks, mutable, in slot order.
    pub fn values_mut(&mut self) -> &mut [DMat3] {
        &mut self.values
    }

    /// Block `(i, j)`, zero where the pattern holds none. For tests and diagnostics (it searches).
    pub fn block(&self, i: usize, j: usize) -> DMat3 {
        self.pattern.slot(i, j).map_or(DMat3::ZERO, |s| self.values[s])
    }

    /// `self = a·A + b·B` on the same pattern (how implicit Euler forms `M + h D + h² K`).
    pub fn set_linear_combination(&mut self, a: f64, lhs: &BlockMatrix, b: f64, rhs: &BlockMatrix) {
        debug_assert!(Arc::ptr_eq(&self.pattern, &lhs.pattern) && Arc::ptr_eq(&self.pattern, &rhs.pattern));
        for ((out, l), r) in self.values.iter_mut().zip(&lhs.values).zip(&rhs.values) {
            *out = *l * a + *r * b;
        }
    }

    /// Dense copy (row-major, `3n × 3n`), for tests and small direct solves.
    pub fn to_dense(&self) -> Vec<Vec<f64>> {
        let n = 3 * self.pattern.row_count();
        let mut dense = vec![vec![0.0; n]; n];
        for i in 0..self.pattern.row_count() {
            for slot in self.pattern.row_slots(i) {
                let j = self.pattern.column_of(slot);
                let m = self.values[slot];
                for r in 0..3 {
                    for c in 0..3 {
                        dense[3 * i + r][3 * j + c] = m.col(c)[r];
                    }
                }
            }
        }
        dense
    }

    fn row_product(&self, i: usize, x: &[DVec3]) -> DVec3 {
        self.pattern
            .row_slots(i)
            .fold(DVec3::ZERO, |acc, slot| acc + self.values[slot] * x[self.pattern.column_of(slot)])
    }
}

impl LinearOperator for BlockMatrix {
    fn row_count(&self) -> usize {
        self.pattern.row_count()
    }

    /// Sparse matrix–vector product. Each row is summed in slot order by one thread, so the result is
    /// the same bit for bit at any thread count.
    fn apply(&self, x: &[DVec3], y: &mut [DVec3]) {
        debug_assert_eq!(x.len(), self.row_count());
        debug_assert_eq!(y.len(), self.row_count());
        if y.len() < PARALLEL_MIN_ROWS {
            for (i, yi) in y.iter_mut().enumerate() {
                *yi = self.row_product(i, x);
            }
        } else {
            y.par_iter_mut().enumerate().for_each(|(i, yi)| *yi = self.row_product(i, x));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spmv_matches_dense_product() {
        let pattern = Arc::new(BlockPattern::from_pairs(3, [(0, 1), (1, 2)]));
        let mut a = BlockMatrix::zeros(pattern.clone());
        let mut k = 1.0;
        for i in 0..3 {
            for slot in pattern.row_slots(i) {
                a.add_at(slot, DMat3::from_cols_array(&[k, 2.0, 0.5, -1.0, k, 3.0, 0.25, 1.5, -k]));
                k += 1.0;
            }
        }
        let x = vec![DVec3::new(1.0, -2.0, 0.5), DVec3::new(0.0, 3.0, 1.0), DVec3::new(-1.0, 1.0, 2.0)];
        let mut y = vec![DVec3::ZERO; 3];
        a.apply(&x, &mut y);
        let dense = a.to_dense();
        let flat: Vec<f64> = x.iter().flat_map(|v| v.to_array()).collect();
        for r in 0..9 {
            let expected: f64 = (0..9).map(|c| dense[r][c] * flat[c]).sum();
            assert!((y[r / 3][r % 3] - expected).abs() < 1e-12);
        }
    }
}
