//! Joints against the math: a hinged rod swings with the compound pendulum's period, a chain's joints
//! drift less than 1 mm in 10 s under every integrator, limits hold, a motor reaches its speed at the
//! rate its torque allows, a prismatic slide accelerates at g sin θ, a spring joint oscillates at
//! √(k/m), a joint breaks above its force and holds below it, and joints conserve momentum.

use ressort_core::math::{DQuat, DVec3, Real};
use ressort_core::rigid::{BodyShape, JointKind, JointSpec, Motor, Spring};
use ressort_core::{IntegratorKind, World};

use crate::rigid_contact::{body, frames, placed, position, world, Placed};

const G: Real = 9.81;

fn rod(length: Real, width: Real) -> BodyShape {
    BodyShape::Box { half_extents: DVec3::new(width / 2.0, length / 2.0, width / 2.0) }
}

/// A rod of `length` hanging from a pivot at `pivot`, turned by `angle` about z.
fn hanging_rod(length: Real, width: Real, pivot: DVec3, angle: Real) -> Placed {
    let q = DQuat::from_rotation_z(angle);
    let mut p = placed(body(rod(length, width), 0.0, 0.0), pivot + q * DVec3::new(0.0, -length / 2.0, 0.0));
    p.q = q;
    p
}

fn jointed(bodies: Vec<Placed>, joints: Vec<JointSpec>, kind: IntegratorKind, gravity: bool) -> World {
    let named = joints.into_iter().enumerate().map(|(j, s)| (format!("joint{j}"), s)).collect();
    world(bodies, vec![], kind, gravity).with_joints(named).expect("valid joints")
}

fn hinge(bodies: [Option<usize>; 2], anchor: DVec3, axis: DVec3) -> JointSpec {
    JointSpec { axis, ..JointSpec::new(JointKind::Hinge, bodies, anchor) }
}

/// The angle of body `i`'s long axis from hanging straight down from `pivot`, about z [rad].
fn swing_angle(w: &World, i: usize, pivot: DVec3) -> Real {
    let d = position(w, i) - pivot;
    d.x.atan2(-d.y)
}

/// The times at which `angle` crosses zero going up, linearly interpolated between frames.
fn upward_crossings(samples: &[(Real, Real)]) -> Vec<Real> {
    samples
        .windows(2)
        .filter(|w| w[0].1 < 0.0 && w[1].1 >= 0.0)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * (-w[0].1) / (w[1].1 - w[0].1))
        .collect()
}

#[test]
fn a_hinged_rod_swings_with_the_compound_pendulum_period() {
    let (length, width, theta0): (Real, Real, Real) = (1.0, 0.05, 0.1);
    let pivot = DVec3::new(0.0, 2.0, 0.0);
    // I about the pivot = m (L² + w²)/12 + m d², d = L/2: T₀ = 2π √(I / (m g d)), with the finite-amplitude
    // series T = T₀ (1 + θ₀²/16 + 11 θ₀⁴/3072).
    let d = length / 2.0;
    let inertia = (length * length + width * width) / 12.0 + d * d;
    let t0 = 2.0 * std::f64::consts::PI * (inertia / (G * d)).sqrt();
    let expected = t0 * (1.0 + theta0 * theta0 / 16.0 + 11.0 * theta0.powi(4) / 3072.0);
    for kind in [IntegratorKind::SymplecticEuler, IntegratorKind::Rk4, IntegratorKind::Midpoint] {
        let rod = hanging_rod(length, width, pivot, theta0);
        let mut w = jointed(vec![rod], vec![hinge([None, Some(0)], pivot, DVec3::Z)], kind, true);
        let mut samples = Vec::new();
        for f in 1..=600 {
            w.step_frame().expect("frame");
            samples.push((f as Real / 60.0, swing_angle(&w, 0, pivot)));
        }
        let crossings = upward_crossings(&samples);
        assert!(crossings.len() >= 4, "{kind:?}: only {} swings in 10 s", crossings.len());
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as Real;
        assert!(
            (period - expected).abs() < 0.005 * expected,
            "{kind:?}: period {period:.5} s, compound pendulum {expected:.5} s"
        );
        // The hinge keeps the rod in its plane.
        assert!(position(&w, 0).z.abs() < 1e-6, "{kind:?}: left the plane by {:.2e} m", position(&w, 0).z);
    }
}

/// The largest distance between the two sides' anchors of any of a chain's ball joints.
fn chain_drift(w: &World, links: usize, link: Real, top: DVec3) -> Real {
    let mut worst: Real = 0.0;
    for i in 0..links {
        let (x, q) = w.body_pose(&format!("body{i}")).expect("link");
        let upper = x + q * DVec3::new(0.0, link / 2.0, 0.0);
        let lower_of_previous = if i == 0 {
            top
        } else {
            let (xp, qp) = w.body_pose(&format!("body{}", i - 1)).expect("link");
            xp + qp * DVec3::new(0.0, -link / 2.0, 0.0)
        };
        worst = worst.max((upper - lower_of_previous).length());
    }
    worst
}

/// A chain of `links` rods on ball joints, hung from `top`, held out straight at `angle` from hanging down.
fn chain(links: usize, link: Real, top: DVec3, angle: Real, kind: IntegratorKind) -> World {
    let along = DVec3::new(angle.sin(), -angle.cos(), 0.0) * link;
    let rods: Vec<Placed> = (0..links).map(|i| hanging_rod(link, 0.04, top + along * i as Real, angle)).collect();
    let joints = (0..links)
        .map(|i| {
            let anchor = top + along * i as Real;
            let first = if i == 0 { None } else { Some(i - 1) };
            JointSpec::new(JointKind::Ball, [first, Some(i)], anchor)
        })
        .collect();
    jointed(rods, joints, kind, true)
}

#[test]
fn a_swinging_chain_drifts_less_than_a_millimetre_and_keeps_its_energy_for_ten_seconds() {
    let (links, link, top) = (5, 0.3, DVec3::new(0.0, 3.0, 0.0));
    let mut w = chain(links, link, top, 60f64.to_radians(), IntegratorKind::SymplecticEuler);
    let e0 = w.energy().expect("energy").total();
    let (mut worst, mut spread): (Real, Real) = (0.0, 0.0);
    for _ in 0..600 {
        w.step_frame().expect("frame");
        worst = worst.max(chain_drift(&w, links, link, top));
        spread = spread.max((w.energy().expect("energy").total() - e0).abs());
    }
    assert!(worst < 1e-3, "the joints opened by {worst:.2e} m");
    // Symplectic Euler with joints that do no work: the energy stays within 0.2 % (it is 0.1 % here).
    assert!(spread < 2e-3 * e0, "the energy strayed {spread:.3} J from {e0:.3} J");
    // It swung: the last link's end came below the top.
    assert!(position(&w, links - 1).y < top.y - 0.3, "the chain did not fall");
}

#[test]
fn every_integrator_keeps_the_chain_together() {
    let (links, link, top) = (3, 0.3, DVec3::new(0.0, 3.0, 0.0));
    for kind in IntegratorKind::ALL {
        let mut w = chain(links, link, top, std::f64::consts::FRAC_PI_2, kind);
        let mut worst: Real = 0.0;
        for _ in 0..120 {
            w.step_frame().unwrap_or_else(|e| panic!("{kind:?}: {e}"));
            worst = worst.max(chain_drift(&w, links, link, top));
        }
        assert!(worst < 1e-3, "{kind:?}: the joints opened by {worst:.2e} m");
    }
}

#[test]
fn a_hinge_stops_at_its_limits() {
    let pivot = DVec3::new(0.0, 2.0, 0.0);
    let mut door = hanging_rod(1.0, 0.05, pivot, 0.0);
    door.omega = DVec3::new(0.0, 0.0, 6.0);
    door.v = door.omega.cross(door.position - pivot);
    let mut spec = hinge([None, Some(0)], pivot, DVec3::Z);
    spec.limits = Some([-0.4, 0.5]);
    let mut w = jointed(vec![door], vec![spec], IntegratorKind::SymplecticEuler, true);
    let (mut highest, mut lowest): (Real, Real) = (0.0, 0.0);
    for _ in 0..180 {
        w.step_frame().expect("frame");
        let angle = swing_angle(&w, 0, pivot);
        (highest, lowest) = (highest.max(angle), lowest.min(angle));
    }
    assert!((highest - 0.5).abs() < 5e-3, "swung up to {highest:.4} rad against the limit 0.5");
    assert!(lowest > -0.4 - 5e-3, "swung back to {lowest:.4} rad past the limit −0.4");
}

#[test]
fn a_motor_spins_a_wheel_up_at_its_torque_then_holds_its_speed() {
    // A disc on a hinge along its axis (z), no gravity: ω grows as τ t / I until it reaches the target.
    let disc = BodyShape::Cylinder { half_height: 0.05, radius: 0.5 };
    let mut wheel = placed(body(disc, 0.0, 0.0), DVec3::ZERO);
    wheel.q = DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2);
    let inertia = wheel.body.inertia;
    let (target, torque) = (4.0, 20.0);
    let mut spec = hinge([None, Some(0)], DVec3::ZERO, DVec3::Z);
    spec.motor = Some(Motor { velocity: target, max_torque: torque });
    let mut w = jointed(vec![wheel], vec![spec], IntegratorKind::SymplecticEuler, false);
    // The axial moment of inertia, ½ m r², the largest of a flat disc's.
    let axial = inertia.max_element();
    frames(&mut w, 30);
    let spin = w.body_velocity("body0").expect("wheel").1;
    let expected = torque * 0.5 / axial;
    assert!(expected < target, "the test needs the wheel still spinning up at 0.5 s");
    assert!((spin.z - expected).abs() < 1e-6 * expected + 1e-9, "ω = {:.6} at 0.5 s, τ t / I = {expected:.6}", spin.z);
    assert!(spin.x.abs() + spin.y.abs() < 1e-9, "turned off its axis: {spin}");
    frames(&mut w, 120);
    let spin = w.body_velocity("body0").expect("wheel").1;
    assert!((spin.z - target).abs() < 1e-9, "ω = {} at 2.5 s, the motor's target {target}", spin.z);
}

#[test]
fn a_prismatic_slide_accelerates_at_g_sin_theta_and_stops_at_its_limit() {
    let theta: Real = 30f64.to_radians();
    let axis = DVec3::new(theta.cos(), -theta.sin(), 0.0);
    let start = DVec3::new(0.0, 2.0, 0.0);
    let block = placed(body(BodyShape::Box { half_extents: DVec3::splat(0.1) }, 0.0, 0.0), start);
    let mut spec = JointSpec { axis, ..JointSpec::new(JointKind::Prismatic, [None, Some(0)], start) };
    spec.limits = Some([-0.1, 1.0]);
    let mut w = jointed(vec![block], vec![spec], IntegratorKind::SymplecticEuler, true);
    let t: Real = 0.5;
    frames(&mut w, 30);
    let travel = (position(&w, 0) - start).dot(axis);
    let expected = 0.5 * G * theta.sin() * t * t;
    assert!((travel - expected).abs() < 0.01 * expected, "slid {travel:.4} m in {t} s, ½ g sin θ t² = {expected:.4}");
    let off_line = (position(&w, 0) - start).reject_from(axis).length();
    assert!(off_line < 1e-6, "left the line by {off_line:.2e} m");
    frames(&mut w, 90);
    let travel = (position(&w, 0) - start).dot(axis);
    assert!((travel - 1.0).abs() < 2e-3, "came to rest at {travel:.4} m, the limit is 1.0 m");
    let (_, q) = w.body_pose("body0").expect("block");
    assert!(
        q.angle_between(DQuat::IDENTITY) < 1e-6,
        "the slide turned the block by {} rad",
        q.angle_between(DQuat::IDENTITY)
    );
}

#[test]
fn a_body_on_a_spring_joint_oscillates_at_the_spring_frequency_about_m_g_over_k() {
    let ball = placed(body(BodyShape::Sphere { radius: 0.1 }, 0.0, 0.0), DVec3::new(0.0, 1.0, 0.0));
    let mass = ball.body.mass;
    let k = 400.0;
    let top = DVec3::new(0.0, 2.0, 0.0);
    let mut spec = JointSpec::new(JointKind::Distance, [None, Some(0)], top);
    spec.anchors = [top, DVec3::new(0.0, 1.0, 0.0)];
    spec.spring = Some(Spring { stiffness: k, damping: 0.0 });
    let mut w = jointed(vec![ball], vec![spec], IntegratorKind::SymplecticEuler, true);
    let mut samples = Vec::new();
    let rest_y = 1.0 - mass * G / k;
    for f in 1..=300 {
        w.step_frame().expect("frame");
        samples.push((f as Real / 60.0, position(&w, 0).y - rest_y));
    }
    let crossings = upward_crossings(&samples);
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as Real;
    let expected = 2.0 * std::f64::consts::PI * (mass / k).sqrt();
    assert!((period - expected).abs() < 0.01 * expected, "period {period:.4} s, 2π √(m/k) = {expected:.4} s");
    let (lowest, highest) = samples.iter().fold((Real::MAX, Real::MIN), |(lo, hi), s| (lo.min(s.1), hi.max(s.1)));
    let amplitude = mass * G / k;
    assert!((highest - amplitude).abs() < 0.05 * amplitude, "rose {highest:.4} m above rest, expected {amplitude:.4}");
    assert!((lowest + amplitude).abs() < 0.05 * amplitude, "fell {lowest:.4} m below rest, expected −{amplitude:.4}");
}

#[test]
fn a_rope_is_slack_within_its_length_and_holds_at_it() {
    let top = DVec3::new(0.0, 3.0, 0.0);
    let ball = placed(body(BodyShape::Sphere { radius: 0.1 }, 0.0, 0.0), DVec3::new(0.0, 2.5, 0.0));
    let mut spec = JointSpec::new(JointKind::Distance, [None, Some(0)], top);
    spec.anchors = [top, DVec3::new(0.0, 2.5, 0.0)];
    spec.limits = Some([0.0, 1.0]);
    let mut w = jointed(vec![ball], vec![spec], IntegratorKind::SymplecticEuler, true);
    // Free fall while slack (0.5 m): after n substeps of h, symplectic Euler's g h² n (n + 1)/2.
    frames(&mut w, 12);
    let fallen = 2.5 - position(&w, 0).y;
    let (n, h) = (48.0, 1.0 / 240.0);
    let expected = G * h * h * n * (n + 1.0) / 2.0;
    assert!((fallen - expected).abs() < 1e-9, "fell {fallen:.6} m in 0.2 s while slack, free fall {expected:.6}");
    frames(&mut w, 168);
    let length = (position(&w, 0) - top).length();
    assert!(length < 1.0 + 1e-3, "the rope stretched to {length:.4} m");
    assert!(length > 0.99, "hanging, the rope is taut: {length:.4} m");
}

#[test]
fn a_joint_breaks_above_its_force_and_holds_below_it() {
    let top = DVec3::new(0.0, 2.0, 0.0);
    for (limit_over_weight, breaks) in [(0.5, true), (2.0, false)] {
        let ball = placed(body(BodyShape::Sphere { radius: 0.1 }, 0.0, 0.0), DVec3::new(0.0, 1.5, 0.0));
        let weight = ball.body.mass * G;
        let mut spec = JointSpec::new(JointKind::Distance, [None, Some(0)], top);
        spec.anchors = [top, DVec3::new(0.0, 1.5, 0.0)];
        spec.break_force = Some(limit_over_weight * weight);
        let mut w = jointed(vec![ball], vec![spec], IntegratorKind::SymplecticEuler, true);
        let report = w.step_frame().expect("frame");
        assert_eq!(report.broken_joints.len(), usize::from(breaks), "limit {limit_over_weight} × the weight");
        assert_eq!(w.joint_broken("joint0"), Some(breaks));
        frames(&mut w, 29);
        let fallen = 1.5 - position(&w, 0).y;
        if breaks {
            assert!(fallen > 0.5 * 0.5 * G * 0.25, "broken, the ball falls: it fell {fallen:.3} m in 0.5 s");
        } else {
            assert!(fallen.abs() < 1e-3, "held, the ball stays: it moved {fallen:.2e} m");
        }
    }
}

#[test]
fn a_weld_holds_two_bodies_as_one() {
    // Two boxes welded side by side, thrown spinning in zero gravity: they keep their relative pose.
    let cube =
        |x: Real| placed(body(BodyShape::Box { half_extents: DVec3::splat(0.1) }, 0.0, 0.0), DVec3::new(x, 0.0, 0.0));
    let (mut a, mut b) = (cube(-0.1), cube(0.1));
    let omega = DVec3::new(0.3, 2.0, 1.0);
    for p in [&mut a, &mut b] {
        p.omega = omega;
        p.v = DVec3::new(1.0, 0.5, 0.0) + omega.cross(p.position);
    }
    let spec = JointSpec::new(JointKind::Fixed, [Some(0), Some(1)], DVec3::ZERO);
    let mut w = jointed(vec![a, b], vec![spec], IntegratorKind::SymplecticEuler, false);
    frames(&mut w, 120);
    let (xa, qa) = w.body_pose("body0").expect("a");
    let (xb, qb) = w.body_pose("body1").expect("b");
    let gap = ((xb - xa).length() - 0.2).abs();
    assert!(gap < 1e-4, "the weld opened by {gap:.2e} m");
    assert!(qa.angle_between(qb) < 1e-4, "the weld twisted by {} rad", qa.angle_between(qb));
    let centre = 0.5 * (xa + xb);
    let expected = DVec3::new(2.0, 1.0, 0.0);
    assert!((centre - expected).length() < 1e-9, "the pair's centre is at {centre}, ballistically at {expected}");
}

#[test]
fn joints_conserve_linear_and_angular_momentum() {
    // Three bodies on a ball joint and a hinge, spinning and tumbling in zero gravity.
    let shapes = [
        BodyShape::Box { half_extents: DVec3::new(0.2, 0.05, 0.1) },
        BodyShape::Capsule { half_height: 0.15, radius: 0.05 },
        BodyShape::Sphere { radius: 0.1 },
    ];
    let places = [DVec3::ZERO, DVec3::new(0.4, 0.0, 0.0), DVec3::new(0.4, 0.35, 0.0)];
    let bodies: Vec<Placed> = shapes
        .into_iter()
        .zip(places)
        .enumerate()
        .map(|(k, (s, x))| {
            let mut p = placed(body(s, 0.0, 0.0), x);
            p.v = DVec3::new(0.3 * k as Real, -0.5, 1.0 - k as Real);
            p.omega = DVec3::new(1.0, -2.0, 0.5 * k as Real);
            p
        })
        .collect();
    let joints = vec![
        JointSpec::new(JointKind::Ball, [Some(0), Some(1)], DVec3::new(0.2, 0.0, 0.0)),
        hinge([Some(1), Some(2)], DVec3::new(0.4, 0.2, 0.0), DVec3::X),
    ];
    let momenta = |w: &World| {
        let s = &w.state().bodies;
        let linear: DVec3 = s.p.iter().sum();
        let angular: DVec3 = (0..s.x.len()).map(|i| s.x[i].cross(s.p[i]) + s.l[i]).sum();
        (linear, angular)
    };
    let mut w = jointed(bodies, joints, IntegratorKind::SymplecticEuler, false);
    let (p0, l0) = momenta(&w);
    frames(&mut w, 120);
    let (p1, l1) = momenta(&w);
    assert!((p1 - p0).length() < 1e-10 * p0.length().max(1.0), "P went from {p0} to {p1}");
    assert!((l1 - l0).length() < 1e-9 * l0.length().max(1.0), "L went from {l0} to {l1}");
}

#[test]
fn joined_bodies_pass_through_each_other_unless_told_to_collide() {
    // Two overlapping boxes joined at their common centre, at rest without gravity: joined, they stay put;
    // with `collide`, the contact pushes them apart against the joint until the two balance.
    let cube =
        |x: Real| placed(body(BodyShape::Box { half_extents: DVec3::splat(0.1) }, 0.0, 0.0), DVec3::new(x, 0.0, 0.0));
    for collide in [false, true] {
        let spec = JointSpec { collide, ..JointSpec::new(JointKind::Ball, [Some(0), Some(1)], DVec3::ZERO) };
        let mut w = jointed(vec![cube(-0.05), cube(0.05)], vec![spec], IntegratorKind::SymplecticEuler, false);
        frames(&mut w, 30);
        let contacts = w.rigid_contacts().contacts().len();
        if collide {
            assert!(contacts > 0, "told to collide, the boxes found no contact");
        } else {
            assert_eq!(contacts, 0, "joined boxes collided");
            let moved = (position(&w, 0) - DVec3::new(-0.05, 0.0, 0.0)).length();
            assert!(moved < 1e-12, "joined boxes at rest moved {moved:.2e} m");
        }
    }
}
