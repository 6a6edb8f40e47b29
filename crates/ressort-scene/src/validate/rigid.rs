//! The checks of `[[rigid_body]]`: shape sizes, mass, a unit orientation, the material, the lattice.

use super::{num, Checker, Rule};
use crate::desc::{BodyShapeDesc, RigidBodyDesc};

/// Most copies one `array` may make.
pub(super) const MAX_ARRAY_COPIES: i64 = 1_000_000;

/// How far from 1 the length of an `orientation` may be (the engine normalises what it is given).
const UNIT_TOLERANCE: f64 = 1e-6;

impl Checker {
    pub(super) fn rigid_body(&mut self, path: &str, b: &RigidBodyDesc) {
        let shape = format!("{path}.shape");
        let size = |c: &mut Self, field: &str, v: f64, what: &str| {
            c.quantity(&format!("{shape}.{field}"), v, Rule::Positive, what);
        };
        match &b.shape {
            BodyShapeDesc::Sphere(s) => size(self, "sphere.radius", s.radius, "the radius [m]"),
            BodyShapeDesc::Box(s) => {
                for (k, &edge) in s.size.iter().enumerate() {
                    size(self, &format!("box.size[{k}]"), edge, "an edge length [m]");
                }
            }
            BodyShapeDesc::Capsule(r) | BodyShapeDesc::Cylinder(r) | BodyShapeDesc::Cone(r) => {
                let kind = match b.shape {
                    BodyShapeDesc::Capsule(_) => "capsule",
                    BodyShapeDesc::Cylinder(_) => "cylinder",
                    _ => "cone",
                };
                size(self, &format!("{kind}.radius"), r.radius, "the radius [m]");
                size(self, &format!("{kind}.height"), r.height, "the height [m] (a capsule of height 0 is a sphere)");
            }
            BodyShapeDesc::Convex(c) => {
                if c.file.trim().is_empty() {
                    self.error(format!("{shape}.convex.file"), "is empty; give an OBJ file, relative to the scene");
                }
                if let Some(scale) = c.scale {
                    self.quantity(&format!("{shape}.convex.scale"), scale, Rule::Positive, "the scale");
                }
            }
        }
        match (b.density, b.mass) {
            (Some(_), Some(_)) => self.error(
                format!("{path}.mass"),
                "give density or mass, not both (the mass is density × the shape's volume)",
            ),
            (Some(d), None) => {
                self.quantity(&format!("{path}.density"), d, Rule::Positive, "the density [kg/m³]");
            }
            (None, Some(m)) => {
                self.quantity(&format!("{path}.mass"), m, Rule::Positive, "the mass [kg]");
            }
            (None, None) => {}
        }
        self.finite3(&format!("{path}.position"), &b.position, "the position [m]");
        self.orientation(path, b);
        self.finite3(&format!("{path}.velocity"), &b.velocity, "the velocity [m/s]");
        self.finite3(&format!("{path}.angular_velocity"), &b.angular_velocity, "the angular velocity [rad/s]");
        if let Some(motion) = &b.motion {
            let kpath = format!("{path}.motion.keyframes");
            self.keyframe_list(&kpath, motion.keyframes.iter().map(|k| (k.time, &k.position)));
            for (k, key) in motion.keyframes.iter().enumerate() {
                self.finite3(&format!("{kpath}[{k}].rotate_deg"), &key.rotate_deg, "the rotation [°]");
            }
            if b.fixed {
                self.error(
                    format!("{path}.fixed"),
                    "a body with keyframes (motion) follows them: it cannot be fixed too",
                );
            }
            if b.velocity != [0.0; 3] || b.angular_velocity != [0.0; 3] {
                self.error(
                    format!("{path}.motion"),
                    "a body with keyframes moves as they say: leave velocity and angular_velocity out",
                );
            }
        }
        if b.fixed && (b.velocity != [0.0; 3] || b.angular_velocity != [0.0; 3]) {
            self.error(
                format!("{path}.fixed"),
                "a fixed body never moves: leave velocity and angular_velocity out, or set fixed = false",
            );
        }
        self.quantity(&format!("{path}.friction"), b.friction, Rule::NonNegative, "the friction coefficient");
        self.restitution(&format!("{path}.restitution"), b.restitution);
        self.quantity(&format!("{path}.linear_damping"), b.linear_damping, Rule::NonNegative, "the damping rate [1/s]");
        let angular = format!("{path}.angular_damping");
        self.quantity(&angular, b.angular_damping, Rule::NonNegative, "the damping rate [1/s]");
        if !(b.gravity_scale.is_finite() && b.gravity_scale.abs() <= 1e3) {
            self.error(
                format!("{path}.gravity_scale"),
                format!("{} is not valid; the gravity scale must be finite, within ±1000", num(b.gravity_scale)),
            );
        }
        if let Some(array) = &b.array {
            let apath = format!("{path}.array");
            let mut copies: i64 = 1;
            for (k, &n) in array.count.iter().enumerate() {
                if n < 1 {
                    self.error(format!("{apath}.count[{k}]"), format!("{n} is not valid; a count must be >= 1"));
                }
                copies = copies.saturating_mul(n.max(1));
            }
            if copies > MAX_ARRAY_COPIES {
                self.error(
                    format!("{apath}.count"),
                    format!("makes {copies} bodies; an array may make at most {MAX_ARRAY_COPIES}"),
                );
            }
            self.finite3(&format!("{apath}.spacing"), &array.spacing, "the spacing [m]");
            if let Some(j) = &array.jitter {
                let jpath = format!("{apath}.jitter");
                self.quantity(&format!("{jpath}.position"), j.position, Rule::NonNegative, "the jitter [m]");
                self.quantity(&format!("{jpath}.angle_deg"), j.angle_deg, Rule::NonNegative, "the jitter [°]");
                if j.seed < 0 {
                    self.error(format!("{jpath}.seed"), format!("{} is not valid; a seed must be >= 0", j.seed));
                }
            }
        }
    }

    /// Particle systems do not meet rigid bodies yet: say so where a scene has both, rather than let sparks
    /// fall through a crate unannounced (particles, spring networks, cloths and soft bodies do meet them).
    pub(super) fn rigid_body_coupling(&mut self, desc: &crate::desc::SceneDesc) {
        if !desc.emitter.is_empty() && !desc.rigid_body.is_empty() {
            self.warn(
                "rigid_body[0]",
                "the particles of emitters pass through rigid bodies (particles, spring networks, cloths and soft \
                 bodies meet them; model an obstacle the emitters' particles must meet as a [[collider]])",
            );
        }
    }

    /// `orientation` (a unit quaternion w, x, y, z) or `rotate_deg`, not both.
    fn orientation(&mut self, path: &str, b: &RigidBodyDesc) {
        if let Some(r) = &b.rotate_deg {
            self.finite3(&format!("{path}.rotate_deg"), r, "the rotation [°]");
        }
        let Some(q) = b.orientation else { return };
        let opath = format!("{path}.orientation");
        if b.rotate_deg.is_some() {
            self.error(&opath, "give orientation or rotate_deg, not both");
        }
        if !q.iter().all(|c| c.is_finite()) {
            self.error(&opath, "every component of the quaternion must be finite");
            return;
        }
        let length = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        if (length - 1.0).abs() > UNIT_TOLERANCE {
            let shown = q.map(num).join(", ");
            let hint = if length > 0.0 {
                let unit = q.map(|c| format!("{:.6}", c / length)).join(", ");
                format!("; normalised it is [{unit}]")
            } else {
                String::new()
            };
            self.error(
                &opath,
                format!("[{shown}] has length {length:.6}: a unit quaternion w, x, y, z is needed (length 1){hint}"),
            );
        }
    }
}
