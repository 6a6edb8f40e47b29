//! Whole-step kernels: the 100-mass chain under Dormand–Prince (the scipy comparison's Rust side) and one
//! evaluation of its rate, and one fixed step of each scheme on a 64×64 spring grid.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use ressort_core::math::DVec3;
use ressort_core::model::{Gravity, Springs};
use ressort_core::{ForceModel, IntegratorKind, IntegratorOptions, MechanicalSystem, Simulation, State};

fn chain(n: usize) -> (MechanicalSystem, State) {
    let x: Vec<DVec3> = (0..n).map(|i| DVec3::new(0.05 * i as f64, 0.0, 0.0)).collect();
    let ends: Vec<[usize; 2]> = (0..n - 1).map(|i| [i, i + 1]).collect();
    let m = ends.len();
    let springs = Springs::new(n, ends, vec![0.05; m], vec![100.0; m], vec![0.0; m]).unwrap();
    let models: Vec<Box<dyn ForceModel>> =
        vec![Box::new(Gravity { acceleration: DVec3::new(0.0, -9.81, 0.0) }), Box::new(springs)];
    (MechanicalSystem::new(vec![0.01; n], &[0], models).unwrap(), State::new(x, vec![DVec3::ZERO; n]))
}

fn grid(n: usize) -> (MechanicalSystem, State) {
    let idx = |i: usize, j: usize| j * n + i;
    let h = 1.0 / (n - 1) as f64;
    let x: Vec<DVec3> = (0..n * n).map(|k| DVec3::new((k % n) as f64 * h, 1.0, (k / n) as f64 * h)).collect();
    let mut ends = Vec::new();
    for j in 0..n {
        for i in 0..n {
            if i + 1 < n {
                ends.push([idx(i, j), idx(i + 1, j)]);
            }
            if j + 1 < n {
                ends.push([idx(i, j), idx(i, j + 1)]);
            }
            if i + 1 < n && j + 1 < n {
                ends.push([idx(i, j), idx(i + 1, j + 1)]);
                ends.push([idx(i + 1, j), idx(i, j + 1)]);
            }
        }
    }
    let rest: Vec<f64> = ends.iter().map(|&[a, b]| (x[b] - x[a]).length()).collect();
    let m = ends.len();
    let springs = Springs::new(n * n, ends, rest, vec![1000.0; m], vec![0.01; m]).unwrap();
    let models: Vec<Box<dyn ForceModel>> =
        vec![Box::new(Gravity { acceleration: DVec3::new(0.0, -9.81, 0.0) }), Box::new(springs)];
    let mass = 0.2 / (n * n) as f64;
    (MechanicalSystem::new(vec![mass; n * n], &[0, n - 1], models).unwrap(), State::new(x, vec![DVec3::ZERO; n * n]))
}

fn bench(c: &mut Criterion) {
    let options = IntegratorOptions { rtol: 1e-6, atol: 1e-9, ..Default::default() };
    c.bench_function("rk45_chain_100_t2_rtol1e-6", |b| {
        b.iter(|| {
            let (system, state) = chain(100);
            let mut sim = Simulation::new(Box::new(system), state, IntegratorKind::Rk45, &options, 2.0, 1).unwrap();
            sim.advance_to(2.0).unwrap();
            sim.stats().function_evaluations
        })
    });
    // The chain's first-order rate alone (spring forces, mass scaling, position rate), at a bent state.
    c.bench_function("rk45_chain_100_one_evaluation", |b| {
        let (system, mut state) = chain(100);
        for (i, x) in state.points.x.iter_mut().enumerate() {
            x.y = -0.002 * (i * i) as f64;
        }
        let mut rate = ressort_core::StateDot::zeros(100);
        b.iter(|| {
            ressort_core::System::eval(&system, &state, &mut rate);
            rate.points.dv[50]
        })
    });
    // One step from the initial state of a 64×64 grid (the set-up, not timed, builds a fresh simulation).
    for kind in IntegratorKind::ALL.into_iter().filter(|k| !k.is_adaptive()) {
        let setup = || {
            let (system, state) = grid(64);
            Simulation::new(Box::new(system), state, kind, &IntegratorOptions::default(), 1e-4, 1).unwrap()
        };
        c.bench_function(&format!("grid_64x64_one_step_{kind}"), |b| {
            b.iter_batched(setup, |mut sim| sim.step().unwrap(), BatchSize::LargeInput)
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
