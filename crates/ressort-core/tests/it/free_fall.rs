//! Free fall `ẍ = g` against the closed forms of each scheme, at every step.
//!
//! With `v_k = v₀ + kΔt g` for every scheme below, the positions are sums of the velocities used:
//! explicit Euler uses `v₀ … v_{k−1}` (`Σ j = k(k−1)/2`), implicit and symplectic Euler use `v₁ … v_k`
//! (`Σ j = k(k+1)/2`), and midpoint/RK4/RK45 integrate the linear velocity exactly (`(kΔt)²/2`).

use ressort_core::math::{DVec3, Real};
use ressort_core::{IntegratorKind, IntegratorOptions, LinearSystem, MechanicalSystem, State, System};

use crate::support::{assert_vec_rel, gravity, integrator, G};

const X0: DVec3 = DVec3::new(0.5, 10.0, -0.25);
const V0: DVec3 = DVec3::new(3.0, 2.0, -1.5);
const DT: Real = 0.01;
const STEPS: usize = 200;

/// The Baraff–Witkin path: a mechanical system with gravity only.
fn mechanical() -> MechanicalSystem {
    MechanicalSystem::new(vec![2.0], &[], vec![gravity()]).expect("valid")
}

/// The exact dense path: `U' = A U + b` with `A = [[0, I], [0, 0]]`, `b = (0, g)`.
fn linear() -> LinearSystem {
    let mut a = vec![0.0; 36];
    for r in 0..3 {
        a[r * 6 + 3 + r] = 1.0;
    }
    let b = vec![0.0, 0.0, 0.0, G.x, G.y, G.z];
    LinearSystem::new(1, a, 6, b).expect("valid")
}

/// Runs `kind` on both forms of free fall and checks `x_k = x₀ + kΔt v₀ + c(k) Δt² g` and
/// `v_k = v₀ + kΔt g` at every step, to 1e-12 relative.
fn check(kind: IntegratorKind, c: impl Fn(Real) -> Real) {
    let systems: [(&str, Box<dyn System>); 2] =
        [("mechanical", Box::new(mechanical())), ("linear", Box::new(linear()))];
    for (form, system) in systems {
        let options = IntegratorOptions { adaptive: false, ..Default::default() };
        let mut scheme = integrator(kind, &options);
        let mut state = State::new(vec![X0], vec![V0]);
        for k in 1..=STEPS {
            scheme.step(system.as_ref(), &mut state, DT).expect("step succeeds");
            let kf = k as Real;
            let x = X0 + kf * DT * V0 + c(kf) * DT * DT * G;
            let v = V0 + kf * DT * G;
            assert_vec_rel(state.points.x[0], x, 1e-12, &format!("{kind} ({form}) position at step {k}"));
            assert_vec_rel(state.points.v[0], v, 1e-12, &format!("{kind} ({form}) velocity at step {k}"));
            assert!((state.time - kf * DT).abs() <= 1e-12 * kf * DT, "{kind} ({form}) time at step {k}");
        }
    }
}

#[test]
fn explicit_euler_lags_the_parabola_by_k_minus_one() {
    check(IntegratorKind::ExplicitEuler, |k| k * (k - 1.0) / 2.0);
}

#[test]
fn implicit_euler_leads_the_parabola_by_k_plus_one() {
    check(IntegratorKind::ImplicitEuler, |k| k * (k + 1.0) / 2.0);
}

#[test]
fn symplectic_euler_uses_the_updated_velocity() {
    check(IntegratorKind::SymplecticEuler, |k| k * (k + 1.0) / 2.0);
}

#[test]
fn second_and_higher_order_schemes_are_exact_on_free_fall() {
    for kind in [IntegratorKind::Midpoint, IntegratorKind::Rk4, IntegratorKind::Rk45] {
        check(kind, |k| k * k / 2.0);
    }
}
