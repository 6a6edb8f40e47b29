//! The checks of `[[joint]]`: two sides that are rigid bodies (or the world), the fields each kind takes
//! and no others, anchors, axes, limits, the motor, the spring and the break force.

use std::collections::HashMap;

use ressort_core::rigid::JointKind;

use super::{num, Checker, Rule};
use crate::desc::{JointDesc, PinDesc, SceneDesc};

/// The name that stands for the world (a fixed frame) as one side of a joint.
pub(crate) const WORLD: &str = "world";

/// The rigid body names a joint may name: each body, and `name[k]` for each copy of a lattice.
pub(crate) fn body_names(desc: &SceneDesc) -> Vec<String> {
    let mut names = Vec::new();
    for b in &desc.rigid_body {
        match &b.array {
            Some(a) => {
                let copies = a.count.iter().map(|&n| n.max(1)).product::<i64>();
                names.extend((0..copies.min(super::rigid::MAX_ARRAY_COPIES)).map(|k| format!("{}[{k}]", b.name)));
            }
            None => names.push(b.name.clone()),
        }
    }
    names
}

impl Checker {
    pub(super) fn joints(&mut self, desc: &SceneDesc) {
        if desc.joint.is_empty() {
            return;
        }
        let bodies = body_names(desc);
        let mut seen: HashMap<&str, usize> = HashMap::new();
        for (i, joint) in desc.joint.iter().enumerate() {
            let path = format!("joint[{i}]");
            if joint.name.trim().is_empty() {
                self.error(format!("{path}.name"), "is empty; every joint needs a name");
            } else if let Some(first) = seen.insert(&joint.name, i) {
                self.error(format!("{path}.name"), format!("duplicate name {:?} (already joint[{first}])", joint.name));
            }
            self.joint_bodies(&path, joint, desc, &bodies);
            self.joint_fields(&path, joint);
        }
    }

    /// Two sides, each a rigid body or the world, not the same twice.
    fn joint_bodies(&mut self, path: &str, joint: &JointDesc, desc: &SceneDesc, bodies: &[String]) {
        let field = format!("{path}.bodies");
        if joint.bodies.len() != 2 {
            self.error(
                &field,
                format!(
                    "has {} names; a joint joins two: two rigid bodies, or one and \"{WORLD}\"",
                    joint.bodies.len()
                ),
            );
            return;
        }
        for (k, name) in joint.bodies.iter().enumerate() {
            if name == WORLD {
                continue;
            }
            let purpose = format!("joints join rigid bodies (or \"{WORLD}\")");
            if let Some(message) = not_a_body(name, desc, bodies, &purpose, true) {
                self.error(format!("{field}[{k}]"), message);
            }
        }
        if joint.bodies[0] == joint.bodies[1] {
            self.error(&field, format!("names {:?} twice; a joint joins two different sides", joint.bodies[0]));
        }
    }

    /// Every pin held on a body (cloths' `pins`, soft bodies' `fixed`) names a rigid body.
    pub(super) fn pin_bodies(&mut self, desc: &SceneDesc) {
        let pins = desc.cloth.iter().enumerate().map(|(i, c)| (format!("cloth[{i}].pins"), &c.pins));
        let fixed = desc.soft_body.iter().enumerate().map(|(i, b)| (format!("soft_body[{i}].fixed"), &b.fixed.0));
        let bodies = body_names(desc);
        for (path, pins) in pins.chain(fixed) {
            for (k, pin) in pins.iter().enumerate() {
                let PinDesc::OnBody { body, .. } = pin else { continue };
                if let Some(message) = not_a_body(body, desc, &bodies, "pins are held on rigid bodies", false) {
                    self.error(format!("{path}[{k}].body"), message);
                }
            }
        }
    }

    /// The fields of the joint's kind, each valid, and none of another kind's.
    fn joint_fields(&mut self, path: &str, joint: &JointDesc) {
        let kind = joint.kind;
        let name = kind.name();
        let takes = |fields: &[&str], field: &str| fields.contains(&field);
        let allowed: &[&str] = match kind {
            JointKind::Ball | JointKind::Fixed => &["anchor"],
            JointKind::Hinge => &["anchor", "axis", "limits", "motor"],
            JointKind::Prismatic => &["anchor", "axis", "limits"],
            JointKind::Distance => &["anchors", "limits", "length", "spring"],
        };
        let given = [
            ("anchor", joint.anchor.is_some()),
            ("anchors", joint.anchors.is_some()),
            ("axis", joint.axis.is_some()),
            ("limits", joint.limits.is_some()),
            ("motor", joint.motor.is_some()),
            ("length", joint.length.is_some()),
            ("spring", joint.spring.is_some()),
        ];
        for (field, is_given) in given {
            if is_given && !takes(allowed, field) {
                self.error(
                    format!("{path}.{field}"),
                    format!("a {name} joint takes no {field}; it takes {}", allowed.join(", ")),
                );
            }
        }
        match (kind, joint.anchor, joint.anchors) {
            (JointKind::Distance, _, Some(points)) => {
                for (k, p) in points.iter().enumerate() {
                    self.finite3(&format!("{path}.anchors[{k}]"), p, "a point [m]");
                }
            }
            (JointKind::Distance, _, None) => self.error(
                format!("{path}.anchors"),
                "is missing; a distance joint needs a point on each side: anchors = [[x, y, z], [x, y, z]]",
            ),
            (_, Some(p), _) => {
                self.finite3(&format!("{path}.anchor"), &p, "the shared point [m]");
            }
            (_, None, _) => self.error(
                format!("{path}.anchor"),
                format!("is missing; a {name} joint needs its point [m], in the world at time 0"),
            ),
        }
        if matches!(kind, JointKind::Hinge | JointKind::Prismatic) {
            match joint.axis {
                Some(a) if a.iter().all(|c| c.is_finite()) && a.iter().any(|&c| c != 0.0) => {}
                Some(_) => self.error(format!("{path}.axis"), "must be a finite direction, not zero"),
                None => self
                    .error(format!("{path}.axis"), format!("is missing; a {name} joint needs its axis, as [x, y, z]")),
            }
        }
        if let Some([lo, hi]) = joint.limits.filter(|_| takes(allowed, "limits")) {
            let lpath = format!("{path}.limits");
            let pi = std::f64::consts::PI;
            let (valid, ok) = match kind {
                JointKind::Hinge => ("angles [rad] within [-3.14159, 3.14159], the lower first", lo >= -pi && hi <= pi),
                JointKind::Distance => ("two lengths [m] >= 0, the shorter first", lo >= 0.0),
                _ => ("a travel [m] along the axis from the start, the lower first", true),
            };
            if !(lo.is_finite() && hi.is_finite() && lo <= hi && ok) {
                self.error(lpath, format!("[{}, {}] is not valid; give {valid}", num(lo), num(hi)));
            }
        }
        if let Some(m) = joint.motor.as_ref().filter(|_| takes(allowed, "motor")) {
            self.quantity(
                &format!("{path}.motor.velocity"),
                m.velocity,
                Rule::Finite,
                "the target angular velocity [rad/s]",
            );
            self.quantity(
                &format!("{path}.motor.max_torque"),
                m.max_torque,
                Rule::Positive,
                "the largest torque [N·m]",
            );
        }
        if let Some(length) = joint.length.filter(|_| takes(allowed, "length")) {
            self.quantity(&format!("{path}.length"), length, Rule::NonNegative, "the rest length [m]");
            if joint.limits.is_some() && joint.spring.is_none() {
                self.error(
                    format!("{path}.length"),
                    "a distance joint with limits and no spring is a rope, slack within them: give limits or length, \
                     or add a spring that pulls to length",
                );
            }
        }
        if let Some(s) = joint.spring.as_ref().filter(|_| takes(allowed, "spring")) {
            self.quantity(&format!("{path}.spring.stiffness"), s.stiffness, Rule::NonNegative, "the stiffness [N/m]");
            self.quantity(&format!("{path}.spring.damping"), s.damping, Rule::NonNegative, "the damping [N·s/m]");
            if s.stiffness == 0.0 && s.damping == 0.0 {
                self.error(format!("{path}.spring"), "has neither stiffness nor damping; give stiffness > 0 [N/m]");
            }
        }
        if let Some(f) = joint.break_force {
            self.quantity(&format!("{path}.break_force"), f, Rule::Positive, "the force [N] the joint breaks at");
        }
    }
}

/// Why `name` is not one of the rigid `bodies` (what else it names, or the valid names), `None` when it is
/// one; `purpose` says what takes rigid bodies, `world` whether "world" is valid too (it is not checked here).
fn not_a_body(name: &str, desc: &SceneDesc, bodies: &[String], purpose: &str, world: bool) -> Option<String> {
    if bodies.iter().any(|b| b == name) {
        return None;
    }
    let other_kind = [
        (desc.cloth.iter().any(|c| c.name == name), "a cloth"),
        (desc.soft_body.iter().any(|c| c.name == name), "a soft body"),
        (desc.collider.iter().any(|c| c.name == name), "a collider"),
        (desc.particles.iter().any(|c| c.name == name), "a particle set"),
        (desc.spring_network.iter().any(|c| c.name == name), "a spring network"),
        (desc.rigid_body.iter().any(|b| b.name == name && b.array.is_some()), "a lattice of bodies"),
    ];
    Some(match other_kind.iter().find(|(is, _)| *is) {
        Some((_, "a lattice of bodies")) => format!("{name:?} is a lattice of bodies; name one copy, as \"{name}[0]\""),
        Some((_, what)) => format!("{name:?} is {what}; {purpose}"),
        None if bodies.is_empty() && !world => {
            format!("no rigid body named {name:?}; the scene has no rigid bodies")
        }
        None => {
            let shown: Vec<&str> = bodies.iter().take(12).map(String::as_str).collect();
            let more = if bodies.len() > 12 { ", …" } else { "" };
            let world = if world { format!("\"{WORLD}\", ") } else { String::new() };
            format!("no rigid body named {name:?}; valid: {world}{}{more}", shown.join(", "))
        }
    })
}
