//! Block-Jacobi preconditioner and the constraint filter of Baraff & Witkin (1998), §5.3.

use glam::{DMat3, DVec3};

use crate::BlockMatrix;

/// `P⁻¹ = diag(A_ii)⁻¹`: the inverse of each 3×3 diagonal block. A diagonal block that is not invertible
/// (a row fully constrained away, say) falls back to the inverse of its largest diagonal entry, or to
/// the identity, so the preconditioner is always defined; the filter then removes that row anyway.
#[derive(Clone, Debug, Default)]
pub struct BlockJacobi {
    inverse_diagonal: Vec<DMat3>,
}

impl BlockJacobi {
    /// Refreshes the inverse diagonal blocks from `a` (no allocation after the first call).
    pub fn update(&mut self, a: &BlockMatrix) {
        let pattern = a.pattern();
        let n = pattern.row_count();
        self.inverse_diagonal.resize(n, DMat3::IDENTITY);
        for (i, inv) in self.inverse_diagonal.iter_mut().enumerate() {
            let block = a.at(pattern.diagonal_slot(i));
            let det = block.determinant();
            *inv = if det.is_finite() && det.abs() > f64::MIN_POSITIVE {
                block.inverse()
            } else {
                let d = block.x_axis.x.abs().max(block.y_axis.y.abs()).max(block.z_axis.z.abs());
                if d > 0.0 && d.is_finite() {
                    DMat3::from_diagonal(DVec3::splat(1.0 / d))
                } else {
                    DMat3::IDENTITY
                }
            };
        }
    }

    /// `z = P⁻¹ r`.
    pub fn apply(&self, r: &[DVec3], z: &mut [DVec3]) {
        for ((zi, ri), inv) in z.iter_mut().zip(r).zip(&self.inverse_diagonal) {
            *zi = *inv * *ri;
        }
    }
}

/// Per-row constraint projection `S_i` (Baraff & Witkin 1998, eq. 5.3 onwards): the identity for a free
/// point, zero for a pinned one, `I − n nᵀ` for a point that may only slide on a plane of normal `n`.
/// CG keeps the unknowns in the range of `S`, so constraints are exact, not penalties.
#[derive(Clone, Debug, Default)]
pub struct Filter {
    projection: Vec<Option<DMat3>>,
}

impl Filter {
    /// A filter on `n` rows that constrains nothing.
    pub fn free(n: usize) -> Self {
        Self { projection: vec![None; n] }
    }

    /// Number of rows.
    pub fn row_count(&self) -> usize {
        self.projection.len()
    }

    /// Removes every degree of freedom of row `i`.
    pub fn fix(&mut self, i: usize) {
        self.projection[i] = Some(DMat3::ZERO);
    }

    /// Keeps row `i` free again.
    pub fn release(&mut self, i: usize) {
        self.projection[i] = None;
    }

    /// Constrains row `i` to move only within the plane orthogonal to unit `normal`.
    pub fn constrain_to_plane(&mut self, i: usize, normal: DVec3) {
        let previous = self.projection[i].unwrap_or(DMat3::IDENTITY);
        let plane = DMat3::IDENTITY - DMat3::from_cols(normal * normal.x, normal * normal.y, normal * normal.z);
        self.projection[i] = Some(plane * previous);
    }

    /// The projection `S_i` of row `i` (the identity for a free row).
    pub fn projection(&self, i: usize) -> DMat3 {
        self.projection[i].unwrap_or(DMat3::IDENTITY)
    }

    /// Whether row `i` is constrained at all.
    pub fn is_constrained(&self, i: usize) -> bool {
        self.projection[i].is_some()
    }

    /// `v ← S v`.
    pub fn apply(&self, v: &mut [DVec3]) {
        for (vi, s) in v.iter_mut().zip(&self.projection) {
            if let Some(s) = s {
                *vi = *s * *vi;
            }
        }
    }
}
