//! Free rigid bodies under every integrator, against the math: torque-free rotation conserves the angular
//! momentum exactly and the energy as each scheme promises, the intermediate-axis flip has the period of
//! Euler's equations' elliptic solution, each scheme's order shows when the step is halved, a thrown body
//! follows the projectile's parabola.

use ressort_core::math::{DQuat, DVec3, Real};
use ressort_core::rigid::{BodyShape, MassSpec, RigidBodies, RigidBody};
use ressort_core::{Bodies, IntegratorKind, IntegratorOptions, MechanicalSystem, State, System};

use crate::support::{gravity, integrator, run, G};

/// A body of mass 1 kg with principal moments 1, 2, 3 kg·m² (a box's shape; its inertia set).
fn asymmetric_body() -> RigidBody {
    let mut body = RigidBody::new(BodyShape::Box { half_extents: DVec3::new(0.5, 0.3, 0.1) }, MassSpec::Mass(1.0))
        .expect("valid box");
    body.inertia = DVec3::new(1.0, 2.0, 3.0);
    body
}

/// One body, no points; under gravity or not.
fn system(body: RigidBody, with_gravity: bool) -> MechanicalSystem {
    let models = if with_gravity { vec![gravity()] } else { vec![] };
    MechanicalSystem::new(vec![], &[], models).expect("valid").with_bodies(RigidBodies::new(vec![body]))
}

/// The state of one body at `x`, orientation `q`, moving at `v` and turning at `omega` (world frame).
fn state(body: &RigidBody, x: DVec3, q: DQuat, v: DVec3, omega: DVec3) -> State {
    let (p, l) = body.momenta(q, v, omega);
    State::new(vec![], vec![]).with_bodies(Bodies { x: vec![x], q: vec![q], p: vec![p], l: vec![l] })
}

fn spinning(body: &RigidBody) -> State {
    let q = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.7);
    state(body, DVec3::ZERO, q, DVec3::ZERO, q * DVec3::new(0.4, 3.0, 1.2))
}

fn kinetic_energy(system: &MechanicalSystem, s: &State) -> Real {
    system.energy(s).expect("mechanical").kinetic
}

const EVERY_SCHEME: [IntegratorKind; 7] = [
    IntegratorKind::ExplicitEuler,
    IntegratorKind::SymplecticEuler,
    IntegratorKind::ImplicitEuler,
    IntegratorKind::Midpoint,
    IntegratorKind::Rk4,
    IntegratorKind::Rk45,
    IntegratorKind::StepDoubling,
];

#[test]
fn every_scheme_keeps_the_angular_momentum_of_a_free_body_and_a_unit_quaternion() {
    let body = asymmetric_body();
    let sys = system(body.clone(), false);
    for kind in EVERY_SCHEME {
        let mut s = spinning(&body);
        let l0 = s.bodies.l[0];
        let mut integ = integrator(kind, &IntegratorOptions::default());
        run(integ.as_mut(), &sys, &mut s, 0.01, 300);
        let drift = (s.bodies.l[0] - l0).length() / l0.length();
        assert!(drift <= 1e-10, "{kind:?}: |ΔL|/|L| = {drift:e}");
        assert!((s.bodies.q[0].length() - 1.0).abs() < 1e-14, "{kind:?}: |q| = {}", s.bodies.q[0].length());
        assert!(s.time > 2.99, "{kind:?} advanced to {}", s.time);
    }
}

#[test]
fn symplectic_euler_conserves_a_spinning_bodys_energy_where_explicit_euler_gains() {
    let body = asymmetric_body();
    let sys = system(body.clone(), false);
    let start = spinning(&body);
    let e0 = kinetic_energy(&sys, &start);
    let energy_after = |kind: IntegratorKind| {
        let mut s = start.clone();
        let mut integ = integrator(kind, &IntegratorOptions::default());
        run(integ.as_mut(), &sys, &mut s, 0.01, 2000);
        kinetic_energy(&sys, &s)
    };
    let symplectic = energy_after(IntegratorKind::SymplecticEuler);
    assert!((symplectic - e0).abs() <= 1e-12 * e0, "symplectic Euler: E went from {e0} to {symplectic}");
    let explicit = energy_after(IntegratorKind::ExplicitEuler);
    assert!(explicit > 1.05 * e0, "explicit Euler should gain energy on free rotation: {e0} → {explicit}");
    let implicit = energy_after(IntegratorKind::ImplicitEuler);
    assert!(implicit < e0, "implicit Euler dissipates: {e0} → {implicit}");
    let rk4 = energy_after(IntegratorKind::Rk4);
    assert!((rk4 - e0).abs() <= 1e-6 * e0, "RK4: {e0} → {rk4}");
}

/// `K(k) = π / (2 AGM(1, √(1 − k²)))`, the complete elliptic integral of the first kind of modulus `k`.
fn complete_elliptic_k(k: Real) -> Real {
    let (mut a, mut b) = (1.0, (1.0 - k * k).sqrt());
    while (a - b).abs() > 1e-15 * a {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    std::f64::consts::PI / (2.0 * a)
}

#[test]
fn the_intermediate_axis_flips_with_the_period_of_the_elliptic_solution() {
    // Landau & Lifshitz §37: with I₁ < I₂ < I₃ and L² > 2E I₂, ω₂ ∝ sn(λt, k) with
    // λ = √((I₃ − I₂)(L² − 2E I₁)/(I₁I₂I₃)), k² = (I₂ − I₁)(2E I₃ − L²)/((I₃ − I₂)(L² − 2E I₁)): ω₂ changes
    // sign every 2K(k)/λ.
    let body = asymmetric_body();
    let sys = system(body.clone(), false);
    let omega_body = DVec3::new(0.05, 2.0, 0.1);
    let mut s = state(&body, DVec3::ZERO, DQuat::IDENTITY, DVec3::ZERO, omega_body);
    let i = body.inertia;
    let l2 = (i * omega_body).length_squared();
    let two_e = (i * omega_body).dot(omega_body);
    assert!(l2 > two_e * i.y, "the example must be on the L² > 2E I₂ side");
    let lambda = ((i.z - i.y) * (l2 - two_e * i.x) / (i.x * i.y * i.z)).sqrt();
    let k = ((i.y - i.x) * (two_e * i.z - l2) / ((i.z - i.y) * (l2 - two_e * i.x))).sqrt();
    let half_period = 2.0 * complete_elliptic_k(k) / lambda;

    let dt = 1e-3;
    let mut integ = integrator(IntegratorKind::Rk4, &IntegratorOptions::default());
    let omega2 = |s: &State| (s.bodies.q[0].inverse() * s.bodies.l[0]).y / i.y;
    let mut crossings = Vec::new();
    let mut before = omega2(&s);
    while crossings.len() < 3 && s.time < 100.0 {
        integ.step(&sys, &mut s, dt).expect("step");
        let now = omega2(&s);
        if before.signum() != now.signum() {
            crossings.push(s.time - dt * now / (now - before));
        }
        before = now;
    }
    assert_eq!(crossings.len(), 3, "ω₂ should change sign three times (half period {half_period:.3} s)");
    let measured = 0.5 * (crossings[2] - crossings[0]);
    assert!(
        (measured - half_period).abs() < 1e-4 * half_period,
        "flip half-period {measured:.6} s, elliptic solution {half_period:.6} s"
    );
}

/// The error at `t = 1 s` of a spinning body's orientation and angular momentum at step `dt`, against a
/// reference of RK4 at a step 64 times smaller.
fn rotation_error(kind: IntegratorKind, dt: Real, reference: &State) -> Real {
    let body = asymmetric_body();
    let sys = system(body.clone(), false);
    let mut s = spinning(&body);
    let mut integ = integrator(kind, &IntegratorOptions::default());
    run(integ.as_mut(), &sys, &mut s, dt, (1.0 / dt).round() as usize);
    State::max_abs_difference(&s, reference)
}

#[test]
fn each_scheme_has_its_order_on_a_spinning_body() {
    let body = asymmetric_body();
    let sys = system(body.clone(), false);
    let mut reference = spinning(&body);
    let mut rk4 = integrator(IntegratorKind::Rk4, &IntegratorOptions::default());
    run(rk4.as_mut(), &sys, &mut reference, 1.0 / 6400.0, 6400);
    for (kind, order, dt) in [
        (IntegratorKind::ExplicitEuler, 1.0, 1.0 / 400.0),
        (IntegratorKind::ImplicitEuler, 1.0, 1.0 / 400.0),
        (IntegratorKind::Midpoint, 2.0, 1.0 / 100.0),
        (IntegratorKind::Rk4, 4.0, 1.0 / 25.0),
    ] {
        let (coarse, fine) = (rotation_error(kind, dt, &reference), rotation_error(kind, dt / 2.0, &reference));
        let measured = (coarse / fine).log2();
        assert!((measured - order).abs() < 0.25, "{kind:?}: measured order {measured:.3}, expected {order}");
    }
    // Symplectic Euler is first order in general; torque-free, its rotation is the implicit midpoint rule.
    let (coarse, fine) = (
        rotation_error(IntegratorKind::SymplecticEuler, 1.0 / 100.0, &reference),
        rotation_error(IntegratorKind::SymplecticEuler, 1.0 / 200.0, &reference),
    );
    assert!((coarse / fine).log2() > 0.9, "symplectic Euler: measured order {:.3}", (coarse / fine).log2());
    // Dormand–Prince meets its tolerance.
    let options = IntegratorOptions { rtol: 1e-10, atol: 1e-12, ..Default::default() };
    let mut s = spinning(&body);
    let mut rk45 = integrator(IntegratorKind::Rk45, &options);
    run(rk45.as_mut(), &sys, &mut s, 0.1, 10);
    let error = State::max_abs_difference(&s, &reference);
    assert!(error < 1e-7, "rk45 at rtol 1e-10: error {error:e}");
}

#[test]
fn a_thrown_body_follows_the_parabola() {
    let body = RigidBody::new(BodyShape::Sphere { radius: 0.1 }, MassSpec::Density(500.0)).expect("valid");
    let sys = system(body.clone(), true);
    let (x0, v0) = (DVec3::new(0.0, 1.0, 0.0), DVec3::new(3.0, 4.0, -1.0));
    let exact = |t: Real| x0 + v0 * t + 0.5 * G * t * t;
    for kind in [IntegratorKind::Midpoint, IntegratorKind::Rk4, IntegratorKind::Rk45] {
        let mut s = state(&body, x0, DQuat::IDENTITY, v0, DVec3::ZERO);
        let mut integ = integrator(kind, &IntegratorOptions::default());
        run(integ.as_mut(), &sys, &mut s, 0.05, 20);
        let error = (s.bodies.x[0] - exact(s.time)).length();
        assert!(error < 1e-12, "{kind:?}: {error:e} m off the parabola at t = {}", s.time);
    }
    // First-order schemes converge to it: halving the step halves the error.
    for kind in [IntegratorKind::ExplicitEuler, IntegratorKind::SymplecticEuler, IntegratorKind::ImplicitEuler] {
        let error = |dt: Real| {
            let mut s = state(&body, x0, DQuat::IDENTITY, v0, DVec3::ZERO);
            let mut integ = integrator(kind, &IntegratorOptions::default());
            run(integ.as_mut(), &sys, &mut s, dt, (1.0 / dt).round() as usize);
            (s.bodies.x[0] - exact(1.0)).length()
        };
        let ratio = error(0.01) / error(0.005);
        assert!((ratio - 2.0).abs() < 0.05, "{kind:?}: error ratio {ratio:.3} when the step is halved");
    }
}

#[test]
fn a_fixed_body_never_moves() {
    let mut body = asymmetric_body();
    body.motion = ressort_core::rigid::BodyMotion::Fixed;
    let sys = system(body.clone(), true);
    for kind in EVERY_SCHEME {
        let mut s = state(&body, DVec3::ONE, DQuat::IDENTITY, DVec3::ZERO, DVec3::ZERO);
        let before = s.bodies.clone();
        let mut integ = integrator(kind, &IntegratorOptions::default());
        run(integ.as_mut(), &sys, &mut s, 0.01, 10);
        assert_eq!(s.bodies, before, "{kind:?}");
    }
}
