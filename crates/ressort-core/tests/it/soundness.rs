//! A step that is not sound is not handed back as good: `Simulation::verify` (what Python's `step` and
//! `advance` and a world's every frame run) checks the energy against the system's own scale, and the state
//! after a failure is the last one verified.

use ressort_core::math::{DVec3, Real};
use ressort_core::{IntegratorKind, IntegratorOptions, MechanicalSystem, Simulation, State, StepError};

use crate::support::{gravity, springs};

/// The chain: 20 points of 10 g hanging from a pin, springs of 100 N/m at rest length 5 cm, RK4 at
/// 1/60 s. Its highest frequency is `2√(k/m) = 200 rad/s`, RK4's stable step `2√2/ω = 1.41e-2 s`.
fn chain(kind: IntegratorKind) -> Simulation {
    let n = 20;
    let ends: Vec<[usize; 2]> = (0..n - 1).map(|i| [i, i + 1]).collect();
    let m = ends.len();
    let net = springs(n, ends, vec![0.05; m], vec![100.0; m], vec![0.0; m]);
    let system = MechanicalSystem::new(vec![0.01; n], &[0], vec![gravity(), Box::new(net)]).expect("valid");
    let x = (0..n).map(|i| DVec3::new(0.0, -0.05 * i as Real, 0.0)).collect();
    let state = State::new(x, vec![DVec3::ZERO; n]);
    Simulation::new(Box::new(system), state, kind, &IntegratorOptions::default(), 1.0 / 60.0, 1).expect("valid")
}

/// The largest length / rest length of the chain's springs.
fn largest_stretch(state: &State) -> Real {
    state.points.x.windows(2).map(|w| (w[1] - w[0]).length() / 0.05).fold(0.0, Real::max)
}

/// Before, `advance(1.0)` returned with the tip above the pin and springs 4× stretched, the runaway found
/// only at t = 1.47 s (the energy limit was 1000 J per kg, 200 J for this 0.2 kg chain). The advisor warns
/// before the first step; stepping with `verify` after each step (as Python does) fails within half a second,
/// and the state left is the last verified one.
#[test]
fn rk4_beyond_its_stable_step_is_warned_about_and_stopped_early() {
    let mut sim = chain(IntegratorKind::Rk4);
    let advice = sim.stability_advice().expect("mechanical");
    let warning = advice.warning(IntegratorKind::Rk4, sim.dt()).expect("1/60 s is beyond 1.41e-2 s");
    assert!(warning.contains("rk4 is stable for dt < 1.414e-2 s") && warning.contains("2 substeps"), "{warning}");
    assert!(advice.warning(IntegratorKind::Rk4, 1e-2).is_none(), "within the stable step: no warning");
    assert!(advice.warning(IntegratorKind::ImplicitEuler, 1.0).is_none(), "implicit Euler needs none");
    let e0 = sim.energy().unwrap().total();
    let error = loop {
        if let Err(e) = sim.step().and_then(|_| sim.verify()) {
            break e;
        }
        assert!(sim.state().time < 0.5, "still running at t = {}", sim.state().time);
    };
    assert!(matches!(error, StepError::Unstable { .. }), "{error}");
    // The limit: ten times the scale (the weight of the 19 free masses over 1 m) and 100 J/kg of 0.2 kg.
    let allowed = 10.0 * 19.0 * 0.01 * 9.81 + 100.0 * 0.2;
    let left = sim.energy().unwrap().total();
    assert!(left.is_finite() && left - e0 <= allowed + 1e-9, "the verified state: {left} J from {e0} J");
    if let StepError::Unstable { energy, .. } = error {
        assert!(energy - e0 > allowed, "it failed above the limit: {energy} J");
    }
}

/// The same chain at a stable step runs two seconds, every step verified, and stays near its rest length
/// (the check does not trip on a sound run): at most twice the static stretch `19 m g / k = 0.019 m`.
#[test]
fn a_sound_run_passes_every_check() {
    let mut sim = chain(IntegratorKind::SymplecticEuler);
    let mut sim_rk4 = chain(IntegratorKind::Rk4);
    for sim in [&mut sim, &mut sim_rk4] {
        let substeps = 4; // dt = 1/240 s < 1e-2 s
        for _ in 0..120 * substeps {
            let t = sim.state().time + 1.0 / 240.0;
            sim.advance_to(t).unwrap();
            sim.verify().unwrap();
        }
        assert!(largest_stretch(sim.state()) < 1.0 + 2.0 * 19.0 * 0.01 * 9.81 / 100.0 / 0.05 + 1e-3);
    }
}

/// A state set from outside ([`Simulation::start_from`]) is the new reference of the runaway check: a
/// stretched chain released from rest is sound although its energy is far above the unstretched start.
#[test]
fn a_state_started_from_is_the_new_reference() {
    let mut sim = chain(IntegratorKind::ImplicitEuler);
    let mut state = sim.state().clone();
    for (i, x) in state.points.x.iter_mut().enumerate() {
        x.y = -0.5 * i as Real; // every spring 10× its rest length: 19 · ½ · 100 · 0.45² ≈ 192 J
    }
    sim.start_from(state).unwrap();
    for _ in 0..60 {
        sim.step().unwrap();
        sim.verify().unwrap();
    }
    assert!(sim.energy().unwrap().total() < 192.0);
}
