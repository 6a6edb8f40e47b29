//! Step doubling around explicit Euler on a stiff transient followed by smooth motion: a thrown dumbbell
//! (two 1 kg points, spring k = 1e4 N/m critically damped) released stretched by 50 %. The spring
//! relaxes within ~0.05 s (`ω₀ = √(k/μ) ≈ 141 rad/s`, reduced mass `μ = m/2`), then the rigid dumbbell
//! is in free flight.
//!
//! For explicit Euler, one step of `h` against two of `h/2` differs by the local error `h²/4 · ü`:
//! halving `h` divides the estimate by 4. In free flight `ẍ = g` exactly, so the estimate is exactly
//! `h² |g| / 4` (positions; the velocities agree).

use ressort_core::math::{DVec3, Real};
use ressort_core::{IntegratorKind, IntegratorOptions, MechanicalSystem, Simulation, State};

use crate::support::{gravity, springs, G};

const MASS: Real = 1.0;
const STIFFNESS: Real = 1e4;
const V0: DVec3 = DVec3::new(2.0, 3.0, 0.0);
const T_END: Real = 0.5;

fn thrown_dumbbell(options: &IntegratorOptions) -> Simulation {
    let critical = 2.0 * (STIFFNESS * MASS / 2.0).sqrt();
    let spring = springs(2, vec![[0, 1]], vec![1.0], vec![STIFFNESS], vec![critical]);
    let system = MechanicalSystem::new(vec![MASS; 2], &[], vec![gravity(), Box::new(spring)]).expect("valid");
    let state = State::new(vec![DVec3::ZERO, DVec3::new(1.5, 0.0, 0.0)], vec![V0; 2]);
    Simulation::new(Box::new(system), state, IntegratorKind::StepDoubling, options, 1.0 / 60.0, 1).expect("valid")
}

#[test]
fn step_doubling_halves_through_the_transient_and_doubles_after() {
    let options = IntegratorOptions { first_step: Some(1.0 / 60.0), ..Default::default() };
    let (e_max, e_min) = (options.e_max, options.e_min_for(1));
    let mut sim = thrown_dumbbell(&options);
    let report = sim.advance_to(T_END).expect("step doubling succeeds");
    let log = sim.step_log().to_vec();

    // Transient: rejections at t = 0, each retry at exactly half the step, the estimate dropping by 4.
    let first_accept = log.iter().position(|e| e.accepted).expect("some step is accepted");
    assert!(first_accept >= 5, "the stiff start should force several halvings, got {first_accept}");
    for pair in log[..=first_accept].windows(2) {
        assert!(!pair[0].accepted && pair[0].error > e_max && pair[0].time == 0.0);
        assert_eq!(pair[1].dt, pair[0].dt / 2.0, "a rejected step is retried at half the size");
    }
    for pair in log[first_accept - 4..=first_accept].windows(2) {
        let ratio = pair[0].error / pair[1].error;
        assert!((ratio - 4.0).abs() < 0.2, "local error of Euler ∝ h²: halving divides it by {ratio}, not 4");
    }
    let smallest = log[first_accept].dt;

    // Recovery: accepted steps whose estimate fell below e_min are followed by a step twice as large.
    let doublings = log
        .windows(2)
        .filter(|p| p[0].accepted && p[0].error < e_min && p[1].dt == 2.0 * p[0].dt && p[1].time > p[0].time)
        .count();
    assert!(doublings >= 7, "expected the step to double back up after the transient, saw {doublings} doublings");
    let largest = log.iter().map(|e| e.dt).fold(0.0, Real::max);
    assert!(largest >= 128.0 * smallest, "step grew only from {smallest:e} to {largest:e} s");

    // Free flight: nothing rejected, the estimate is h²|g|/4 and the step sits in the band where that
    // lies between e_min and e_max.
    let g = G.length();
    let flight: Vec<_> = log.iter().filter(|e| e.time > 0.2).collect();
    assert!(flight.len() > 10);
    for e in &flight {
        assert!(e.accepted, "rejection in free flight at t = {}", e.time);
        let predicted = e.dt * e.dt * g / 4.0;
        assert!(
            (e.error - predicted).abs() <= 1e-3 * predicted,
            "t = {}: estimate {:e}, h²g/4 = {predicted:e}",
            e.time,
            e.error
        );
    }
    let cruise = flight[flight.len() / 2].dt;
    assert!(cruise * cruise * g / 4.0 <= e_max && cruise * cruise * g / 4.0 >= e_min, "cruise step {cruise:e}");
    assert!(cruise >= 2.0 * (e_min / g).sqrt() && cruise <= 2.0 * (e_max / g).sqrt());

    // The report matches the log: explicit Euler costs 3 evaluations per try (one h, two h/2).
    let rejected = log.iter().filter(|e| !e.accepted).count() as u64;
    assert_eq!(report.steps_rejected, rejected);
    assert_eq!(report.steps_accepted, log.len() as u64 - rejected);
    assert_eq!(report.function_evaluations, 3 * log.len() as u64);

    // Internal forces cancel in pairs: total momentum follows p₀ + (Σm) g t.
    let state = sim.state();
    assert!((state.time - T_END).abs() < 1e-12);
    let momentum = MASS * (state.points.v[0] + state.points.v[1]);
    let expected = 2.0 * MASS * (V0 + G * T_END);
    assert!((momentum - expected).length() <= 1e-10 * expected.length(), "momentum {momentum}, expected {expected}");
}

/// On free fall the estimate `h²|g|/4` is the same every step, so with `h = 2⁻⁸ s` (estimate 3.7e-5, between
/// e_min and e_max) every step is accepted at that size. Keeping the two half steps makes the result
/// explicit Euler at `h/2`: `x_k = x₀ + k(h/2) v₀ + k(k−1)/2 (h/2)² g` after `k = 2n` half steps.
#[test]
fn step_doubling_keeps_the_two_half_steps() {
    let h = 1.0 / 256.0;
    let n = 100;
    let options = IntegratorOptions { first_step: Some(h), ..Default::default() };
    let system = MechanicalSystem::new(vec![1.0], &[], vec![gravity()]).expect("valid");
    let x0 = DVec3::new(0.0, 5.0, 1.0);
    let state = State::new(vec![x0], vec![V0]);
    let mut sim =
        Simulation::new(Box::new(system), state, IntegratorKind::StepDoubling, &options, h, 1).expect("valid");
    sim.advance_to(n as Real * h).expect("step doubling succeeds");
    let log = sim.step_log();
    assert_eq!(log.len(), n);
    assert!(log.iter().all(|e| e.accepted && e.dt == h));
    let k = (2 * n) as Real;
    let half = h / 2.0;
    let x = x0 + k * half * V0 + k * (k - 1.0) / 2.0 * half * half * G;
    crate::support::assert_vec_rel(sim.state().points.x[0], x, 1e-12, "position after step doubling");
    crate::support::assert_vec_rel(sim.state().points.v[0], V0 + k * half * G, 1e-12, "velocity");
}
