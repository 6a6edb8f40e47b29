//! A stiff hanging chain at a frame-rate step: 20 points of 10 g, springs of 1e6 N/m, Δt = 1/60 s.
//!
//! The highest frequency is about `2√(k/m) = 2e4 rad/s`, so `ω Δt ≈ 330`: far outside every explicit
//! scheme's stability region, while implicit Euler's `1/(1 + hλ)` damps it.

use ressort_core::math::{DVec3, Real};
use ressort_core::{
    IntegratorKind, IntegratorOptions, LinearSolverKind, MechanicalSystem, Simulation, State, StepError,
};

use crate::support::{gravity, springs};

const POINTS: usize = 20;
const SPACING: Real = 0.1;
const CHAIN_LENGTH: Real = SPACING * (POINTS - 1) as Real;
const MASS: Real = 0.01;
const STIFFNESS: Real = 1e6;
const DT: Real = 1.0 / 60.0;
const STEPS: usize = 120;

/// Horizontal chain at rest along x, pinned at point 0 (the origin), springs at rest length.
fn chain() -> (MechanicalSystem, State) {
    let ends: Vec<[usize; 2]> = (0..POINTS - 1).map(|i| [i, i + 1]).collect();
    let count = ends.len();
    let springs = springs(POINTS, ends, vec![SPACING; count], vec![STIFFNESS; count], vec![0.0; count]);
    let system = MechanicalSystem::new(vec![MASS; POINTS], &[0], vec![gravity(), Box::new(springs)]).expect("valid");
    let x = (0..POINTS).map(|i| DVec3::new(SPACING * i as Real, 0.0, 0.0)).collect();
    (system, State::new(x, vec![DVec3::ZERO; POINTS]))
}

/// The most potential energy gravity can release: the chain hanging straight down from the pin [J].
fn potential_drop() -> Real {
    (0..POINTS).map(|i| MASS * 9.81 * SPACING * i as Real).sum()
}

fn simulation(kind: IntegratorKind) -> Simulation {
    let (system, state) = chain();
    let options = IntegratorOptions { linear_solver: LinearSolverKind::Cg, ..Default::default() };
    Simulation::new(Box::new(system), state, kind, &options, DT, 1).expect("valid")
}

/// The linearised step (one Newton iteration) cannot see the `O((hv)²/l)` stretch a link gets when it
/// rotates by `hv/l` in one step, so some energy goes into spring strain while the chain swings (it
/// peaks near 9 J, about 5× the potential drop, where explicit Euler reaches ~1e6 J within four
/// steps) and is then damped out.
#[test]
fn implicit_euler_keeps_the_stiff_chain_bounded() {
    let mut sim = simulation(IntegratorKind::ImplicitEuler);
    let e0 = sim.energy().expect("energy").total();
    let drop = potential_drop();
    let (mut lowest_y, mut peak_energy, mut peak_kinetic, mut peak_strain): (Real, Real, Real, Real) =
        (0.0, Real::MIN, 0.0, 0.0);
    for step in 1..=STEPS {
        let report = sim.step().unwrap_or_else(|e| panic!("implicit Euler step {step} failed: {e}"));
        assert!(report.cg_iterations > 0, "step {step}: CG did no work");
        assert!(report.cg_relative_residual <= 1e-6, "step {step}: CG residual {}", report.cg_relative_residual);
        let state = sim.state();
        assert!(state.find_non_finite().is_none(), "step {step}: non-finite state");
        for (i, x) in state.points.x.iter().enumerate() {
            assert!(x.length() <= 1.1 * SPACING * i as Real + 1e-12, "step {step}: point {i} at {x}");
            lowest_y = lowest_y.min(x.y);
        }
        for w in state.points.x.windows(2) {
            peak_strain = peak_strain.max(((w[1] - w[0]).length() / SPACING - 1.0).abs());
        }
        let energy = sim.energy().expect("energy");
        peak_energy = peak_energy.max(energy.total());
        peak_kinetic = peak_kinetic.max(energy.kinetic);
        if step > STEPS / 2 {
            assert!(energy.total() < e0, "step {step}: energy {} J should be below the initial {e0} J", energy.total());
        }
    }
    assert!(peak_energy <= e0 + 6.0 * drop, "energy peaked at {peak_energy} J (initial {e0} J)");
    assert!(peak_kinetic <= drop, "kinetic energy {peak_kinetic} J exceeds what gravity can supply ({drop} J)");
    assert!(peak_strain < 0.1, "links stretched by up to {:.1} %", 100.0 * peak_strain);
    assert!(lowest_y < -0.5 * CHAIN_LENGTH, "the chain should have swung down (lowest y = {lowest_y})");
    assert!((sim.state().time - STEPS as Real * DT).abs() < 1e-9);
    assert!(sim.stats().cg_iterations >= STEPS as u64);
}

#[test]
fn explicit_euler_on_the_stiff_chain_fails_with_advice() {
    let mut sim = simulation(IntegratorKind::ExplicitEuler);
    let mut failure = None;
    for step in 1..=STEPS {
        match sim.step() {
            Ok(_) => assert!(sim.state().find_non_finite().is_none(), "step {step} returned Ok with a NaN state"),
            Err(e) => {
                failure = Some((step, e));
                break;
            }
        }
    }
    let (step, error) = failure.expect("explicit Euler must fail on the stiff chain within the run");
    assert!(
        matches!(error, StepError::Unstable { .. } | StepError::NonFinite { .. } | StepError::Runaway { .. }),
        "step {step}: unexpected error {error:?}"
    );
    let message = error.to_string();
    assert!(message.contains("implicit_euler"), "advice should name implicit_euler: {message}");
    assert!(message.contains("dt ≤"), "advice should suggest a step: {message}");
}

/// Symplectic Euler is stable while `ω_max Δt < 2`. For the chain pinned at one end the axial stiffness
/// is the fixed–free Laplacian with eigenvalues `(k/m)(2 − 2cos θⱼ)`, `θⱼ = (2j − 1)π/(2N + 1)`, `N = 19`
/// free points, so `ω_max = 2√(k/m) cos(π/39)`. The advice's Gershgorin bound `2√(k/m)` must lie above
/// it, and the threshold is sharp: 5 % below it runs, 5 % above it blows up.
#[test]
fn symplectic_euler_threshold_matches_the_chain_spectrum() {
    let omega_max = 2.0 * (STIFFNESS / MASS).sqrt() * (std::f64::consts::PI / 39.0).cos();
    let advice = simulation(IntegratorKind::SymplecticEuler).stability_advice().expect("mechanical");
    assert!(advice.omega_max >= omega_max, "Gershgorin bound {} below the true {omega_max}", advice.omega_max);
    assert!((advice.omega_max - 2.0 * (STIFFNESS / MASS).sqrt()).abs() <= 1e-9 * advice.omega_max);
    let limit = 2.0 / omega_max;
    let advised = advice.max_stable_dt(IntegratorKind::SymplecticEuler).expect("defined");
    assert!(advised <= limit, "advised step {advised} above the true limit {limit}");
    let steps = 3000;
    let run = |dt: Real| {
        let (system, state) = chain();
        let mut sim =
            Simulation::new(Box::new(system), state, IntegratorKind::SymplecticEuler, &Default::default(), dt, 1)
                .expect("valid");
        let e0 = sim.energy().expect("energy").total();
        for step in 1..=steps {
            if let Err(e) = sim.step() {
                return Err((step, e));
            }
        }
        Ok((e0, sim.energy().expect("energy").total()))
    };
    let (e0, e) = run(0.95 * limit).expect("symplectic Euler must run 5 % below its limit");
    let drop = potential_drop();
    assert!((e - e0).abs() <= 0.01 * drop, "below the limit the energy should be nearly conserved: {e0} -> {e} J");
    match run(1.05 * limit) {
        Err((_, StepError::Unstable { .. } | StepError::NonFinite { .. })) => {}
        other => panic!("5 % above the limit symplectic Euler must blow up, got {other:?}"),
    }
}
