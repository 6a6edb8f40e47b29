//! Points and rigid bodies, both ways, against the laws of impact: a point striking a free box through its
//! centre leaves both at the inelastic collision's common speed (or, with restitution 1, the elastic one's
//! speeds), momentum conserved; a point striking off centre sets the box turning, angular momentum
//! conserved; a pinned point holds a body that falls on it.

use ressort_core::math::{DVec3, Real};
use ressort_core::rigid::{BodyShape, MassSpec, RigidBodies, RigidBody};
use ressort_core::{
    Bodies, BodyTopology, Family, FrameSettings, IntegratorKind, IntegratorOptions, MechanicalSystem, Simulation,
    State, World, WorldObject,
};

use crate::support::gravity;

/// A world of one point of `mass` at `x` moving at `v` (pinned when `pinned`), and one box at the origin.
fn point_and_box(mass: Real, x: DVec3, v: DVec3, restitution: Real, pinned: bool, with_gravity: bool) -> World {
    point_and_box_at(DVec3::ZERO, mass, (x, v), restitution, pinned, with_gravity)
}

/// [`point_and_box`] with the box at `centre`, and the ground at y = −1.
fn point_and_box_at(
    centre: DVec3,
    mass: Real,
    (x, v): (DVec3, DVec3),
    restitution: Real,
    pinned: bool,
    with_gravity: bool,
) -> World {
    let mut body =
        RigidBody::new(BodyShape::Box { half_extents: DVec3::splat(0.1) }, MassSpec::Mass(2.0)).expect("box");
    body.restitution = restitution;
    body.friction = 0.0;
    let mut bodies = Bodies::default();
    body.push_state(&mut bodies, (centre, glam::DQuat::IDENTITY), DVec3::ZERO, DVec3::ZERO);
    let pins: Vec<usize> = if pinned { vec![0] } else { vec![] };
    let models = if with_gravity { vec![gravity()] } else { vec![] };
    let system =
        MechanicalSystem::new(vec![mass], &pins, models).expect("valid").with_bodies(RigidBodies::new(vec![body]));
    let state = State::new(vec![x], vec![v]).with_bodies(bodies);
    let (fps, substeps) = (60.0, 4);
    let simulation = Simulation::new(
        Box::new(system),
        state,
        IntegratorKind::SymplecticEuler,
        &IntegratorOptions::default(),
        1.0 / (fps * substeps as Real),
        1,
    )
    .expect("valid");
    let objects = vec![
        WorldObject::new("point", Family::Particles, 0..1),
        WorldObject::new("box", Family::RigidBody(BodyTopology { body: 0, ..Default::default() }), 1..1),
    ];
    let ground = ressort_core::collide::Collider::plane("ground", DVec3::Y, -1.0, 0.5, 0.0);
    World::new(simulation, objects, vec![ground], FrameSettings { fps, substeps })
}

fn momentum(w: &World) -> DVec3 {
    let s = w.state();
    s.points.v[0] * w.simulation().system().mechanical().expect("points").masses()[0] + s.bodies.p[0]
}

#[test]
fn a_point_striking_a_free_box_leaves_both_at_the_speeds_of_the_impact_laws() {
    let (m, big_m, speed) = (0.5, 2.0, 3.0);
    for e in [0.0, 1.0] {
        let mut w = point_and_box(m, DVec3::new(-0.3, 0.0, 0.0), DVec3::new(speed, 0.0, 0.0), e, false, false);
        let p0 = momentum(&w);
        for _ in 0..10 {
            w.step_frame().expect("frame");
        }
        let v_point = w.state().points.v[0];
        let (v_box, spin) = w.body_velocity("box").expect("box");
        // Newton's impact law along the line of centres: u = (m v − e M v)/(m + M), U = (1 + e) m v/(m + M).
        let (u, big_u) = ((m - e * big_m) * speed / (m + big_m), (1.0 + e) * m * speed / (m + big_m));
        assert!((v_point.x - u).abs() < 1e-9, "e = {e}: the point leaves at {:.6}, the law says {u:.6}", v_point.x);
        assert!((v_box.x - big_u).abs() < 1e-9, "e = {e}: the box leaves at {:.6}, the law says {big_u:.6}", v_box.x);
        assert!(spin.length() < 1e-12, "a blow through the centre turned the box: {spin}");
        assert!((momentum(&w) - p0).length() < 1e-12, "momentum went from {p0} to {}", momentum(&w));
    }
}

#[test]
fn a_point_striking_off_centre_sets_the_box_turning_and_keeps_the_angular_momentum() {
    let (m, speed, offset) = (0.5, 3.0, 0.06);
    let mut w = point_and_box(m, DVec3::new(-0.3, offset, 0.0), DVec3::new(speed, 0.0, 0.0), 0.0, false, false);
    let total_l = |w: &World| {
        let s = w.state();
        s.points.x[0].cross(m * s.points.v[0]) + s.bodies.x[0].cross(s.bodies.p[0]) + s.bodies.l[0]
    };
    let (p0, l0) = (momentum(&w), total_l(&w));
    for _ in 0..10 {
        w.step_frame().expect("frame");
    }
    let (v_box, spin) = w.body_velocity("box").expect("box");
    assert!(v_box.x > 0.0 && spin.z < 0.0, "struck above its centre from the left, the box turns clockwise: {spin}");
    // The pair of impulses acts at one point: momentum is kept exactly, and angular momentum about the origin
    // but for the moment of the overlap's removal (the point and box moved apart along the normal, off the
    // line of their momenta once the box has turned): 2 % here.
    assert!((momentum(&w) - p0).length() < 1e-12, "momentum went from {p0} to {}", momentum(&w));
    let drift = (total_l(&w) - l0).length();
    assert!(drift < 0.03 * l0.length(), "angular momentum went from {l0} to {}", total_l(&w));
}

#[test]
fn a_pinned_point_holds_up_a_box_that_falls_on_it() {
    let mut w = point_and_box(0.1, DVec3::new(0.0, -0.15, 0.0), DVec3::ZERO, 0.0, true, true);
    for _ in 0..60 {
        w.step_frame().expect("frame");
    }
    let (position, _) = w.body_pose("box").expect("box");
    // Its bottom face (0.1 below its centre) on the pin at y = −0.15.
    assert!((position.y + 0.05).abs() < 1e-3, "the box rests on the pin at y = {:.4}, expected −0.05", position.y);
    assert_eq!(w.state().points.x[0], DVec3::new(0.0, -0.15, 0.0), "the pin moved");
}

#[test]
fn a_point_landing_on_a_sleeping_box_wakes_it() {
    // The box rests on the ground (y = −1) from the start and falls asleep after half a second; a point let
    // go 1.7 m above it lands at about 0.59 s.
    let centre = DVec3::new(0.0, -0.9, 0.0);
    let mut w = point_and_box_at(centre, 0.5, (DVec3::new(0.05, 0.9, 0.0), DVec3::ZERO), 0.0, false, true);
    for _ in 0..33 {
        w.step_frame().expect("frame");
    }
    assert_eq!(w.step_frame().expect("frame").bodies_asleep, 1, "the box sleeps before the point lands");
    let mut woke = false;
    for _ in 0..10 {
        woke |= w.step_frame().expect("frame").bodies_asleep == 0;
    }
    assert!(woke, "the point's landing woke the box");
    let y = w.state().points.x[0].y;
    // On the box's top, the box pressed a little into the ground by the landing (its push-out is soft).
    assert!((y + 0.8).abs() < 3e-3, "the point rests on the box's top at y = {y:.4}, expected −0.8");
}
