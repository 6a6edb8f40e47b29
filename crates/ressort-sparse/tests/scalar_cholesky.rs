//! The scalar sparse Cholesky: `A x = b` to rounding on a cloth-like matrix (masses plus a spring Laplacian of
//! a grid with its distance-2 springs), fixed rows coming out zero, and its failures.

use glam::DVec3;
use ressort_sparse::{CholeskyError, ScalarCholesky};

/// `diagonal` and couplings of `M + L` for an `n × n` grid: neighbours, diagonals and distance-2 neighbours.
fn grid_matrix(n: usize) -> (Vec<f64>, Vec<(usize, usize, f64)>) {
    let index = |r: usize, c: usize| r * n + c;
    let mut diagonal: Vec<f64> = (0..n * n).map(|i| 0.5 + (i % 7) as f64 * 0.1).collect();
    let mut couplings = Vec::new();
    for r in 0..n {
        for c in 0..n {
            for (dr, dc, k) in [(0, 1, 100.0), (1, 0, 100.0), (1, 1, 20.0), (0, 2, 2.0), (2, 0, 2.0)] {
                if r + dr < n && c + dc < n {
                    let (i, j) = (index(r, c), index(r + dr, c + dc));
                    diagonal[i] += k;
                    diagonal[j] += k;
                    couplings.push((i, j, -k));
                }
            }
        }
    }
    (diagonal, couplings)
}

fn apply(diagonal: &[f64], couplings: &[(usize, usize, f64)], fixed: &[bool], x: &[DVec3]) -> Vec<DVec3> {
    let mut y: Vec<DVec3> = (0..x.len()).map(|i| if fixed[i] { x[i] } else { diagonal[i] * x[i] }).collect();
    for &(i, j, a) in couplings {
        if !fixed[i] && !fixed[j] {
            y[i] += a * x[j];
            y[j] += a * x[i];
        }
    }
    y
}

#[test]
fn solves_a_grid_system_to_rounding_with_fixed_rows_zero() {
    let n = 24;
    let (diagonal, couplings) = grid_matrix(n);
    let fixed: Vec<bool> = (0..n * n).map(|i| i == 0 || i == n - 1 || i == 300).collect();
    let mut cholesky = ScalarCholesky::new(&diagonal, &couplings, &fixed).unwrap();
    let b: Vec<DVec3> = (0..n * n).map(|i| DVec3::new((i as f64).sin(), (i as f64 * 0.37).cos(), 1.0)).collect();
    let mut x = vec![DVec3::splat(f64::NAN); n * n];
    cholesky.solve(&b, &mut x).unwrap();
    for i in (0..n * n).filter(|&i| fixed[i]) {
        assert_eq!(x[i], DVec3::ZERO, "fixed row {i}");
    }
    let ax = apply(&diagonal, &couplings, &fixed, &x);
    for i in (0..n * n).filter(|&i| !fixed[i]) {
        assert!((ax[i] - b[i]).length() < 1e-11 * b[i].length().max(1.0), "row {i}: {} vs {}", ax[i], b[i]);
    }
}

#[test]
fn refuses_a_matrix_that_is_not_positive_definite_and_non_finite_data() {
    let couplings = [(0, 1, -2.0)];
    let indefinite = ScalarCholesky::new(&[1.0, 1.0], &couplings, &[false, false]);
    assert!(matches!(indefinite, Err(CholeskyError::NotPositiveDefinite)));
    let nan = ScalarCholesky::new(&[1.0, f64::NAN], &[], &[false, false]);
    assert!(matches!(nan, Err(CholeskyError::NonFinite)));
    let mut fine = ScalarCholesky::new(&[2.0, 2.0], &[(0, 1, -1.0)], &[false, false]).unwrap();
    let mut x = vec![DVec3::ZERO; 2];
    assert!(matches!(fine.solve(&[DVec3::ONE, DVec3::splat(f64::INFINITY)], &mut x), Err(CholeskyError::NonFinite)));
    fine.solve(&[DVec3::ONE, DVec3::ONE], &mut x).unwrap();
    assert!((x[0] - DVec3::ONE).length() < 1e-15 && (x[1] - DVec3::ONE).length() < 1e-15);
}
