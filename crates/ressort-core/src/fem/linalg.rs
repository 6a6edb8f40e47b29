//! Small dense symmetric eigensolves and the invertible polar decomposition the elements need.
//!
//! * [`symmetric_eigen`]: cyclic Jacobi rotations on an `N × N` symmetric matrix (Golub & Van Loan,
//!   *Matrix Computations*, §8.5). A fixed sweep order, no threads: the same bits on every machine.
//! * [`project_positive`]: `A⁺ = Q max(Λ, 0) Qᵀ`, the nearest positive semi-definite matrix (Teran et al.
//!   2005, per-element eigenvalue clamping).
//! * [`signed_polar`]: `F = R S` with `R` a rotation and `S` symmetric, the smallest singular value taking
//!   the sign of `det F` (Irving, Teran & Fedkiw 2004, "Invertible finite elements").

use crate::math::{DMat3, DVec3, Real};

/// Jacobi sweeps stop when the off-diagonal mass is below this fraction of the matrix's.
const OFF_DIAGONAL_TOLERANCE: Real = 1e-30;

/// At most this many sweeps (Jacobi converges quadratically: 6 to 10 sweeps reach round-off for N ≤ 12).
const MAX_SWEEPS: usize = 30;

/// Eigenvalues `λ` and eigenvectors (columns of `q`: `q[row][k]` is entry `row` of vector `k`) of the
/// symmetric `a`, so `a = q diag(λ) qᵀ`; in no particular order.
pub fn symmetric_eigen<const N: usize>(mut a: [[Real; N]; N]) -> ([Real; N], [[Real; N]; N]) {
    let mut q = [[0.0; N]; N];
    for (k, row) in q.iter_mut().enumerate() {
        row[k] = 1.0;
    }
    let total: Real = a.iter().flatten().map(|v| v * v).sum();
    for _ in 0..MAX_SWEEPS {
        let off: Real = (0..N)
            .flat_map(|i| (0..N).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        if off <= OFF_DIAGONAL_TOLERANCE * total || off == 0.0 {
            break;
        }
        for p in 0..N {
            for r in p + 1..N {
                if a[p][r] == 0.0 {
                    continue;
                }
                // The rotation in the (p, r) plane that zeroes a[p][r].
                let theta = (a[r][r] - a[p][p]) / (2.0 * a[p][r]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (akp, akr) = (row[p], row[r]);
                    row[p] = c * akp - s * akr;
                    row[r] = s * akp + c * akr;
                }
                let (row_p, row_r) = (a[p], a[r]);
                for k in 0..N {
                    a[p][k] = c * row_p[k] - s * row_r[k];
                    a[r][k] = s * row_p[k] + c * row_r[k];
                }
                for row in q.iter_mut() {
                    let (qp, qr) = (row[p], row[r]);
                    row[p] = c * qp - s * qr;
                    row[r] = s * qp + c * qr;
                }
            }
        }
    }
    let mut values = [0.0; N];
    for (k, value) in values.iter_mut().enumerate() {
        *value = a[k][k];
    }
    (values, q)
}

/// The positive semi-definite projection `Q max(Λ, 0) Qᵀ` of the symmetric `a` (symmetrised first, so
/// round-off in its assembly does not matter); `a` itself when it has no negative eigenvalue. Most elements
/// of a mesh near rest have none: a Cholesky factorisation of `a + ε I` (ε a round-off of its scale) tells
/// so at a tenth of the eigensolve's cost, which then runs only where it is needed.
pub fn project_positive<const N: usize>(a: &[[Real; N]; N]) -> [[Real; N]; N] {
    let mut sym = *a;
    for i in 0..N {
        for j in i + 1..N {
            let mean = 0.5 * (a[i][j] + a[j][i]);
            sym[i][j] = mean;
            sym[j][i] = mean;
        }
    }
    if is_positive_semidefinite(&sym) {
        return sym;
    }
    let (values, q) = symmetric_eigen(sym);
    if values.iter().all(|&v| v >= 0.0) {
        return sym;
    }
    let mut out = [[0.0; N]; N];
    for (k, &value) in values.iter().enumerate() {
        if value <= 0.0 {
            continue;
        }
        for i in 0..N {
            let scaled = value * q[i][k];
            for j in 0..N {
                out[i][j] += scaled * q[j][k];
            }
        }
    }
    out
}

/// Whether the symmetric `a` has no eigenvalue below `−ε`, `ε = 10⁻¹⁰ · max |aᵢᵢ|`: its shifted Cholesky
/// factorisation `a + ε I = L Lᵀ` succeeds.
fn is_positive_semidefinite<const N: usize>(a: &[[Real; N]; N]) -> bool {
    let scale = (0..N).map(|i| a[i][i].abs()).fold(0.0, Real::max);
    let shift = 1e-10 * scale + Real::MIN_POSITIVE;
    let mut l = [[0.0; N]; N];
    for j in 0..N {
        let diagonal = a[j][j] + shift - l[j][..j].iter().map(|v| v * v).sum::<Real>();
        if diagonal <= 0.0 {
            return false;
        }
        let pivot = diagonal.sqrt();
        l[j][j] = pivot;
        for i in j + 1..N {
            let value = a[i][j] - l[i][..j].iter().zip(&l[j][..j]).map(|(p, q)| p * q).sum::<Real>();
            l[i][j] = value / pivot;
        }
    }
    true
}

/// `F = R S`, the invertible polar decomposition: `R` a proper rotation, `S = V diag(σ) Vᵀ` symmetric with
/// `σ₁ ≥ σ₂ ≥ |σ₃|` and `σ₃ < 0` exactly when `det F < 0` (an inverted element). Also returns `V` and `σ`.
///
/// From the eigen-decomposition `FᵀF = V Σ² V` (V made a rotation): `uₖ = F vₖ / σₖ` for the two largest
/// singular values, `u₃ = u₁ × u₂`, `σ₃ = u₃ · F v₃` (signed), `R = U Vᵀ`. A collapsed element (σ₂ or σ₁
/// at round-off) completes `U` with any orthonormal directions, so `R` stays a rotation.
pub fn signed_polar(f: DMat3) -> SignedPolar {
    let ftf = f.transpose() * f;
    let m = [ftf.x_axis.to_array(), ftf.y_axis.to_array(), ftf.z_axis.to_array()];
    let (values, q) = symmetric_eigen(m);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
    let column = |k: usize| DVec3::new(q[0][k], q[1][k], q[2][k]);
    let (v1, v2) = (column(order[0]), column(order[1]));
    let v3 = v1.cross(v2);
    let scale = f.to_cols_array().iter().map(|x| x.abs()).fold(0.0, Real::max);
    let tiny = 1e-12 * scale.max(Real::MIN_POSITIVE);
    let (fv1, fv2) = (f * v1, f * v2);
    let (s1, s2) = (fv1.length(), fv2.length());
    let u1 = if s1 > tiny { fv1 / s1 } else { v1 };
    let u2 = if s2 > tiny {
        let u = fv2 / s2;
        (u - u1 * u1.dot(u)).normalize()
    } else {
        u1.any_orthonormal_vector()
    };
    let u3 = u1.cross(u2);
    let s3 = u3.dot(f * v3);
    let v = DMat3::from_cols(v1, v2, v3);
    let u = DMat3::from_cols(u1, u2, u3);
    let sigma = DVec3::new(s1, s2, s3);
    let rotation = u * v.transpose();
    let stretch = v * DMat3::from_diagonal(sigma) * v.transpose();
    SignedPolar { rotation, stretch, v, sigma }
}

/// The result of [`signed_polar`].
#[derive(Clone, Copy, Debug)]
pub struct SignedPolar {
    pub rotation: DMat3,
    pub stretch: DMat3,
    /// The principal directions (columns), a rotation.
    pub v: DMat3,
    /// The signed singular values, `σ₁ ≥ σ₂ ≥ |σ₃|`.
    pub sigma: DVec3,
}

/// The skew matrix `[w]×` with `[w]× a = w × a`.
pub fn cross_matrix(w: DVec3) -> DMat3 {
    DMat3::from_cols(DVec3::new(0.0, w.z, -w.y), DVec3::new(-w.z, 0.0, w.x), DVec3::new(w.y, -w.x, 0.0))
}

/// The vector `w` of a skew matrix `m = [w]×` (of `½ (m − mᵀ)` for any `m`).
pub fn axial(m: DMat3) -> DVec3 {
    // Entry (row i, column j) is m.col(j)[i].
    0.5 * DVec3::new(m.y_axis.z - m.z_axis.y, m.z_axis.x - m.x_axis.z, m.x_axis.y - m.y_axis.x)
}

/// The 9×9 matrix of a linear map of 3×3 matrices on column-major `vec` (entry `(i, j)` at `3j + i`):
/// column `c` is `vec(map(E_c))` for the `c`-th unit matrix `E_c`.
pub fn linear_map_matrix(map: impl Fn(DMat3) -> DMat3) -> [[Real; 9]; 9] {
    let mut matrix = [[0.0; 9]; 9];
    for c in 0..9 {
        let mut unit = [0.0; 9];
        unit[c] = 1.0;
        for (r, value) in map(DMat3::from_cols_array(&unit)).to_cols_array().into_iter().enumerate() {
            matrix[r][c] = value;
        }
    }
    matrix
}

/// `tr M`.
pub fn trace(m: DMat3) -> Real {
    m.x_axis.x + m.y_axis.y + m.z_axis.z
}

/// `½ (M + Mᵀ)`.
pub fn symmetric(m: DMat3) -> DMat3 {
    (m + m.transpose()) * 0.5
}

/// `A : B`, the Frobenius inner product.
pub fn double_dot(a: DMat3, b: DMat3) -> Real {
    a.x_axis.dot(b.x_axis) + a.y_axis.dot(b.y_axis) + a.z_axis.dot(b.z_axis)
}

/// The cofactor matrix `cof F = ∂(det F)/∂F = det F · F⁻ᵀ`, by columns `f₁ × f₂, f₂ × f₀, f₀ × f₁`
/// (defined for singular and inverted F alike).
pub fn cofactor(f: DMat3) -> DMat3 {
    DMat3::from_cols(f.y_axis.cross(f.z_axis), f.z_axis.cross(f.x_axis), f.x_axis.cross(f.y_axis))
}

/// The derivative of [`cofactor`] at `f` in the direction `df`.
pub fn cofactor_differential(f: DMat3, df: DMat3) -> DMat3 {
    DMat3::from_cols(
        df.y_axis.cross(f.z_axis) + f.y_axis.cross(df.z_axis),
        df.z_axis.cross(f.x_axis) + f.z_axis.cross(df.x_axis),
        df.x_axis.cross(f.y_axis) + f.x_axis.cross(df.y_axis),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DMat3, b: DMat3, tol: Real) -> bool {
        a.to_cols_array().iter().zip(b.to_cols_array()).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn eigen_reconstructs_a_symmetric_matrix() {
        let a = [[4.0, 1.0, -2.0, 0.5], [1.0, 3.0, 0.0, 1.0], [-2.0, 0.0, -1.0, 2.0], [0.5, 1.0, 2.0, 0.0]];
        let (values, q) = symmetric_eigen(a);
        for i in 0..4 {
            for j in 0..4 {
                let r: Real = (0..4).map(|k| q[i][k] * values[k] * q[j][k]).sum();
                assert!((r - a[i][j]).abs() < 1e-13, "({i},{j}): {r} vs {}", a[i][j]);
                let o: Real = (0..4).map(|k| q[k][i] * q[k][j]).sum();
                assert!((o - if i == j { 1.0 } else { 0.0 }).abs() < 1e-13);
            }
        }
        let trace: Real = values.iter().sum();
        assert!((trace - 6.0).abs() < 1e-13);
    }

    #[test]
    fn projection_clamps_negative_eigenvalues_only() {
        let a = [[1.0, 2.0], [2.0, 1.0]]; // eigenvalues 3 and −1
        let p = project_positive(&a);
        // 3 · ½ [[1, 1], [1, 1]]
        for row in p {
            for v in row {
                assert!((v - 1.5).abs() < 1e-14);
            }
        }
        let spd = [[2.0, 1.0], [1.0, 2.0]];
        assert_eq!(project_positive(&spd), spd);
    }

    #[test]
    fn signed_polar_of_rotations_stretches_and_inversions() {
        let r = DMat3::from_quat(glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.7));
        let s = DMat3::from_cols(DVec3::new(1.3, 0.1, 0.0), DVec3::new(0.1, 0.8, 0.2), DVec3::new(0.0, 0.2, 1.1));
        let polar = signed_polar(r * s);
        assert!(close(polar.rotation, r, 1e-12), "{:?}", polar.rotation);
        assert!(close(polar.stretch, s, 1e-12));
        // An inverted element: a reflection through the plane z = 0 after the rotation.
        let f = r * DMat3::from_diagonal(DVec3::new(1.0, 0.9, -0.2));
        let polar = signed_polar(f);
        assert!((polar.rotation.determinant() - 1.0).abs() < 1e-12);
        assert!(close(polar.rotation * polar.stretch, f, 1e-12));
        assert!(polar.sigma.z < 0.0 && (polar.sigma.z + 0.2).abs() < 1e-12);
        // A fully collapsed element still has a rotation.
        let polar = signed_polar(DMat3::ZERO);
        assert!((polar.rotation.determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn cofactor_is_the_gradient_of_the_determinant() {
        let f = DMat3::from_cols(DVec3::new(1.2, 0.3, -0.1), DVec3::new(0.2, 0.7, 0.4), DVec3::new(-0.3, 0.1, 1.5));
        let df = DMat3::from_cols(DVec3::new(0.1, -0.2, 0.3), DVec3::new(0.05, 0.1, -0.4), DVec3::new(0.2, 0.3, 0.1));
        let eps = 1e-6;
        let numeric = ((f + df * eps).determinant() - (f - df * eps).determinant()) / (2.0 * eps);
        assert!((numeric - double_dot(cofactor(f), df)).abs() < 1e-9);
        assert!(close(cofactor(f), f.determinant() * f.inverse().transpose(), 1e-12));
        let numeric = (cofactor(f + df * eps) - cofactor(f - df * eps)) * (0.5 / eps);
        assert!(close(numeric, cofactor_differential(f, df), 1e-9));
    }
}
