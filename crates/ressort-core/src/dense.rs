//! Small dense LU factorisation with partial pivoting (for the linear form `U' = A U + b`, whose
//! matrices are tiny lecture examples).

use crate::math::Real;

/// A row-major square matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseMatrix {
    pub size: usize,
    pub data: Vec<Real>,
}

impl DenseMatrix {
    /// `size × size` zeros.
    pub fn zeros(size: usize) -> Self {
        Self { size, data: vec![0.0; size * size] }
    }

    /// Entry `(r, c)`.
    #[inline]
    pub fn get(&self, r: usize, c: usize) -> Real {
        self.data[r * self.size + c]
    }

    /// `y ← A x`.
    pub fn multiply(&self, x: &[Real], y: &mut [Real]) {
        for (r, yr) in y.iter_mut().enumerate() {
            *yr = self.data[r * self.size..(r + 1) * self.size].iter().zip(x).map(|(a, b)| a * b).sum();
        }
    }
}

/// `P A = L U`, stored in place.
#[derive(Clone, Debug)]
pub struct DenseLu {
    lu: DenseMatrix,
    permutation: Vec<usize>,
}

/// The matrix is singular to working precision (a zero pivot in column `column`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SingularMatrix {
    pub column: usize,
}

impl DenseLu {
    /// Factors `a`.
    pub fn factor(a: &DenseMatrix) -> Result<Self, SingularMatrix> {
        let n = a.size;
        let mut lu = a.clone();
        let mut permutation: Vec<usize> = (0..n).collect();
        for col in 0..n {
            let pivot = (col..n).max_by(|&p, &q| lu.get(p, col).abs().total_cmp(&lu.get(q, col).abs())).unwrap_or(col);
            if lu.get(pivot, col) == 0.0 || !lu.get(pivot, col).is_finite() {
                return Err(SingularMatrix { column: col });
            }
            if pivot != col {
                for k in 0..n {
                    lu.data.swap(col * n + k, pivot * n + k);
                }
                permutation.swap(col, pivot);
            }
            let d = lu.get(col, col);
            for row in col + 1..n {
                let factor = lu.get(row, col) / d;
                lu.data[row * n + col] = factor;
                for k in col + 1..n {
                    lu.data[row * n + k] -= factor * lu.data[col * n + k];
                }
            }
        }
        Ok(Self { lu, permutation })
    }

    /// Solves `A x = rhs`.
    pub fn solve(&self, rhs: &[Real]) -> Vec<Real> {
        let n = self.lu.size;
        let mut x: Vec<Real> = self.permutation.iter().map(|&p| rhs[p]).collect();
        for r in 0..n {
            let s: Real = (0..r).map(|k| self.lu.get(r, k) * x[k]).sum();
            x[r] -= s;
        }
        for r in (0..n).rev() {
            let s: Real = (r + 1..n).map(|k| self.lu.get(r, k) * x[k]).sum();
            x[r] = (x[r] - s) / self.lu.get(r, r);
        }
        x
    }
}
