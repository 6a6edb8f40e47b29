//! Rigid contact against published results and conservation laws: a bounce reaches `e² h`, a box sliding
//! at `v` stops after `v²/(2μg)`, a box on an incline holds when `tan θ < μ` and otherwise slides with
//! `g (sin θ − μ cos θ)`, a stack stands, a collision in zero gravity conserves linear and angular
//! momentum, and a fast small ball does not pass through a thin wall.

use ressort_core::collide::{Collider, ColliderShape};
use ressort_core::math::{DQuat, DVec3, Real};
use ressort_core::rigid::{BodyMotion, BodyShape, MassSpec, RigidBodies, RigidBody};
use ressort_core::{
    Bodies, BodyTopology, Family, FrameSettings, IntegratorKind, IntegratorOptions, MechanicalSystem, Simulation,
    State, World, WorldObject,
};

use crate::support::gravity;

const G: Real = 9.81;

/// A body placed with its shape frame at `position`, orientation `q`, moving at `v`.
pub(crate) struct Placed {
    pub body: RigidBody,
    pub position: DVec3,
    pub q: DQuat,
    pub v: DVec3,
    pub omega: DVec3,
}

pub(crate) fn placed(body: RigidBody, position: DVec3) -> Placed {
    Placed { body, position, q: DQuat::IDENTITY, v: DVec3::ZERO, omega: DVec3::ZERO }
}

pub(crate) fn body(shape: BodyShape, friction: Real, restitution: Real) -> RigidBody {
    let mut b = RigidBody::new(shape, MassSpec::Density(1000.0)).expect("valid shape");
    b.friction = friction;
    b.restitution = restitution;
    b
}

pub(crate) fn cube(side: Real, friction: Real) -> RigidBody {
    body(BodyShape::Box { half_extents: DVec3::splat(side / 2.0) }, friction, 0.0)
}

/// A world of `bodies` and `colliders` at `fps` × `substeps`, stepped by `kind`, under gravity or not.
pub(crate) fn world(bodies: Vec<Placed>, colliders: Vec<Collider>, kind: IntegratorKind, with_gravity: bool) -> World {
    let (fps, substeps) = (60.0, 4);
    let mut state = Bodies::default();
    for p in &bodies {
        let (x, q) = p.body.state_pose(p.position, p.q);
        let (momentum, angular) = p.body.momenta(q, p.v, p.omega);
        state.x.push(x);
        state.q.push(q);
        state.p.push(momentum);
        state.l.push(angular);
    }
    let objects = (0..bodies.len()).map(|i| {
        WorldObject::new(&format!("body{i}"), Family::RigidBody(BodyTopology { body: i, ..Default::default() }), 0..0)
    });
    let objects: Vec<_> = objects.collect();
    let models = if with_gravity { vec![gravity()] } else { vec![] };
    let system = MechanicalSystem::new(vec![], &[], models)
        .expect("valid")
        .with_bodies(RigidBodies::new(bodies.into_iter().map(|p| p.body).collect()));
    let state = State::new(vec![], vec![]).with_bodies(state);
    let dt = 1.0 / (fps * substeps as Real);
    let simulation =
        Simulation::new(Box::new(system), state, kind, &IntegratorOptions::default(), dt, 1).expect("valid");
    World::new(simulation, objects, colliders, FrameSettings { fps, substeps })
}

pub(crate) fn ground(friction: Real, restitution: Real) -> Collider {
    Collider::plane("ground", DVec3::Y, 0.0, friction, restitution)
}

pub(crate) fn frames(world: &mut World, count: usize) {
    for _ in 0..count {
        world.step_frame().expect("frame");
    }
}

pub(crate) fn position(world: &World, i: usize) -> DVec3 {
    world.body_pose(&format!("body{i}")).expect("body").0
}

pub(crate) fn velocity(world: &World, i: usize) -> DVec3 {
    world.body_velocity(&format!("body{i}")).expect("body").0
}

#[test]
fn a_ball_bounces_to_restitution_squared_times_its_drop_height() {
    for kind in [IntegratorKind::SymplecticEuler, IntegratorKind::Rk4, IntegratorKind::ImplicitEuler] {
        for e in [0.5, 0.8] {
            let (radius, drop) = (0.1, 1.0);
            let ball = body(BodyShape::Sphere { radius }, 0.0, e);
            let mut w =
                world(vec![placed(ball, DVec3::new(0.0, drop + radius, 0.0))], vec![ground(0.0, e)], kind, true);
            // Down and up once: the apex after the first bounce.
            let mut bounced = false;
            let mut apex: Real = 0.0;
            for _ in 0..120 {
                w.step_frame().expect("frame");
                let (y, vy) = (position(&w, 0).y - radius, velocity(&w, 0).y);
                bounced |= vy > 0.0;
                if bounced {
                    apex = apex.max(y);
                    if vy < 0.0 {
                        break;
                    }
                }
            }
            let expected = e * e * drop;
            // The bounce leaves from the surface at the end of the substep of impact: the flight of that
            // substep's remainder, at most e v h, is lost from the apex.
            let h = 1.0 / 240.0;
            let allowed = e * (2.0 * G * drop).sqrt() * h + 0.005 * expected;
            assert!(
                (apex - expected).abs() < allowed,
                "{kind:?}, e = {e}: apex {apex:.4} m, e²h = {expected}, allowed ±{allowed:.4}"
            );
            assert!(apex < expected + 0.005 * expected, "{kind:?}, e = {e}: a bounce may lose height, not gain it");
        }
    }
}

#[test]
fn a_sliding_box_stops_after_v_squared_over_two_mu_g() {
    for (mu, v) in [(0.5, 2.0), (0.3, 3.0)] {
        let side = 0.2;
        let mut b = placed(cube(side, mu), DVec3::new(0.0, side / 2.0, 0.0));
        b.v = DVec3::new(v, 0.0, 0.0);
        let mut w = world(vec![b], vec![ground(mu, 0.0)], IntegratorKind::SymplecticEuler, true);
        frames(&mut w, 120);
        let distance = position(&w, 0).x;
        let expected = v * v / (2.0 * mu * G);
        assert!(velocity(&w, 0).length() < 1e-3, "still moving at {}", velocity(&w, 0));
        assert!(
            (distance - expected).abs() < 0.02 * expected,
            "μ = {mu}: slid {distance:.4} m, v²/2μg = {expected:.4}"
        );
        assert!((position(&w, 0).y - side / 2.0).abs() < 2e-3, "sank or rose to y = {}", position(&w, 0).y);
    }
}

/// A cube resting on a plane tilted by `theta` about z; its displacement after `seconds`.
fn on_incline(theta: Real, mu: Real, seconds: Real) -> DVec3 {
    let side = 0.2;
    let tilt = DQuat::from_rotation_z(theta);
    let normal = tilt * DVec3::Y;
    let mut b = placed(cube(side, mu), normal * (side / 2.0));
    b.q = tilt;
    let start = b.position;
    let plane = Collider::plane("incline", normal, 0.0, mu, 0.0);
    let mut w = world(vec![b], vec![plane], IntegratorKind::SymplecticEuler, true);
    frames(&mut w, (seconds * 60.0).round() as usize);
    position(&w, 0) - start
}

#[test]
fn a_box_holds_on_an_incline_below_the_friction_angle_and_slides_above_it() {
    let held = on_incline(20f64.to_radians(), 0.5, 2.0);
    assert!(held.length() < 1e-3, "tan 20° = 0.36 < μ = 0.5, yet the box moved {:.2e} m", held.length());
    let (theta, mu, t): (Real, Real, Real) = (35f64.to_radians(), 0.3, 1.0);
    let slid = on_incline(theta, mu, t).length();
    let expected = 0.5 * G * (theta.sin() - mu * theta.cos()) * t * t;
    assert!(
        (slid - expected).abs() < 0.03 * expected,
        "slid {slid:.4} m in {t} s, ½ g (sin θ − μ cos θ) t² = {expected:.4}"
    );
}

#[test]
fn a_stack_of_ten_boxes_stands_for_ten_seconds() {
    let side = 0.2;
    let boxes = (0..10).map(|k| placed(cube(side, 0.5), DVec3::new(0.0, side * (k as Real + 0.5), 0.0))).collect();
    let mut w = world(boxes, vec![ground(0.5, 0.0)], IntegratorKind::SymplecticEuler, true);
    frames(&mut w, 600);
    for k in 0..10 {
        let p = position(&w, k);
        let drift = DVec3::new(p.x, 0.0, p.z).length();
        assert!(drift < 1e-3, "box {k} drifted {drift:.2e} m sideways");
        let sink = side * (k as Real + 0.5) - p.y;
        assert!(sink.abs() < 5e-3 * (k + 1) as Real, "box {k} is {sink:.2e} m below its place");
    }
}

#[test]
fn collisions_in_zero_gravity_conserve_linear_and_angular_momentum() {
    for kind in [IntegratorKind::SymplecticEuler, IntegratorKind::Rk4, IntegratorKind::ImplicitEuler] {
        let mut pile = Vec::new();
        for k in 0..6 {
            let shape = if k % 2 == 0 {
                BodyShape::Box { half_extents: DVec3::new(0.1, 0.15, 0.08) }
            } else {
                BodyShape::Sphere { radius: 0.12 }
            };
            let mut b = placed(body(shape, 0.4, 0.3), DVec3::new(0.25 * k as Real, 0.05 * (k % 3) as Real, 0.0));
            b.v = DVec3::new(if k % 2 == 0 { 1.5 } else { -1.5 }, 0.2 * k as Real, 0.1);
            b.omega = DVec3::new(0.5, -1.0, 2.0) * (k as Real - 2.5);
            b.q = DQuat::from_rotation_y(0.3 * k as Real);
            pile.push(b);
        }
        let mut w = world(pile, vec![], kind, false);
        let momenta = |w: &World| {
            let s = &w.state().bodies;
            let linear: DVec3 = s.p.iter().sum();
            let angular: DVec3 = (0..s.x.len()).map(|i| s.x[i].cross(s.p[i]) + s.l[i]).sum();
            (linear, angular)
        };
        let (p0, l0) = momenta(&w);
        let mut touched = 0;
        for _ in 0..30 {
            w.step_frame().expect("frame");
            touched += w.rigid_contacts().contacts().len();
        }
        assert!(touched > 0, "{kind:?}: the bodies never met");
        let (p1, l1) = momenta(&w);
        assert!((p1 - p0).length() < 1e-12 * p0.length().max(1.0), "{kind:?}: P {p0} → {p1}");
        assert!((l1 - l0).length() < 1e-10 * l0.length().max(1.0), "{kind:?}: L {l0} → {l1}");
    }
}

#[test]
fn a_fast_small_ball_does_not_pass_through_a_thin_wall() {
    for speed in [1.0, 10.0, 100.0] {
        let ball = body(BodyShape::Sphere { radius: 0.01 }, 0.0, 0.0);
        let mut b = placed(ball, DVec3::new(-1.0, 0.5, 0.0));
        b.v = DVec3::new(speed, 0.0, 0.0);
        let wall = ColliderShape::Box {
            center: DVec3::new(1.0, 0.5, 0.0),
            half_extents: DVec3::new(0.005, 1.0, 1.0),
            rotation: DQuat::IDENTITY,
        };
        let mut w = world(vec![b], vec![Collider::new("wall", wall, 0.0, 0.0)], IntegratorKind::SymplecticEuler, false);
        frames(&mut w, 240);
        let x = position(&w, 0).x;
        assert!(
            x < 1.0 - 0.005 - 0.01 + 1e-3,
            "at {speed} m/s the ball ended at x = {x} (the wall's face is at 0.995)"
        );
        assert!(x > 0.9, "at {speed} m/s the ball never reached the wall: x = {x}");
    }
    // A wall that is a fixed body stops it too.
    let ball = body(BodyShape::Sphere { radius: 0.01 }, 0.0, 0.0);
    let mut b = placed(ball, DVec3::new(-1.0, 0.5, 0.0));
    b.v = DVec3::new(100.0, 0.0, 0.0);
    let mut wall = body(BodyShape::Box { half_extents: DVec3::new(0.005, 1.0, 1.0) }, 0.0, 0.0);
    wall.motion = BodyMotion::Fixed;
    let mut w = world(vec![b, placed(wall, DVec3::new(1.0, 0.5, 0.0))], vec![], IntegratorKind::SymplecticEuler, false);
    frames(&mut w, 60);
    assert!(position(&w, 0).x < 0.985 + 1e-3, "the ball passed the fixed wall: x = {}", position(&w, 0).x);
    assert_eq!(position(&w, 1), DVec3::new(1.0, 0.5, 0.0));
}

#[test]
fn a_thin_slab_dropped_flat_rests_on_its_face() {
    // A 2 cm slab falling flat: its near and far corners lie over the same places of the ground, and the
    // near ones must carry it.
    let slab = body(BodyShape::Box { half_extents: DVec3::new(0.1, 0.01, 0.05) }, 0.4, 0.0);
    let mut b = placed(slab, DVec3::new(0.0, 0.3, 0.0));
    b.q = DQuat::from_rotation_z(0.02);
    let mut w = world(vec![b], vec![ground(0.4, 0.0)], IntegratorKind::SymplecticEuler, true);
    frames(&mut w, 120);
    let y = position(&w, 0).y;
    assert!((y - 0.01).abs() < 1e-3, "the slab's centre rests at {y} m, half its thickness is 0.01 m");
}

#[test]
fn a_bouncing_ball_reports_each_touch_and_its_impulse_then_each_parting() {
    let (radius, drop, e) = (0.1, 1.0, 0.5);
    let ball = body(BodyShape::Sphere { radius }, 0.0, e);
    let mass = ball.mass;
    let mut w = world(
        vec![placed(ball, DVec3::new(0.0, drop + radius, 0.0))],
        vec![ground(0.0, e)],
        IntegratorKind::SymplecticEuler,
        true,
    );
    let mut events = Vec::new();
    for _ in 0..120 {
        let report = w.step_frame().expect("frame");
        events.extend(report.contact_events.into_iter().map(|e| (report.frame, e)));
    }
    let (_, first) = &events[0];
    assert!(first.began && first.names == ["ground".to_string(), "body0".to_string()], "{first:?}");
    // The impact's impulse: m (1 + e) √(2 g h).
    let expected = mass * (1.0 + e) * (2.0 * G * drop).sqrt();
    assert!(
        (first.impulse - expected).abs() < 0.03 * expected,
        "impulse {:.4} N·s, m (1 + e) v = {expected:.4}",
        first.impulse
    );
    let (_, second) = &events[1];
    assert!(!second.began && second.names == first.names, "the ball leaves the ground: {second:?}");
    // It bounces again, and begins and ends alternate.
    assert!(events.len() >= 3 && events.windows(2).all(|p| p[0].1.began != p[1].1.began), "{events:?}");
}

#[test]
fn a_box_at_rest_falls_asleep_where_it_lies_and_wakes_when_another_lands_on_it() {
    let side = 0.2;
    let low = placed(cube(side, 0.5), DVec3::new(0.0, side / 2.0, 0.0));
    let high = placed(cube(side, 0.5), DVec3::new(0.0, 3.0, 0.0));
    let mut w = world(vec![low, high], vec![ground(0.5, 0.0)], IntegratorKind::SymplecticEuler, true);
    // The low box lies still from the start: asleep once half a second at rest has passed.
    frames(&mut w, 40);
    let report = w.step_frame().expect("frame");
    assert_eq!(report.bodies_asleep, 1, "the box lying on the ground sleeps, the falling one does not");
    let resting = position(&w, 0);
    frames(&mut w, 2);
    assert_eq!(position(&w, 0), resting, "a sleeping body does not move at all");
    // The high box lands in frame 44: the low one wakes as it comes within reach and carries it.
    let mut woke = false;
    for _ in 0..60 {
        woke |= w.step_frame().expect("frame").bodies_asleep == 0;
    }
    assert!(woke, "the landing woke the sleeping box");
    let top = position(&w, 1);
    assert!((top.y - 1.5 * side).abs() < 3e-3, "the second box rests on the first at y = {:.4}", top.y);
    // At rest again, both fall asleep together (one island).
    frames(&mut w, 60);
    assert_eq!(w.step_frame().expect("frame").bodies_asleep, 2);
}
