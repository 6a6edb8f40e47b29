//! `[[joint]]`: each joint's sides as body indices (or the world), its anchors and axis in the world at
//! time 0, and its options, for [`ressort_core::World::with_joints`].

use glam::DVec3;
use ressort_core::rigid::{JointKind, JointSpec, Motor, Spring};
use ressort_core::{Family, WorldObject};

use crate::error::{SceneError, SceneIssue};
use crate::parse::ValidScene;
use crate::validate::WORLD;

/// The joints of a validated scene, named, their sides found among the rigid bodies' `objects`.
pub(super) fn joint_specs(scene: &ValidScene, objects: &[WorldObject]) -> Vec<(String, JointSpec)> {
    let body = |name: &str| {
        objects.iter().find(|o| o.name == name).and_then(|o| match &o.family {
            Family::RigidBody(t) => Some(t.body),
            _ => None,
        })
    };
    scene
        .desc
        .joint
        .iter()
        .map(|j| {
            let sides = [0, 1].map(|k| if j.bodies[k] == WORLD { None } else { body(&j.bodies[k]) });
            let anchors = match (j.anchors, j.anchor) {
                (Some([a, b]), _) => [DVec3::from_array(a), DVec3::from_array(b)],
                (None, Some(a)) => [DVec3::from_array(a); 2],
                (None, None) => [DVec3::ZERO; 2],
            };
            let mut spec = JointSpec::new(j.kind, sides, anchors[0]);
            spec.anchors = anchors;
            spec.axis = j.axis.map_or(DVec3::Y, super::unit);
            spec.limits = j.limits;
            spec.motor = j.motor.as_ref().map(|m| Motor { velocity: m.velocity, max_torque: m.max_torque });
            spec.length = j.length;
            spec.spring = j.spring.as_ref().map(|s| Spring { stiffness: s.stiffness, damping: s.damping });
            spec.break_force = j.break_force;
            spec.collide = j.collide;
            debug_assert!(j.kind != JointKind::Distance || j.anchors.is_some(), "validated");
            (j.name.clone(), spec)
        })
        .collect()
}

/// The error of joint `index` the engine refused.
pub(super) fn joint_error(scene: &ValidScene, index: usize, message: String) -> SceneError {
    let issue = SceneIssue { path: format!("joint[{index}]"), message, line: None, column: None };
    SceneError { file: scene.file.clone(), issues: vec![issue] }
}
