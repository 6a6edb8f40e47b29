//! Bitwise determinism across thread counts on a network large enough for the parallel paths
//! (more than 4096 springs, more than 2048 rows in CG).

use ressort_core::math::{DVec3, Real};
use ressort_core::{IntegratorKind, IntegratorOptions, MechanicalSystem, Simulation, State};

use crate::support::{gravity, springs};

const N: usize = 60;

/// A 60×60 cloth in the x–z plane: structural and shear springs at rest, top corners pinned, gravity.
fn cloth() -> (MechanicalSystem, State, usize) {
    let idx = |i: usize, j: usize| j * N + i;
    let h = 1.0 / (N - 1) as Real;
    let x: Vec<DVec3> = (0..N * N).map(|k| DVec3::new((k % N) as Real * h, 1.0, (k / N) as Real * h)).collect();
    let mut ends = Vec::new();
    for j in 0..N {
        for i in 0..N {
            if i + 1 < N {
                ends.push([idx(i, j), idx(i + 1, j)]);
            }
            if j + 1 < N {
                ends.push([idx(i, j), idx(i, j + 1)]);
            }
            if i + 1 < N && j + 1 < N {
                ends.push([idx(i, j), idx(i + 1, j + 1)]);
                ends.push([idx(i + 1, j), idx(i, j + 1)]);
            }
        }
    }
    let rest: Vec<Real> = ends.iter().map(|&[a, b]| (x[b] - x[a]).length()).collect();
    let count = ends.len();
    let springs = springs(N * N, ends, rest, vec![100.0; count], vec![0.01; count]);
    let system =
        MechanicalSystem::new(vec![0.01; N * N], &[idx(0, 0), idx(N - 1, 0)], vec![gravity(), Box::new(springs)])
            .expect("valid");
    (system, State::new(x, vec![DVec3::ZERO; N * N]), count)
}

fn final_state(kind: IntegratorKind, dt: Real, steps: usize, threads: usize) -> State {
    let (system, state, _) = cloth();
    let mut sim =
        Simulation::new(Box::new(system), state, kind, &IntegratorOptions::default(), dt, threads).expect("valid");
    for step in 1..=steps {
        sim.step().unwrap_or_else(|e| panic!("{kind}, {threads} threads, step {step}: {e}"));
    }
    sim.state().clone()
}

fn check(kind: IntegratorKind, dt: Real, steps: usize) {
    let (_, initial, springs) = cloth();
    assert!(springs > 4096, "{springs} springs do not reach the parallel path");
    let serial = final_state(kind, dt, steps, 1);
    assert!(serial.find_non_finite().is_none());
    assert_ne!(serial.state_hash(), initial.state_hash(), "{kind}: the cloth should have moved");
    let mean_y = |s: &State| s.points.x.iter().map(|x| x.y).sum::<Real>() / s.particle_count() as Real;
    assert!(mean_y(&serial) < mean_y(&initial), "{kind}: gravity should pull the cloth down");
    for threads in [2, 3] {
        let parallel = final_state(kind, dt, steps, threads);
        assert_eq!(
            parallel.state_hash(),
            serial.state_hash(),
            "{kind}: {threads} threads differ from 1 thread by up to {:e}",
            crate::support::max_abs_diff(&parallel, &serial)
        );
    }
}

#[test]
fn rk4_is_bitwise_identical_at_any_thread_count() {
    check(IntegratorKind::Rk4, 1e-3, 5);
}

#[test]
fn implicit_euler_is_bitwise_identical_at_any_thread_count() {
    check(IntegratorKind::ImplicitEuler, 1.0 / 60.0, 3);
}
