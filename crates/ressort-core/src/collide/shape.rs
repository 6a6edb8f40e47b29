//! Collider shapes as signed distance functions: `φ(x)` (negative inside) and the outward unit normal
//! `n = ∇φ` at `x`. The closest point of the surface is `x − φ(x) n(x)` for every shape here.
//!
//! ```text
//! plane    φ = n·x − offset
//! sphere   φ = |x − c| − r,                      n = (x − c)/|x − c|
//! capsule  φ = |x − p| − r, p the closest point of the segment [a, b] to x
//! box      p = Rᵀ(x − c), q = |p| − h (per axis): outside φ = |max(q, 0)|, n ∥ max(q, 0)·sign(p);
//!          inside φ = max(qₖ) < 0 and n = ±eₖ of the face nearest (Quilez's box distance)
//! mesh     φ = ±|x − p|, p the nearest point of the surface, signed by its pseudo-normal
//! ```

use super::triangle_mesh::TriangleMesh;
use crate::math::{DVec3, Real};
use glam::DQuat;
use parry3d_f64::math::Pose;
use parry3d_f64::shape::SharedShape;

/// A static shape.
#[derive(Clone, Debug, PartialEq)]
pub enum ColliderShape {
    /// The half-space `n·x ≥ offset` is outside; `normal` is unit.
    Plane {
        normal: DVec3,
        offset: Real,
    },
    Sphere {
        center: DVec3,
        radius: Real,
    },
    /// A segment from `a` to `b` swept by a ball of `radius`.
    Capsule {
        a: DVec3,
        b: DVec3,
        radius: Real,
    },
    /// Centre, half extents along the box's own axes, and the rotation from box to world axes.
    Box {
        center: DVec3,
        half_extents: DVec3,
        rotation: DQuat,
    },
    /// A triangle mesh, closed (a solid) or open (a surface with an outside, the side its normals face).
    Mesh(TriangleMesh),
}

/// Any unit vector when a point sits exactly at a shape's centre line (the response still pushes it out).
const FALLBACK_NORMAL: DVec3 = DVec3::Y;

impl ColliderShape {
    /// The shape as parry's, with its place in the collider's frame (what rigid bodies collide with).
    pub fn parry_geometry(&self) -> (SharedShape, Pose) {
        match self {
            Self::Plane { normal, offset } => {
                (SharedShape::halfspace(*normal), Pose::from_translation(*normal * *offset))
            }
            Self::Sphere { center, radius } => (SharedShape::ball(*radius), Pose::from_translation(*center)),
            Self::Capsule { a, b, radius } => (SharedShape::capsule(*a, *b, *radius), Pose::IDENTITY),
            Self::Box { center, half_extents, rotation } => (
                SharedShape::cuboid(half_extents.x, half_extents.y, half_extents.z),
                Pose::from_parts(*center, *rotation),
            ),
            Self::Mesh(mesh) => (mesh.shared_shape(), Pose::IDENTITY),
        }
    }

    /// `(φ(x), n(x))`.
    pub fn distance(&self, x: DVec3) -> (Real, DVec3) {
        match self {
            Self::Plane { normal, offset } => (normal.dot(x) - offset, *normal),
            Self::Sphere { center, radius } => {
                let d = x - *center;
                let length = d.length();
                (length - radius, if length > 0.0 { d / length } else { FALLBACK_NORMAL })
            }
            Self::Capsule { a, b, radius } => {
                let ab = *b - *a;
                let s = if ab.length_squared() > 0.0 {
                    ((x - *a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let d = x - (*a + s * ab);
                let length = d.length();
                (length - radius, if length > 0.0 { d / length } else { FALLBACK_NORMAL })
            }
            Self::Box { center, half_extents, rotation } => {
                let p = rotation.inverse() * (x - *center);
                let q = p.abs() - *half_extents;
                let outside = q.max(DVec3::ZERO);
                let (phi, local) = if outside.length_squared() > 0.0 {
                    let length = outside.length();
                    (length, outside * p.signum() / length)
                } else {
                    let k = if q.x >= q.y && q.x >= q.z {
                        0
                    } else if q.y >= q.z {
                        1
                    } else {
                        2
                    };
                    let mut n = DVec3::ZERO;
                    n[k] = if p[k] >= 0.0 { 1.0 } else { -1.0 };
                    (q[k], n)
                };
                (phi, *rotation * local)
            }
            Self::Mesh(mesh) => mesh.distance(x),
        }
    }

    /// The nearest point of the surface to `x`.
    pub fn closest_point(&self, x: DVec3) -> DVec3 {
        let (phi, n) = self.distance(x);
        x - phi * n
    }

    /// The corners of an axis-aligned box around the shape (`None` for a plane).
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        match self {
            Self::Plane { .. } => None,
            Self::Sphere { center, radius } => Some((*center - DVec3::splat(*radius), *center + DVec3::splat(*radius))),
            Self::Capsule { a, b, radius } => {
                Some((a.min(*b) - DVec3::splat(*radius), a.max(*b) + DVec3::splat(*radius)))
            }
            Self::Box { center, half_extents, rotation } => {
                let m = glam::DMat3::from_quat(*rotation);
                let extent =
                    m.x_axis.abs() * half_extents.x + m.y_axis.abs() * half_extents.y + m.z_axis.abs() * half_extents.z;
                Some((*center - extent, *center + extent))
            }
            Self::Mesh(mesh) => Some(mesh.bounds()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shapes() -> Vec<ColliderShape> {
        vec![
            ColliderShape::Plane { normal: DVec3::new(0.0, 0.6, 0.8), offset: 0.1 },
            ColliderShape::Sphere { center: DVec3::new(0.1, 0.2, 0.3), radius: 0.5 },
            ColliderShape::Capsule { a: DVec3::new(-0.3, 0.0, 0.0), b: DVec3::new(0.4, 0.2, 0.1), radius: 0.25 },
            ColliderShape::Box {
                center: DVec3::new(0.0, 0.1, 0.0),
                half_extents: DVec3::new(0.4, 0.2, 0.3),
                rotation: DQuat::from_euler(glam::EulerRot::ZYX, 0.3, 0.5, -0.2),
            },
        ]
    }

    #[test]
    fn normals_are_the_gradient_of_the_distance_and_closest_points_lie_on_the_surface() {
        let mut seed = 1u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for shape in shapes() {
            for _ in 0..500 {
                let x = DVec3::new(next(), next(), next());
                let (phi, n) = shape.distance(x);
                assert!((n.length() - 1.0).abs() < 1e-12);
                let h = 1e-6;
                let grad = DVec3::new(
                    shape.distance(x + h * DVec3::X).0 - shape.distance(x - h * DVec3::X).0,
                    shape.distance(x + h * DVec3::Y).0 - shape.distance(x - h * DVec3::Y).0,
                    shape.distance(x + h * DVec3::Z).0 - shape.distance(x - h * DVec3::Z).0,
                ) / (2.0 * h);
                // Away from the creases of the box's distance (where the gradient jumps), ∇φ = n.
                if (grad.length() - 1.0).abs() < 1e-4 {
                    assert!((grad - n).length() < 1e-4, "{shape:?} at {x}: ∇φ {grad}, n {n}");
                }
                let surface = shape.closest_point(x);
                assert!(
                    shape.distance(surface).0.abs() < 1e-12,
                    "{shape:?}: φ(closest point) = {}",
                    shape.distance(surface).0
                );
                assert!(((surface - x).length() - phi.abs()).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn known_distances() {
        let sphere = ColliderShape::Sphere { center: DVec3::ZERO, radius: 1.0 };
        assert_eq!(sphere.distance(DVec3::new(0.0, 3.0, 0.0)), (2.0, DVec3::Y));
        let b = ColliderShape::Box { center: DVec3::ZERO, half_extents: DVec3::ONE, rotation: DQuat::IDENTITY };
        assert_eq!(b.distance(DVec3::new(0.0, 0.5, 0.0)), (-0.5, DVec3::Y));
        assert_eq!(b.distance(DVec3::new(4.0, 5.0, 0.0)), (5.0, DVec3::new(0.6, 0.8, 0.0)));
        let c = ColliderShape::Capsule { a: DVec3::ZERO, b: DVec3::new(0.0, 2.0, 0.0), radius: 0.5 };
        assert_eq!(c.distance(DVec3::new(1.5, 1.0, 0.0)), (1.0, DVec3::X));
        assert_eq!(c.distance(DVec3::new(0.0, 3.5, 0.0)), (1.0, DVec3::Y));
    }
}
