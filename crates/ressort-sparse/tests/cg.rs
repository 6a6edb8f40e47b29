//! CG against a dense solve on random SPD block matrices, and its failure reports.
#![allow(clippy::needless_range_loop)] // dense elimination reads best with indices

use std::sync::Arc;

use glam::{DMat3, DVec3};
use ressort_sparse::{solve_cg, BlockJacobi, BlockMatrix, BlockPattern, CgError, CgParams, CgWorkspace, Filter};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn vec(&mut self) -> DVec3 {
        DVec3::new(self.next(), self.next(), self.next())
    }
}

/// A random sparse SPD matrix: a sum over random pairs of `Bᵀ B`-shaped couplings plus a diagonal shift.
fn random_spd(n: usize, pairs: usize, rng: &mut Rng) -> BlockMatrix {
    let mut edges = Vec::new();
    for _ in 0..pairs {
        let i = ((rng.next() + 1.0) * 0.5 * n as f64) as usize % n;
        let j = ((rng.next() + 1.0) * 0.5 * n as f64) as usize % n;
        if i != j {
            edges.push((i, j));
        }
    }
    let pattern = Arc::new(BlockPattern::from_pairs(n, edges.iter().copied()));
    let mut a = BlockMatrix::zeros(pattern.clone());
    // Each edge adds the PSD element matrix [[E, -E], [-E, E]] with E = G Gᵀ.
    for &(i, j) in &edges {
        let g = DMat3::from_cols(rng.vec(), rng.vec(), rng.vec());
        let e = g * g.transpose();
        a.add_at(pattern.slot(i, i).unwrap(), e);
        a.add_at(pattern.slot(j, j).unwrap(), e);
        a.add_at(pattern.slot(i, j).unwrap(), -e);
        a.add_at(pattern.slot(j, i).unwrap(), -e);
    }
    for i in 0..n {
        a.add_at(pattern.diagonal_slot(i), DMat3::from_diagonal(DVec3::splat(0.1 + rng.next().abs())));
    }
    a
}

fn dense_solve(mut m: Vec<Vec<f64>>, mut rhs: Vec<f64>) -> Vec<f64> {
    let n = rhs.len();
    for col in 0..n {
        let pivot = (col..n).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs())).unwrap();
        m.swap(col, pivot);
        rhs.swap(col, pivot);
        for row in col + 1..n {
            let f = m[row][col] / m[col][col];
            for k in col..n {
                m[row][k] -= f * m[col][k];
            }
            rhs[row] -= f * rhs[col];
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|k| m[row][k] * x[k]).sum();
        x[row] = (rhs[row] - s) / m[row][row];
    }
    x
}

#[test]
fn cg_matches_dense_solve_on_random_spd_matrices() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for trial in 0..20 {
        let n = 5 + trial * 3;
        let a = random_spd(n, 3 * n, &mut rng);
        let b: Vec<DVec3> = (0..n).map(|_| rng.vec()).collect();
        let mut x = vec![DVec3::ZERO; n];
        let mut pre = BlockJacobi::default();
        pre.update(&a);
        let params = CgParams { tolerance: 1e-12, max_iterations: 10 * 3 * n };
        let report = solve_cg(&a, &b, &mut x, &pre, &Filter::free(n), params, &mut CgWorkspace::default()).unwrap();
        assert!(report.relative_residual <= 1e-12);
        let flat_b: Vec<f64> = b.iter().flat_map(|v| v.to_array()).collect();
        let exact = dense_solve(a.to_dense(), flat_b);
        let scale = exact.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (k, e) in exact.iter().enumerate() {
            assert!((x[k / 3][k % 3] - e).abs() <= 1e-9 * scale, "trial {trial}, entry {k}");
        }
    }
}

#[test]
fn filtered_rows_keep_their_prescribed_value_and_the_rest_solves_the_reduced_system() {
    let mut rng = Rng(42);
    let n = 12;
    let a = random_spd(n, 30, &mut rng);
    let b: Vec<DVec3> = (0..n).map(|_| rng.vec()).collect();
    let mut filter = Filter::free(n);
    filter.fix(0);
    filter.fix(7);
    let mut pre = BlockJacobi::default();
    pre.update(&a);
    let mut x = vec![DVec3::ONE; n];
    let params = CgParams { tolerance: 1e-12, max_iterations: 1000 };
    solve_cg(&a, &b, &mut x, &pre, &filter, params, &mut CgWorkspace::default()).unwrap();
    assert_eq!(x[0], DVec3::ZERO);
    assert_eq!(x[7], DVec3::ZERO);
    // Free rows satisfy (A x)_i = b_i.
    let mut ax = vec![DVec3::ZERO; n];
    ressort_sparse::LinearOperator::apply(&a, &x, &mut ax);
    for i in (0..n).filter(|i| *i != 0 && *i != 7) {
        assert!((ax[i] - b[i]).length() < 1e-9, "row {i}");
    }
}

#[test]
fn indefinite_matrix_is_reported_not_solved() {
    let pattern = Arc::new(BlockPattern::from_pairs(2, [(0, 1)]));
    let mut a = BlockMatrix::zeros(pattern.clone());
    a.add_at(pattern.diagonal_slot(0), DMat3::from_diagonal(DVec3::new(1.0, 1.0, 1.0)));
    a.add_at(pattern.diagonal_slot(1), DMat3::from_diagonal(DVec3::new(-2.0, -2.0, -2.0)));
    let b = vec![DVec3::ZERO, DVec3::ONE];
    let mut x = vec![DVec3::ZERO; 2];
    let mut pre = BlockJacobi::default();
    // The identity preconditioner keeps the indefinite curvature visible.
    pre.update(&BlockMatrix::zeros(pattern));
    let err =
        solve_cg(&a, &b, &mut x, &pre, &Filter::free(2), CgParams::default(), &mut CgWorkspace::default()).unwrap_err();
    assert!(matches!(err, CgError::NotPositiveDefinite { iteration: 1, .. }), "{err:?}");
    assert!(err.to_string().contains("not positive definite"));
}

#[test]
fn iteration_limit_reports_iterations_and_residual() {
    let mut rng = Rng(7);
    let n = 40;
    let a = random_spd(n, 120, &mut rng);
    let b: Vec<DVec3> = (0..n).map(|_| rng.vec()).collect();
    let mut pre = BlockJacobi::default();
    pre.update(&a);
    let mut x = vec![DVec3::ZERO; n];
    let params = CgParams { tolerance: 1e-14, max_iterations: 3 };
    let err = solve_cg(&a, &b, &mut x, &pre, &Filter::free(n), params, &mut CgWorkspace::default()).unwrap_err();
    match err {
        CgError::NoConvergence { iterations, relative_residual } => {
            assert_eq!(iterations, 3);
            assert!(relative_residual > 1e-14 && relative_residual.is_finite());
        }
        other => panic!("expected NoConvergence, got {other:?}"),
    }
}

#[test]
fn non_finite_right_hand_side_is_reported() {
    let mut rng = Rng(3);
    let a = random_spd(4, 6, &mut rng);
    let mut b = vec![DVec3::ONE; 4];
    b[2].y = f64::NAN;
    let mut pre = BlockJacobi::default();
    pre.update(&a);
    let mut x = vec![DVec3::ZERO; 4];
    let err =
        solve_cg(&a, &b, &mut x, &pre, &Filter::free(4), CgParams::default(), &mut CgWorkspace::default()).unwrap_err();
    assert_eq!(err, CgError::NonFinite { iteration: 0 });
}

#[test]
fn cholesky_matches_the_dense_solve_and_cg_with_the_same_filter() {
    use ressort_sparse::BlockCholesky;
    let mut rng = Rng(0xC0FFEE);
    for trial in 0..10 {
        let n = 6 + 4 * trial;
        let a = random_spd(n, 3 * n, &mut rng);
        let b: Vec<DVec3> = (0..n).map(|_| rng.vec()).collect();
        let mut filter = Filter::free(n);
        filter.fix(0);
        filter.constrain_to_plane(n / 2, DVec3::new(0.0, 1.0, 0.0));
        let mut chol = BlockCholesky::new(a.pattern()).unwrap();
        chol.factor(&a, &filter).unwrap();
        let mut x = vec![DVec3::ONE; n];
        chol.solve(&b, &filter, &mut x).unwrap();
        let mut pre = BlockJacobi::default();
        pre.update(&a);
        let mut y = vec![DVec3::ZERO; n];
        let params = CgParams { tolerance: 1e-13, max_iterations: 10_000 };
        solve_cg(&a, &b, &mut y, &pre, &filter, params, &mut CgWorkspace::default()).unwrap();
        assert_eq!(x[0], DVec3::ZERO, "a fixed row gets exactly zero");
        assert!(x[n / 2].y.abs() < 1e-14, "a plane-constrained row has no normal component");
        let scale = y.iter().fold(0.0_f64, |m, v| m.max(v.abs().max_element()));
        for i in 0..n {
            assert!((x[i] - y[i]).abs().max_element() <= 1e-9 * scale, "trial {trial}, row {i}");
        }
        if trial == 0 {
            // Unconstrained, it is the dense solve.
            let free = Filter::free(n);
            chol.factor(&a, &free).unwrap();
            chol.solve(&b, &free, &mut x).unwrap();
            let exact = dense_solve(a.to_dense(), b.iter().flat_map(|v| v.to_array()).collect());
            for (k, e) in exact.iter().enumerate() {
                assert!((x[k / 3][k % 3] - e).abs() < 1e-9 * (1.0 + e.abs()));
            }
        }
    }
}

#[test]
fn cholesky_reports_an_indefinite_matrix() {
    use ressort_sparse::{BlockCholesky, CholeskyError};
    let pattern = Arc::new(BlockPattern::from_pairs(2, [(0, 1)]));
    let mut a = BlockMatrix::zeros(pattern.clone());
    a.add_at(pattern.diagonal_slot(0), DMat3::IDENTITY);
    a.add_at(pattern.diagonal_slot(1), -DMat3::IDENTITY);
    let mut chol = BlockCholesky::new(&pattern).unwrap();
    assert_eq!(chol.factor(&a, &Filter::free(2)), Err(CholeskyError::NotPositiveDefinite));
}
