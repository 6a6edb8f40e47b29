//! Implicit Euler's conjugate-gradient statistics in `StepReport`.
//!
//! With one free point the system `(M + hD + h²K) Δv = b` is a single 3×3 block, which the block-Jacobi
//! preconditioner inverts exactly: preconditioned CG lands on the solution in one iteration.

use ressort_core::math::{DVec3, Real};
use ressort_core::{IntegratorKind, IntegratorOptions, LinearSolverKind, MechanicalSystem, Simulation, State};

use crate::support::{gravity, pinned_spring, springs};

fn chain(points: usize) -> (MechanicalSystem, State) {
    let ends: Vec<[usize; 2]> = (0..points - 1).map(|i| [i, i + 1]).collect();
    let count = ends.len();
    let springs = springs(points, ends, vec![0.1; count], vec![1e4; count], vec![0.1; count]);
    let system = MechanicalSystem::new(vec![0.01; points], &[0], vec![gravity(), Box::new(springs)]).expect("valid");
    let x = (0..points).map(|i| DVec3::new(0.1 * i as Real, 0.0, 0.0)).collect();
    (system, State::new(x, vec![DVec3::ZERO; points]))
}

fn implicit(system: MechanicalSystem, state: State, options: &IntegratorOptions) -> Simulation {
    Simulation::new(Box::new(system), state, IntegratorKind::ImplicitEuler, options, 1.0 / 60.0, 1).expect("valid")
}

#[test]
fn one_free_point_takes_one_iteration_and_free_fall_reuses_its_warm_start() {
    let options = IntegratorOptions { cg_tolerance: 1e-10, linear_solver: LinearSolverKind::Cg, ..Default::default() };
    let (system, state) = pinned_spring(100.0, 1.0, 0.5, 0.1);
    let mut sim = implicit(system, state, &options);
    for step in 1..=20 {
        let report = sim.step().expect("step succeeds");
        assert_eq!(report.cg_iterations, 1, "step {step}: exact block-Jacobi preconditioner");
        assert!(report.cg_relative_residual <= 1e-10);
    }
    assert_eq!(sim.stats().cg_iterations, 20);

    // Free fall: M Δv = h m g has the same solution Δv = h g every step, so the warm start is already
    // the answer after the first step.
    let system = MechanicalSystem::new(vec![2.0], &[], vec![gravity()]).expect("valid");
    let mut sim = implicit(system, State::new(vec![DVec3::ZERO], vec![DVec3::X]), &options);
    assert_eq!(sim.step().expect("step").cg_iterations, 1);
    for step in 2..=5 {
        assert_eq!(sim.step().expect("step").cg_iterations, 0, "step {step}: warm start is the solution");
    }
}

#[test]
fn chain_reports_iterations_that_grow_with_the_tolerance() {
    let iterations = |tolerance: Real| {
        let (system, state) = chain(15);
        let mut sim = implicit(
            system,
            state,
            &IntegratorOptions { cg_tolerance: tolerance, linear_solver: LinearSolverKind::Cg, ..Default::default() },
        );
        let mut sum = 0;
        for step in 1..=10 {
            let report = sim.step().expect("step succeeds");
            assert!(report.cg_iterations > 0, "step {step}: a coupled chain needs CG iterations");
            assert!(report.cg_relative_residual <= tolerance, "step {step}: residual above the tolerance");
            sum += report.cg_iterations;
        }
        assert_eq!(sim.stats().cg_iterations, sum, "Simulation::stats sums the step reports");
        sum
    };
    let (loose, tight) = (iterations(1e-3), iterations(1e-10));
    assert!(tight > loose, "a tighter CG tolerance must cost more iterations ({tight} vs {loose})");
}

/// CG that reaches its iteration cap does not give up: the step is solved by sparse Cholesky instead, so
/// it is the direct solve's step exactly, and the iterations spent are counted. The next 30 solves go to
/// Cholesky straight away, then CG is tried again.
#[test]
fn cg_at_its_iteration_cap_falls_back_to_the_direct_solve() {
    let (system, state) = chain(15);
    let options = IntegratorOptions {
        cg_tolerance: 1e-12,
        cg_max_iterations: 2,
        linear_solver: LinearSolverKind::Cg,
        ..Default::default()
    };
    let mut capped = implicit(system, state, &options);
    let (system, state) = chain(15);
    let direct = IntegratorOptions { linear_solver: LinearSolverKind::Cholesky, ..Default::default() };
    let mut cholesky = implicit(system, state, &direct);
    for step in 0..33 {
        let report = capped.step().unwrap_or_else(|e| panic!("step {step}: {e}"));
        cholesky.step().unwrap();
        let tried = if step == 0 || step == 31 { 2 } else { 0 };
        assert_eq!(report.cg_iterations, tried, "step {step}: CG tried at the first step and after 30 direct ones");
        assert_eq!(capped.state(), cholesky.state(), "step {step}: the direct solve's step");
    }
}

/// A run resumed from a checkpoint taken while the direct solves are due continues exactly as the
/// uninterrupted run (the checkpoint carries how many are left).
#[test]
fn the_direct_solves_due_after_a_fallback_survive_a_checkpoint() {
    let options = IntegratorOptions {
        cg_tolerance: 1e-12,
        cg_max_iterations: 2,
        linear_solver: LinearSolverKind::Cg,
        ..Default::default()
    };
    let (system, state) = chain(15);
    let mut whole = implicit(system, state, &options);
    for _ in 0..10 {
        whole.step().unwrap();
    }
    let checkpoint = whole.checkpoint();
    let (system, state) = chain(15);
    let mut resumed = implicit(system, state, &options);
    resumed.restore(&checkpoint).unwrap();
    for step in 10..40 {
        let (a, b) = (whole.step().unwrap(), resumed.step().unwrap());
        assert_eq!(a.cg_iterations, b.cg_iterations, "step {step}");
        assert_eq!(whole.state(), resumed.state(), "step {step}");
    }
}
