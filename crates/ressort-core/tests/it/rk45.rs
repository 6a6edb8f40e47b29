//! Dormand–Prince 5(4): accuracy against tolerance, its bookkeeping, and failure on a right-hand side
//! that turns non-finite.

use std::time::{Duration, Instant};

use ressort_core::math::{DVec3, Real};
use ressort_core::{IntegratorKind, IntegratorOptions, Simulation, State, StateDot, StepError, System};

use crate::support::{elastic_pendulum, elastic_pendulum_reference, integrator, max_abs_diff};

/// Runs adaptive rk45 over the elastic pendulum's T = 1 s in one call; returns the final error and the
/// report, after checking the report against the step log.
fn pendulum_run(rtol: Real, atol: Real) -> (Real, ressort_core::StepReport) {
    let (system, mut state) = elastic_pendulum();
    let options = IntegratorOptions { rtol, atol, ..Default::default() };
    let mut rk45 = integrator(IntegratorKind::Rk45, &options);
    let report = rk45.step(&system, &mut state, 1.0).expect("rk45 succeeds");
    assert_eq!(state.time, 1.0, "the last step is clipped to land on T");
    let log = rk45.step_log();
    let rejected = log.iter().filter(|e| !e.accepted).count() as u64;
    assert_eq!(report.steps_rejected, rejected, "rejections reported = rejections logged");
    assert_eq!(report.steps_accepted, log.len() as u64 - rejected, "acceptances reported = acceptances logged");
    assert!(log.iter().all(|e| e.accepted == (e.error <= 1.0)), "a step is kept exactly when its error norm ≤ 1");
    // Six new stages per try (the seventh is the next step's first, FSAL), plus F(u₀) and the one probe
    // of the starting-step selection.
    assert_eq!(report.function_evaluations, 6 * (report.steps_accepted + report.steps_rejected) + 2);
    let covered: Real = log.iter().filter(|e| e.accepted).map(|e| e.dt).sum();
    assert!((covered - 1.0).abs() < 1e-12, "accepted steps cover [0, T]: {covered}");
    (max_abs_diff(&state, elastic_pendulum_reference()), report)
}

#[test]
fn rk45_error_is_of_the_order_of_the_tolerance() {
    let (loose, loose_report) = pendulum_run(1e-6, 1e-9);
    assert!(loose < 1e-4, "rtol 1e-6: error {loose:e}");
    assert!(loose > 1e-12, "rtol 1e-6: error {loose:e} is suspiciously small");
    assert!(loose_report.steps_accepted > 10);
    // Tolerance proportionality: the local error per unit step is held at the tolerance, so 100× tighter
    // tolerances give a much smaller global error, with about 100^{1/5} ≈ 2.5× more steps.
    let (tight, tight_report) = pendulum_run(1e-8, 1e-11);
    assert!(tight < loose / 10.0, "rtol 1e-8: error {tight:e} vs {loose:e} at rtol 1e-6");
    let ratio = tight_report.steps_accepted as Real / loose_report.steps_accepted as Real;
    assert!((1.8..=3.5).contains(&ratio), "step count ratio {ratio}, expected about 100^(1/5)");
}

#[test]
fn rk45_rejects_an_oversized_first_step_and_counts_it() {
    let (system, mut state) = elastic_pendulum();
    let options = IntegratorOptions { rtol: 1e-6, atol: 1e-9, first_step: Some(0.5), ..Default::default() };
    let mut rk45 = integrator(IntegratorKind::Rk45, &options);
    let report = rk45.step(&system, &mut state, 1.0).expect("rk45 succeeds");
    let log = rk45.step_log();
    assert!(!log[0].accepted && log[0].dt == 0.5, "a 0.5 s step (ωΔt ≈ 11) must be rejected");
    assert!(report.steps_rejected >= 1);
    assert_eq!(report.steps_rejected, log.iter().filter(|e| !e.accepted).count() as u64);
    assert_eq!(report.steps_accepted, log.iter().filter(|e| e.accepted).count() as u64);
    // No starting-step probe when the first step is given: only F(u₀) besides six per try.
    assert_eq!(report.function_evaluations, 6 * (report.steps_accepted + report.steps_rejected) + 1);
    let error = max_abs_diff(&state, elastic_pendulum_reference());
    assert!(error < 1e-4, "error {error:e}");
}

/// Free motion `ẍ = 0` from x = 0 at 1 m/s, whose acceleration is NaN beyond x = 0.5 m (a model that
/// breaks down outside its domain).
struct BreaksAtHalfMetre;

impl System for BreaksAtHalfMetre {
    fn particle_count(&self) -> usize {
        1
    }

    fn eval(&self, state: &State, rate: &mut StateDot) {
        rate.points.dx[0] = state.points.v[0];
        rate.points.dv[0] = if state.points.x[0].x > 0.5 { DVec3::NAN } else { DVec3::ZERO };
    }
}

fn breaking_state() -> State {
    State::new(vec![DVec3::ZERO], vec![DVec3::X])
}

#[test]
fn rk45_reports_a_non_finite_right_hand_side_promptly() {
    let mut rk45 = integrator(IntegratorKind::Rk45, &IntegratorOptions::default());
    let mut state = breaking_state();
    let start = Instant::now();
    let result = rk45.step(&BreaksAtHalfMetre, &mut state, 1.0);
    assert!(start.elapsed() < Duration::from_secs(5), "rk45 took {:?} to give up", start.elapsed());
    match result {
        Err(StepError::NonFinite { time, at, .. }) => {
            // Trial steps shrink onto the boundary: the failure is reported where x reaches 0.5 m.
            assert!((time - 0.5).abs() < 1e-6, "reported at t = {time}, the boundary is crossed at t = 0.5");
            assert_eq!(at.particle, 0);
            assert_eq!(at.quantity, "acceleration");
        }
        other => panic!("expected StepError::NonFinite, got {other:?}"),
    }
    assert!(state.find_non_finite().is_none(), "the state is left at the last good point");
    assert!(state.points.x[0].x <= 0.5 && (state.points.x[0].x - state.time).abs() < 1e-12);
}

/// Fixed-step rk45 must not return `Ok` with a stale state when a stage is non-finite: it should report
/// `NonFinite` (or at least leave a non-finite state for `Simulation`'s check).
#[test]
fn fixed_step_rk45_does_not_return_ok_past_a_non_finite_stage() {
    for dt in [0.2, 1.0] {
        let options = IntegratorOptions { adaptive: false, ..Default::default() };
        let mut rk45 = integrator(IntegratorKind::Rk45, &options);
        let mut state = breaking_state();
        let outcome = (0..10).find_map(|_| {
            let before = state.clone();
            match rk45.step(&BreaksAtHalfMetre, &mut state, dt) {
                Ok(_) if state.particle_count() == 1 && state.find_non_finite().is_some() => Some(()),
                Ok(_) => {
                    assert_eq!(state.particle_count(), 1, "dt = {dt}: an Ok step must keep the state's layout");
                    let advanced = state.time - before.time;
                    assert!((advanced - dt).abs() < 1e-12, "dt = {dt}: an Ok step moved time by {advanced}");
                    None
                }
                Err(e) => {
                    assert!(matches!(e, StepError::NonFinite { .. }), "dt = {dt}: unexpected error {e:?}");
                    Some(())
                }
            }
        });
        assert!(outcome.is_some(), "dt = {dt}: crossing x = 0.5 m must be reported");
    }
}

/// Whatever the integrator returns, `Simulation` never hands back `Ok` with a non-finite state.
#[test]
fn simulation_reports_the_non_finite_right_hand_side_for_fixed_and_adaptive_rk45() {
    for adaptive in [true, false] {
        let options = IntegratorOptions { adaptive, ..Default::default() };
        let mut sim =
            Simulation::new(Box::new(BreaksAtHalfMetre), breaking_state(), IntegratorKind::Rk45, &options, 0.2, 1)
                .expect("valid");
        let failure = (0..10).find_map(|_| match sim.step() {
            Ok(_) => {
                assert!(sim.state().find_non_finite().is_none(), "adaptive = {adaptive}: Ok with a NaN state");
                None
            }
            Err(e) => Some(e),
        });
        match failure {
            Some(StepError::NonFinite { time, .. }) => {
                assert!(time <= 0.6 + 1e-12, "adaptive = {adaptive}: t = {time}")
            }
            other => panic!("adaptive = {adaptive}: expected StepError::NonFinite, got {other:?}"),
        }
    }
}
