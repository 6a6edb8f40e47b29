//! SpMV and block-Jacobi PCG on the stiffness pattern of a 64×64 grid of springs.

use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use glam::{DMat3, DVec3};
use ressort_sparse::{solve_cg, BlockJacobi, BlockMatrix, BlockPattern, CgParams, CgWorkspace, Filter, LinearOperator};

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

fn bench(c: &mut Criterion) {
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
