//! `[[rigid_body]]`: each body (or lattice of copies) with its shape's mass properties, as objects of the
//! world and a block of its state. A shape the engine refuses (a hull with no volume) is the error at its
//! field.

use glam::{DQuat, DVec3};
use ressort_core::collide::ColliderMotion;
use ressort_core::math::rotation_from_degrees;
use ressort_core::particles::Rng;
use ressort_core::rigid::{BodyMotion, BodyShape, MassSpec, RigidBodies, RigidBody, RigidBodyError};
use ressort_core::{Bodies, BodyTopology, Family, Keyframes, KinematicBody, WorldObject};

use crate::desc::{BodyShapeDesc, ColliderKeyframeDesc, RigidBodyDesc};
use crate::error::{SceneError, SceneIssue};
use crate::obj::read_obj;
use crate::parse::ValidScene;

/// The random stream of the lattices' jitter ("rigid" in ASCII).
const JITTER_STREAM: u64 = 0x72_6967_6964;

/// Density of a body that gives neither density nor mass (water's) [kg/m³].
const DEFAULT_DENSITY: f64 = 1000.0;

/// The bodies of a scene: their constants, their state, their objects, and those that follow keyframes.
#[derive(Default)]
pub(super) struct SceneBodies {
    pub bodies: RigidBodies,
    pub state: Bodies,
    pub objects: Vec<WorldObject>,
    pub kinematic: Vec<KinematicBody>,
}

/// The points that pins hold on rigid bodies (`(point, body name)`, names validated), each where it starts on
/// its body.
pub(super) fn body_pins(pins: &[(usize, String)], x: &[DVec3], bodies: &SceneBodies) -> Vec<ressort_core::BodyPin> {
    pins.iter()
        .map(|(point, name)| {
            let body = bodies.objects.iter().find(|o| &o.name == name).and_then(|o| o.body());
            ressort_core::BodyPin::at(*point, x[*point], body.expect("pin bodies are validated"), &bodies.state)
        })
        .collect()
}

/// Every body of a validated scene, its objects placed after `points` points of the state.
pub(super) fn rigid_bodies(scene: &ValidScene, points: usize) -> Result<SceneBodies, SceneError> {
    let mut built = SceneBodies::default();
    let mut issues = Vec::new();
    for (i, desc) in scene.desc.rigid_body.iter().enumerate() {
        let path = format!("rigid_body[{i}]");
        let body = shape(scene, desc).and_then(|shape| {
            let mass = match (desc.density, desc.mass) {
                (_, Some(m)) => MassSpec::Mass(m),
                (d, None) => MassSpec::Density(d.unwrap_or(DEFAULT_DENSITY)),
            };
            RigidBody::new(shape, mass).map_err(|e| match e {
                RigidBodyError::Shape(e) => (shape_field(desc), e.to_string()),
                RigidBodyError::BadMass { what, .. } => (what.to_string(), e.to_string()),
            })
        });
        match body {
            Ok(body) => add_copies(&mut built, desc, configured(body, desc), points),
            Err((field, message)) => {
                issues.push(SceneIssue { path: format!("{path}.{field}"), message, line: None, column: None })
            }
        }
    }
    if issues.is_empty() {
        Ok(built)
    } else {
        Err(SceneError { file: scene.file.clone(), issues })
    }
}

/// The field that holds the shape's sizes or file.
fn shape_field(desc: &RigidBodyDesc) -> String {
    match desc.shape {
        BodyShapeDesc::Convex(_) => "shape.convex.file".into(),
        _ => "shape".into(),
    }
}

/// The engine's shape of a validated description (a hull's OBJ read relative to the scene).
fn shape(scene: &ValidScene, desc: &RigidBodyDesc) -> Result<BodyShape, (String, String)> {
    Ok(match &desc.shape {
        BodyShapeDesc::Sphere(s) => BodyShape::Sphere { radius: s.radius },
        BodyShapeDesc::Box(b) => BodyShape::Box { half_extents: 0.5 * DVec3::from_array(b.size) },
        BodyShapeDesc::Capsule(r) => BodyShape::Capsule { half_height: 0.5 * r.height, radius: r.radius },
        BodyShapeDesc::Cylinder(r) => BodyShape::Cylinder { half_height: 0.5 * r.height, radius: r.radius },
        BodyShapeDesc::Cone(r) => BodyShape::Cone { half_height: 0.5 * r.height, radius: r.radius },
        BodyShapeDesc::Convex(c) => {
            let mesh = read_obj(&scene.base_dir.join(&c.file)).map_err(|e| (shape_field(desc), e.to_string()))?;
            let scale = c.scale.unwrap_or(1.0);
            BodyShape::ConvexHull { points: mesh.vertices.iter().map(|&v| scale * DVec3::from_array(v)).collect() }
        }
    })
}

/// The body with the description's motion kind, damping and material.
fn configured(mut body: RigidBody, desc: &RigidBodyDesc) -> RigidBody {
    body.motion = match (desc.fixed, &desc.motion) {
        (_, Some(_)) => BodyMotion::Kinematic,
        (true, None) => BodyMotion::Fixed,
        (false, None) => BodyMotion::Dynamic,
    };
    body.gravity_scale = desc.gravity_scale;
    body.linear_damping = desc.linear_damping;
    body.angular_damping = desc.angular_damping;
    body.friction = desc.friction;
    body.restitution = desc.restitution;
    body
}

/// The description's orientation: the unit quaternion given (w, x, y, z), the rotation in degrees, or none.
fn orientation(desc: &RigidBodyDesc) -> DQuat {
    match (desc.orientation, desc.rotate_deg) {
        (Some([w, x, y, z]), _) => DQuat::from_xyzw(x, y, z, w).normalize(),
        (None, Some(angles)) => rotation_from_degrees(DVec3::from_array(angles)),
        (None, None) => DQuat::IDENTITY,
    }
}

/// The body once, or once per lattice site (named `name[k]`, x fastest), each with its seeded jitter.
fn add_copies(built: &mut SceneBodies, desc: &RigidBodyDesc, body: RigidBody, points: usize) {
    let (surface, triangles) = body.shape.surface().unwrap_or_default();
    let surface: Vec<DVec3> = surface;
    let triangles: Vec<[usize; 3]> = triangles.iter().map(|t| t.map(|i| i as usize)).collect();
    let (count, spacing, jitter) = match &desc.array {
        Some(a) => (a.count.map(|n| n.max(1) as usize), DVec3::from_array(a.spacing), a.jitter.clone()),
        None => ([1, 1, 1], DVec3::ZERO, None),
    };
    let mut rng = jitter.as_ref().map(|j| Rng::seeded(j.seed as u64, JITTER_STREAM));
    let (base_position, base_orientation) = (DVec3::from_array(desc.position), orientation(desc));
    let (velocity, angular_velocity) = (DVec3::from_array(desc.velocity), DVec3::from_array(desc.angular_velocity));
    let copies = count[0] * count[1] * count[2];
    for k in 0..copies {
        let site =
            DVec3::new((k % count[0]) as f64, ((k / count[0]) % count[1]) as f64, (k / (count[0] * count[1])) as f64);
        let mut position = base_position + site * spacing;
        let mut q = base_orientation;
        if let (Some(rng), Some(j)) = (rng.as_mut(), jitter.as_ref()) {
            position += DVec3::new(rng.symmetric(j.position), rng.symmetric(j.position), rng.symmetric(j.position));
            let angles = DVec3::new(rng.symmetric(j.angle_deg), rng.symmetric(j.angle_deg), rng.symmetric(j.angle_deg));
            q = rotation_from_degrees(angles) * q;
        }
        let index = built.bodies.len();
        if let Some(motion) = &desc.motion {
            let keys = |value: fn(&ColliderKeyframeDesc) -> [f64; 3]| {
                Keyframes::new(motion.keyframes.iter().map(|k| (k.time, DVec3::from_array(value(k)))).collect())
            };
            let motion = ColliderMotion {
                translation: keys(|k| k.position),
                rotation_deg: keys(|k| k.rotate_deg),
                pivot: DVec3::ZERO,
            };
            built.kinematic.push(KinematicBody { body: index, position, orientation: q, motion });
        }
        let name = if desc.array.is_some() { format!("{}[{k}]", desc.name) } else { desc.name.clone() };
        let topology = BodyTopology { body: index, surface: surface.clone(), triangles: triangles.clone() };
        built.objects.push(WorldObject::new(&name, Family::RigidBody(topology), points..points));
        body.push_state(&mut built.state, (position, q), velocity, angular_velocity);
        built.bodies.bodies.push(body.clone());
    }
}
