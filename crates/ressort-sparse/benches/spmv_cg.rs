//! SpMV and block-Jacobi PCG on the stiffness pattern of a 64×64 grid of springs, and the scalar Cholesky
//! solve of projective dynamics on the 64×64 cloth-hang matrix.

use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use glam::{DMat3, DVec3};
use ressort_sparse::{
    solve_cg, BlockJacobi, BlockMatrix, BlockPattern, CgParams, CgWorkspace, Filter, LinearOperator, ScalarCholesky,
};

fn grid_laplacian(n: usize) -> BlockMatrix {
    let idx = |i: usize, j: usize| j * n + i;
    let mut edges = Vec::new();
    for j in 0..n {
        for i in 0..n {
            if i + 1 < n {
                edges.push((idx(i, j), idx(i + 1, j)));
            }
            if j + 1 < n {
                edges.push((idx(i, j), idx(i, j + 1)));
            }
        }
    }
    let pattern = Arc::new(BlockPattern::from_pairs(n * n, edges.iter().copied()));
    let mut a = BlockMatrix::zeros(pattern.clone());
    let e = DMat3::IDENTITY * 10.0;
    for &(i, j) in &edges {
        a.add_at(pattern.diagonal_slot(i), e);
        a.add_at(pattern.diagonal_slot(j), e);
        a.add_at(pattern.slot(i, j).unwrap(), -e);
        a.add_at(pattern.slot(j, i).unwrap(), -e);
    }
    for i in 0..n * n {
        a.add_at(pattern.diagonal_slot(i), DMat3::IDENTITY);
    }
    a
}

/// `M/h² + L` of the cloth-hang benchmark at `n × n`, h = 1/60 s: structural 1000, shear 200 and distance-2
/// bend 20 N/m springs, 0.2 kg in all, pinned at two corners.
fn cloth_hang_matrix(n: usize) -> ScalarCholesky {
    let index = |r: usize, c: usize| r * n + c;
    let mass_over_h2 = 0.2 / (n * n) as f64 * 3600.0;
    let mut diagonal = vec![mass_over_h2; n * n];
    let mut couplings = Vec::new();
    for r in 0..n {
        for c in 0..n {
            for (dr, dc, k) in
                [(0, 1, 1000.0), (1, 0, 1000.0), (1, 1, 200.0), (1, -1, 200.0), (0, 2, 20.0), (2, 0, 20.0)]
            {
                let (r2, c2) = (r as i64 + dr, c as i64 + dc);
                if r2 < n as i64 && (0..n as i64).contains(&c2) {
                    let (i, j) = (index(r, c), index(r2 as usize, c2 as usize));
                    diagonal[i] += k;
                    diagonal[j] += k;
                    couplings.push((i, j, -k));
                }
            }
        }
    }
    let fixed: Vec<bool> = (0..n * n).map(|i| i == 0 || i == n - 1).collect();
    ScalarCholesky::new(&diagonal, &couplings, &fixed).expect("the cloth matrix is SPD")
}

fn bench(c: &mut Criterion) {
    let mut cholesky = cloth_hang_matrix(64);
    let b: Vec<DVec3> = (0..64 * 64).map(|i| DVec3::new(i as f64, 1.0, -(i as f64))).collect();
    let mut solved = vec![DVec3::ZERO; b.len()];
    c.bench_function("scalar_cholesky_solve_cloth_64x64", |bench| bench.iter(|| cholesky.solve(&b, &mut solved)));

    let a = grid_laplacian(64);
    let n = a.row_count();
    let x: Vec<DVec3> = (0..n).map(|i| DVec3::new(i as f64, 1.0, -(i as f64))).collect();
    let mut y = vec![DVec3::ZERO; n];
    c.bench_function("spmv_grid_64x64", |b| b.iter(|| a.apply(&x, &mut y)));
    let mut pre = BlockJacobi::default();
    pre.update(&a);
    let mut ws = CgWorkspace::default();
    let params = CgParams { tolerance: 1e-6, max_iterations: 2000 };
    c.bench_function("pcg_grid_64x64_rtol_1e-6", |b| {
        b.iter(|| {
            let mut sol = vec![DVec3::ZERO; n];
            solve_cg(&a, &x, &mut sol, &pre, &Filter::free(n), params, &mut ws).unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
