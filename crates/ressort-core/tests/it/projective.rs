//! Projective dynamics (implicit Euler as local–global minimisation) against closed forms.

use ressort_core::math::{DVec3, Real};
use ressort_core::{ImplicitMethod, IntegratorKind, IntegratorOptions, MechanicalSystem, Simulation, State};

use crate::support::{gravity, springs, G};

/// A vertical chain of `n` masses `m` hanging from a pinned point, springs `k` of rest length `rest`.
fn hanging_chain(n: usize, m: Real, k: Real, rest: Real) -> (MechanicalSystem, State) {
    let x: Vec<DVec3> = (0..=n).map(|i| DVec3::new(0.0, -rest * i as Real, 0.0)).collect();
    let ends: Vec<[usize; 2]> = (0..n).map(|i| [i, i + 1]).collect();
    let s = springs(n + 1, ends, vec![rest; n], vec![k; n], vec![0.0; n]);
    let mut mass = vec![m; n + 1];
    mass[0] = 1.0; // the pinned point's mass does not matter
    let system = MechanicalSystem::new(mass, &[0], vec![gravity(), Box::new(s)]).unwrap();
    (system, State::new(x, vec![DVec3::ZERO; n + 1]))
}

fn projective(iterations: usize) -> IntegratorOptions {
    IntegratorOptions {
        implicit_method: ImplicitMethod::Projective,
        projective_iterations: iterations,
        ..Default::default()
    }
}

#[test]
fn a_hanging_chain_settles_at_the_analytic_extension() {
    // Spring s (from the top, 1-based) carries the weight of the n − s + 1 masses below it:
    // l_s = L + (n − s + 1) m g / k. The fixed point of the local–global iteration is the energy minimum.
    let (n, m, k, rest) = (10, 0.05, 200.0, 0.1);
    let (system, state) = hanging_chain(n, m, k, rest);
    let mut sim =
        Simulation::new(Box::new(system), state, IntegratorKind::ImplicitEuler, &projective(20), 1.0 / 60.0, 1)
            .unwrap();
    sim.advance_to(30.0).unwrap();
    let x = &sim.state().points.x;
    for s in 1..=n {
        let length = (x[s] - x[s - 1]).length();
        let expected = rest + (n - s + 1) as Real * m * G.length() / k;
        assert!((length - expected).abs() < 1e-6 * expected, "spring {s}: {length} m, expected {expected} m");
    }
    assert_eq!(x[0], DVec3::ZERO, "the pin holds");
}

#[test]
fn free_fall_of_a_rigid_pair_is_implicit_eulers_closed_form() {
    // No springs stretched: a rigid pair falling stays rigid, and its centre follows implicit Euler's
    // x_k = x₀ + k(k+1)/2 Δt² g exactly (gravity is the external force in y = x + h v + h² g).
    let x = vec![DVec3::new(0.0, 10.0, 0.0), DVec3::new(0.1, 10.0, 0.0)];
    let s = springs(2, vec![[0, 1]], vec![0.1], vec![500.0], vec![0.0]);
    let system = MechanicalSystem::new(vec![0.1, 0.1], &[], vec![gravity(), Box::new(s)]).unwrap();
    let dt = 0.01;
    let mut sim = Simulation::new(
        Box::new(system),
        State::new(x.clone(), vec![DVec3::ZERO; 2]),
        IntegratorKind::ImplicitEuler,
        &projective(5),
        dt,
        1,
    )
    .unwrap();
    for k in 1..=50 {
        sim.step().unwrap();
        let expected = x[0].y + (k * (k + 1)) as Real / 2.0 * dt * dt * G.y;
        assert!((sim.state().points.x[0].y - expected).abs() < 1e-9 * expected.abs(), "step {k}");
        assert!(((sim.state().points.x[1] - sim.state().points.x[0]).length() - 0.1).abs() < 1e-12);
    }
}

#[test]
fn the_local_global_iteration_converges_to_the_implicit_euler_step() {
    // A bent two-spring chain from a pin, one step: after many iterations the step satisfies backward
    // Euler's equations m (v₁ − v₀)/h = f(x₁), x₁ = x₀ + h v₁ (no gravity) to round-off; one iteration does not.
    let (k, m, rest, h) = (100.0, 0.1, 1.0, 0.02);
    let start = [DVec3::ZERO, DVec3::new(1.2, 0.1, 0.0), DVec3::new(1.5, 1.1, 0.3)];
    let residual = |iterations: usize| {
        let s = springs(3, vec![[0, 1], [1, 2]], vec![rest; 2], vec![k; 2], vec![0.0; 2]);
        let system = MechanicalSystem::new(vec![1.0, m, m], &[0], vec![Box::new(s)]).unwrap();
        let state = State::new(start.to_vec(), vec![DVec3::ZERO; 3]);
        let mut sim =
            Simulation::new(Box::new(system), state, IntegratorKind::ImplicitEuler, &projective(iterations), h, 1)
                .unwrap();
        sim.step().unwrap();
        let (x, v) = (&sim.state().points.x, &sim.state().points.v);
        let spring = |a: usize, b: usize| {
            let d = x[b] - x[a];
            k * (d.length() - rest) * d / d.length()
        };
        let forces = [spring(1, 0) + spring(1, 2), spring(2, 1)];
        let momentum = (1..3).map(|i| (m * v[i] / h - forces[i - 1]).length()).fold(0.0, Real::max);
        let position = (1..3).map(|i| (x[i] - (start[i] + h * v[i])).length()).fold(0.0, Real::max);
        (momentum, position)
    };
    let (coarse, _) = residual(1);
    let (fine, position) = residual(500);
    assert!(position < 1e-12);
    assert!(fine < 1e-8 * k, "backward Euler residual {fine} N after 500 iterations");
    assert!(coarse > 1e3 * fine, "one iteration leaves {coarse} N, 500 leave {fine} N");
}

/// One projective step of a 12 × 12 sheet (structural 1000 N/m and shear 200 N/m springs, 0.2 kg, pinned at
/// two corners) falling from flat under gravity: the objective `g(x₁)` the local–global iteration minimises,
/// `1/(2h²) ‖x − y‖²_M + Σ ½ k (|x_j − x_i| − L)²` with `y = x₀ + h² g` (it starts at rest).
fn sheet_objective(iterations: usize, rho: Real) -> Real {
    let (n, h, spacing) = (12usize, 1.0 / 60.0, 1.0 / 11.0);
    let index = |r: usize, c: usize| r * n + c;
    let x0: Vec<DVec3> =
        (0..n * n).map(|i| DVec3::new((i % n) as Real * spacing, 1.0, (i / n) as Real * spacing)).collect();
    let (mut ends, mut stiffness) = (Vec::new(), Vec::new());
    for r in 0..n {
        for c in 0..n {
            for (dr, dc, k) in [(0, 1, 1000.0), (1, 0, 1000.0), (1, 1, 200.0), (1, -1, 200.0)] {
                let (r2, c2) = (r as i64 + dr, c as i64 + dc);
                if r2 < n as i64 && (0..n as i64).contains(&c2) {
                    ends.push([index(r, c), index(r2 as usize, c2 as usize)]);
                    stiffness.push(k);
                }
            }
        }
    }
    let rest: Vec<Real> = ends.iter().map(|&[i, j]| (x0[j] - x0[i]).length()).collect();
    let count = ends.len();
    let s = springs(n * n, ends.clone(), rest.clone(), stiffness.clone(), vec![0.0; count]);
    let m = 0.2 / (n * n) as Real;
    let system = MechanicalSystem::new(vec![m; n * n], &[0, n - 1], vec![gravity(), Box::new(s)]).unwrap();
    let options = IntegratorOptions { chebyshev_rho: rho, ..projective(iterations) };
    let state = State::new(x0.clone(), vec![DVec3::ZERO; n * n]);
    let mut sim = Simulation::new(Box::new(system), state, IntegratorKind::ImplicitEuler, &options, h, 1).unwrap();
    sim.step().unwrap();
    let x = &sim.state().points.x;
    let inertia: Real =
        (0..n * n).filter(|&i| i != 0 && i != n - 1).map(|i| m * (x[i] - (x0[i] + h * h * G)).length_squared()).sum();
    let potential: Real = ends
        .iter()
        .zip(rest.iter().zip(&stiffness))
        .map(|(&[i, j], (&l, &k))| k * ((x[j] - x[i]).length() - l).powi(2))
        .sum();
    0.5 * (inertia / (h * h) + potential)
}

#[test]
fn chebyshev_acceleration_lowers_the_objective_further_and_never_raises_it() {
    // Wang 2015's extrapolation after two plain iterations; an overshoot (g rising) falls back to the plain
    // iterate, so for any ρ the objective after k iterations is no higher than after the two plain ones.
    let converged = sheet_objective(400, 0.0);
    let two_plain = sheet_objective(2, 0.0);
    let excess = |g: Real| (g - converged) / (two_plain - converged);
    // The sheet's slow modes (near-inextensible bending) contract by ≈ 0.99 an iteration, so the gain is modest.
    let plain = excess(sheet_objective(20, 0.0));
    let accelerated = excess(sheet_objective(20, 0.95));
    assert!(plain > 0.0 && accelerated >= -1e-9, "no iterate goes below the minimum: {plain}, {accelerated}");
    assert!(accelerated < 0.85 * plain, "20 iterations leave {accelerated} accelerated, {plain} plain");
    for rho in [0.3, 0.8, 0.99, 0.999] {
        for iterations in [3, 4, 5, 8, 12] {
            let e = excess(sheet_objective(iterations, rho));
            assert!((-1e-9..=1.0).contains(&e), "ρ = {rho}, {iterations} iterations: excess {e} of the two plain ones");
        }
    }
}
