//! Energy behaviour of the Euler family on a 1D spring, and explicit Euler's stability threshold with
//! damping.
//!
//! The spring runs along x from a pin at the origin, so with `x` the extension the motion is exactly
//! `m ẍ = −k x − μ ẋ` (the free point never crosses the pin). With `ω² = k/m` and `h = Δt`, in the
//! energy norm `E = ½ m v² + ½ k x²`:
//! * explicit Euler multiplies `E` by `|1 + iωh|² = 1 + ω²h²` every step,
//! * implicit Euler divides it by `|1 − iωh|² = 1 + ω²h²` every step.

use ressort_core::math::Real;
use ressort_core::{IntegratorKind, IntegratorOptions, Simulation, State, System};

use crate::support::{integrator, pinned_spring};

const K: Real = 100.0;
const M: Real = 1.0;
const OMEGA: Real = 10.0;
const DT: Real = 1e-3;
const AMPLITUDE: Real = 0.1;

fn energy(system: &dyn System, state: &State) -> Real {
    system.energy(state).expect("mechanical systems have an energy").total()
}

/// Step index closest to the end of period `p`.
fn period_end(p: usize) -> usize {
    (p as Real * 2.0 * std::f64::consts::PI / (OMEGA * DT)).round() as usize
}

/// Runs `kind` through `Simulation` for `periods` periods and checks, at every period end, that the
/// energy moved monotonically and equals `E₀ · factor^n` (`n` steps so far) to 1e-9 relative.
fn check_energy_per_period(kind: IntegratorKind, factor: Real, periods: usize) {
    let (system, state) = pinned_spring(K, M, 0.0, AMPLITUDE);
    let options = IntegratorOptions { cg_tolerance: 1e-12, ..Default::default() };
    let mut sim = Simulation::new(Box::new(system), state, kind, &options, DT, 1).expect("valid");
    sim.set_check_energy(false);
    let e0 = sim.energy().expect("energy").total();
    assert!((e0 - 0.5 * K * AMPLITUDE * AMPLITUDE).abs() < 1e-12);
    let (mut steps, mut previous) = (0, e0);
    for p in 1..=periods {
        while steps < period_end(p) {
            sim.step().expect("step succeeds");
            steps += 1;
        }
        let e = sim.energy().expect("energy").total();
        let expected = e0 * factor.powi(steps as i32);
        assert!((e - expected).abs() <= 1e-9 * expected, "{kind}: E after {p} periods = {e}, closed form {expected}");
        if factor > 1.0 {
            assert!(e > previous, "{kind}: energy must grow every period (period {p}: {previous} -> {e})");
        } else {
            assert!(e < previous, "{kind}: energy must decay every period (period {p}: {previous} -> {e})");
        }
        previous = e;
    }
}

#[test]
fn explicit_euler_gains_energy_every_period() {
    check_energy_per_period(IntegratorKind::ExplicitEuler, 1.0 + (OMEGA * DT).powi(2), 8);
}

#[test]
fn implicit_euler_loses_energy_every_period() {
    check_energy_per_period(IntegratorKind::ImplicitEuler, 1.0 / (1.0 + (OMEGA * DT).powi(2)), 8);
}

/// Symplectic Euler (`v ← v − hω²x`, then `x ← x + hv`) conserves the modified energy
/// `Ẽ = E − ½ h k x v` exactly. Since `k|x v| ≤ ω E`, `|E − Ẽ| ≤ (ωh/2) E`: the energy error stays
/// below `ωh/2` relative for all time. `ωh = 0.01` keeps it under 0.5 %, inside the 1 % asked for.
#[test]
fn symplectic_euler_energy_stays_bounded_for_ten_thousand_periods() {
    let (system, mut state) = pinned_spring(K, M, 0.0, AMPLITUDE);
    let e0 = energy(&system, &state);
    let mut scheme = integrator(IntegratorKind::SymplecticEuler, &IntegratorOptions::default());
    let steps = period_end(10_000);
    let (mut worst_energy, mut worst_modified): (Real, Real) = (0.0, 0.0);
    for _ in 0..steps {
        scheme.step(&system, &mut state, DT).expect("step succeeds");
        let e = energy(&system, &state);
        let (x, v) = (state.points.x[1].x - 1.0, state.points.v[1].x);
        let modified = e - 0.5 * DT * K * x * v;
        worst_energy = worst_energy.max((e / e0 - 1.0).abs());
        worst_modified = worst_modified.max((modified / e0 - 1.0).abs());
    }
    assert!(worst_energy < 0.01, "energy error reached {worst_energy:e} (bound ωΔt/2 = {:e})", OMEGA * DT / 2.0);
    assert!(worst_energy <= 1.01 * OMEGA * DT / 2.0, "energy error {worst_energy:e} above the bound ωΔt/2");
    assert!(worst_modified < 1e-8, "modified energy drifted by {worst_modified:e} relative");
}

/// `(I + hA)^n` for `A = [[0, 1], [−k/m, −μ/m]]`: the exact discrete solution of explicit Euler.
fn euler_power(h: Real, k: Real, m: Real, mu: Real, mut n: usize) -> [[Real; 2]; 2] {
    let mul = |a: [[Real; 2]; 2], b: [[Real; 2]; 2]| {
        let e = |r: usize, c: usize| a[r][0] * b[0][c] + a[r][1] * b[1][c];
        [[e(0, 0), e(0, 1)], [e(1, 0), e(1, 1)]]
    };
    let mut base = [[1.0, h], [-h * k / m, 1.0 - h * mu / m]];
    let mut result = [[1.0, 0.0], [0.0, 1.0]];
    while n > 0 {
        if n & 1 == 1 {
            result = mul(result, base);
        }
        base = mul(base, base);
        n >>= 1;
    }
    result
}

/// Explicit Euler on `m ẍ = −k x − μ ẋ` for `steps` steps of `h`: returns `E_n / E_0` after checking the
/// state against `(I + hA)^n U₀`.
fn damped_energy_ratio(mu: Real, h: Real, steps: usize, stretch: Real) -> Real {
    let (system, mut state) = pinned_spring(K, M, mu, stretch);
    let e0 = energy(&system, &state);
    let mut scheme = integrator(IntegratorKind::ExplicitEuler, &IntegratorOptions::default());
    for _ in 0..steps {
        scheme.step(&system, &mut state, h).expect("step succeeds");
    }
    let p = euler_power(h, K, M, mu, steps);
    let (x, v) = (state.points.x[1].x - 1.0, state.points.v[1].x);
    let (x_exact, v_exact) = (stretch * p[0][0], stretch * p[1][0]);
    let err = (x - x_exact).abs() + (v - v_exact).abs() / OMEGA;
    let size = x_exact.abs() + v_exact.abs() / OMEGA;
    // The point sits near x = 1 m, so positions carry an absolute round-off of ~1e-16 m per step.
    assert!(err <= 1e-8 * size + 1e-14, "(x, v) = ({x}, {v}), closed form ({x_exact}, {v_exact})");
    energy(&system, &state) / e0
}

/// Underdamped (`γ = μ/2m < ω₀`): `λ = −γ ± iω_d` and `|1 + hλ|² = 1 − 2hγ + h²ω₀²`, below 1 exactly
/// when `h < 2γ/ω₀² = μ/k`.
#[test]
fn explicit_euler_damped_threshold_underdamped() {
    let mu = 2.0;
    let (gamma, omega0) = (mu / (2.0 * M), (K / M).sqrt());
    assert!(gamma < omega0);
    let h_star = mu / K;
    let modulus_sq = |h: Real| 1.0 - 2.0 * h * gamma + h * h * omega0 * omega0;
    assert!(modulus_sq(0.9 * h_star) < 1.0 && modulus_sq(1.1 * h_star) > 1.0);
    let steps = 2000;
    let below = damped_energy_ratio(mu, 0.9 * h_star, steps, 1e-3);
    let above = damped_energy_ratio(mu, 1.1 * h_star, steps, 1e-3);
    assert!(below < 1e-2, "Δt = 0.9 h*: energy ratio after {steps} steps {below:e} should decay");
    assert!(above > 1e2, "Δt = 1.1 h*: energy ratio after {steps} steps {above:e} should grow");
}

/// Overdamped (`γ > ω₀`): real `λ± = −γ ± √(γ² − ω₀²)`; the fast one sets `|1 + hλ₋| < 1`, i.e.
/// `h < 2/(γ + √(γ² − ω₀²))`.
#[test]
fn explicit_euler_damped_threshold_overdamped() {
    let mu = 30.0;
    let (gamma, omega0) = (mu / (2.0 * M), (K / M).sqrt());
    assert!(gamma > omega0);
    let root = (gamma * gamma - omega0 * omega0).sqrt();
    let h_star = 2.0 / (gamma + root);
    let growth = |h: Real| (1.0 - h * (gamma + root)).abs().max((1.0 - h * (gamma - root)).abs());
    assert!(growth(0.9 * h_star) < 1.0 && growth(1.1 * h_star) > 1.0);
    let steps = 40;
    let below = damped_energy_ratio(mu, 0.9 * h_star, steps, 1e-5);
    let above = damped_energy_ratio(mu, 1.1 * h_star, steps, 1e-5);
    assert!(below < 1e-2, "Δt = 0.9 h*: energy ratio after {steps} steps {below:e} should decay");
    assert!(above > 1e2, "Δt = 1.1 h*: energy ratio after {steps} steps {above:e} should grow");
}
