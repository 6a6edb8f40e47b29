//! The shapes of rigid bodies, in the body's own (shape) frame, as parry3d-f64 shapes: their contact
//! manifolds, bounding boxes and mass properties (centre of mass, principal moments and frame) are parry's.
//!
//! Capsules, cylinders and cones have their axis along the shape frame's y, centred on the origin; a box
//! is centred on the origin with its edges along the axes; a convex hull is the hull of its points as given.

use parry3d_f64::mass_properties::MassProperties;
use parry3d_f64::shape::SharedShape;

use crate::math::{DVec3, Real};

/// A rigid body's shape.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyShape {
    Sphere {
        radius: Real,
    },
    Box {
        half_extents: DVec3,
    },
    /// A segment of length `2 half_height` along y swept by a ball of `radius`.
    Capsule {
        half_height: Real,
        radius: Real,
    },
    Cylinder {
        half_height: Real,
        radius: Real,
    },
    /// Apex at `+half_height` on y, base disc of `radius` at `−half_height`.
    Cone {
        half_height: Real,
        radius: Real,
    },
    /// The convex hull of these points.
    ConvexHull {
        points: Vec<DVec3>,
    },
}

/// Why a shape cannot be a body.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeError {
    /// A size that is not finite and > 0: which one, and its value.
    BadSize { what: &'static str, value: Real },
    /// A hull of points that span no volume.
    FlatHull { points: usize },
}

impl std::fmt::Display for ShapeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::BadSize { what, value } => write!(f, "{what} = {value}: it must be finite and > 0 m"),
            Self::FlatHull { points } => write!(
                f,
                "the convex hull of its {points} points has no volume (they lie on a plane, a line or a point): a \
                 body needs at least 4 points not on one plane"
            ),
        }
    }
}

impl std::error::Error for ShapeError {}

fn positive(what: &'static str, value: Real) -> Result<Real, ShapeError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ShapeError::BadSize { what, value })
    }
}

/// Subdivisions of the round shapes' display surfaces.
const ROUND_SUBDIVISIONS: u32 = 24;

impl BodyShape {
    /// The shape's name in scene files and bakes.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Sphere { .. } => "sphere",
            Self::Box { .. } => "box",
            Self::Capsule { .. } => "capsule",
            Self::Cylinder { .. } => "cylinder",
            Self::Cone { .. } => "cone",
            Self::ConvexHull { .. } => "convex",
        }
    }

    /// The parry shape, once its sizes are checked.
    pub fn to_parry(&self) -> Result<SharedShape, ShapeError> {
        Ok(match self {
            Self::Sphere { radius } => SharedShape::ball(positive("radius", *radius)?),
            Self::Box { half_extents: h } => SharedShape::cuboid(
                positive("half size x", h.x)?,
                positive("half size y", h.y)?,
                positive("half size z", h.z)?,
            ),
            Self::Capsule { half_height, radius } => {
                SharedShape::capsule_y(positive("half height", *half_height)?, positive("radius", *radius)?)
            }
            Self::Cylinder { half_height, radius } => {
                SharedShape::cylinder(positive("half height", *half_height)?, positive("radius", *radius)?)
            }
            Self::Cone { half_height, radius } => {
                SharedShape::cone(positive("half height", *half_height)?, positive("radius", *radius)?)
            }
            Self::ConvexHull { points } => {
                let flat = || ShapeError::FlatHull { points: points.len() };
                if points.len() < 4 || !points.iter().all(|p| p.is_finite()) {
                    return Err(flat());
                }
                let hull = SharedShape::convex_hull(points).ok_or_else(flat)?;
                if hull.mass_properties(1.0).mass() <= 1e-12 * crate::math::extent(points.iter().copied()).powi(3) {
                    return Err(flat());
                }
                hull
            }
        })
    }

    /// Mass, centre of mass and principal inertia of the shape at `density` [kg/m³].
    pub fn mass_properties(&self, density: Real) -> Result<MassProperties, ShapeError> {
        Ok(self.to_parry()?.mass_properties(density))
    }

    /// A triangle surface of the shape in its own frame, for display and export (round shapes subdivided).
    pub fn surface(&self) -> Result<(Vec<DVec3>, Vec<[u32; 3]>), ShapeError> {
        let shape = self.to_parry()?;
        let n = ROUND_SUBDIVISIONS;
        Ok(if let Some(ball) = shape.as_ball() {
            ball.to_trimesh(n, n / 2)
        } else if let Some(cuboid) = shape.as_cuboid() {
            cuboid.to_trimesh()
        } else if let Some(capsule) = shape.as_capsule() {
            capsule.to_trimesh(n, n / 2)
        } else if let Some(cylinder) = shape.as_cylinder() {
            cylinder.to_trimesh(n)
        } else if let Some(cone) = shape.as_cone() {
            cone.to_trimesh(n)
        } else {
            let hull = shape.as_convex_polyhedron().expect("the shapes above or a hull");
            hull.to_trimesh()
        })
    }
}
