//! Measured orders of convergence on the elastic pendulum (smooth, nonlinear): the global error at
//! T = 1 s of an order-p scheme is `C Δt^p`, so halving Δt divides it by `2^p`.
//!
//! Each range of N starts where `ωΔt` is small enough for the leading error term to dominate
//! (ω ≈ 22.4 rad/s) and stops before round-off; the smallest error measured is 1e-10, well above the
//! reference's own error (~1e-13).

use ressort_core::math::Real;
use ressort_core::{IntegratorKind, IntegratorOptions};

use crate::support::{elastic_pendulum, elastic_pendulum_reference, integrator, log_log_slope, max_abs_diff, run};

/// Error at T = 1 s for `N = 2^p`, `p` in `powers`, then checks the fitted and every pairwise slope.
fn check_order(kind: IntegratorKind, powers: std::ops::RangeInclusive<u32>, expected: Real) {
    let reference = elastic_pendulum_reference();
    // Exact linear solves, so implicit Euler's error is the scheme's own; rk45 without error control.
    let options = IntegratorOptions { cg_tolerance: 1e-13, adaptive: false, ..Default::default() };
    let mut dts = Vec::new();
    let mut errors = Vec::new();
    for p in powers {
        let n = 1usize << p;
        let dt = 1.0 / n as Real;
        let (system, mut state) = elastic_pendulum();
        let mut scheme = integrator(kind, &options);
        run(scheme.as_mut(), &system, &mut state, dt, n);
        assert_eq!(state.time, 1.0, "{kind}: N steps of 1/N land on T (both exact in binary)");
        dts.push(dt);
        errors.push(max_abs_diff(&state, reference));
    }
    let fitted = log_log_slope(&dts, &errors);
    let pairwise: Vec<Real> = errors.windows(2).map(|e| (e[0] / e[1]).log2()).collect();
    let shown: Vec<String> = errors.iter().map(|e| format!("{e:.3e}")).collect();
    let report = format!("{kind}: errors [{}], pairwise orders {pairwise:.3?}, fitted {fitted:.3}", shown.join(", "));
    assert!((fitted - expected).abs() <= 0.25, "{report}: expected order {expected}");
    for order in &pairwise {
        assert!((order - expected).abs() <= 0.25, "{report}: expected order {expected}");
    }
    assert!(errors.iter().all(|e| *e > 1e-11), "{report}: errors must stay above round-off");
}

#[test]
fn reference_agrees_with_an_independent_tight_rk45_run() {
    let (system, mut state) = elastic_pendulum();
    let options = IntegratorOptions { rtol: 1e-13, atol: 1e-13, ..Default::default() };
    let mut rk45 = integrator(IntegratorKind::Rk45, &options);
    rk45.step(&system, &mut state, 1.0).expect("tight rk45 succeeds");
    let diff = max_abs_diff(&state, elastic_pendulum_reference());
    assert!(diff < 1e-10, "RK4 (Δt = 2⁻¹⁷) and rk45 (rtol 1e-13) differ by {diff:e}");
}

#[test]
fn explicit_euler_is_first_order() {
    check_order(IntegratorKind::ExplicitEuler, 12..=15, 1.0);
}

#[test]
fn implicit_euler_is_first_order() {
    check_order(IntegratorKind::ImplicitEuler, 12..=15, 1.0);
}

#[test]
fn symplectic_euler_is_first_order() {
    check_order(IntegratorKind::SymplecticEuler, 12..=15, 1.0);
}

#[test]
fn midpoint_is_second_order() {
    check_order(IntegratorKind::Midpoint, 9..=12, 2.0);
}

#[test]
fn rk4_is_fourth_order() {
    check_order(IntegratorKind::Rk4, 8..=11, 4.0);
}

#[test]
fn fixed_step_rk45_is_fifth_order() {
    check_order(IntegratorKind::Rk45, 7..=10, 5.0);
}
