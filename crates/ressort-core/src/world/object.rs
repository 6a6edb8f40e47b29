//! The objects of a world, by family: each family carries its own topology, and every object the place of
//! its points in the world's state and how it meets colliders.
//!
//! A new family (a rigid body, a tetrahedral solid) is one more [`Family`] variant with its own data, not
//! more optional fields on every object.

use std::ops::Range;

use crate::fem::{Embedding, Material, TetElements};
use crate::math::{DVec3, Real};

/// What an object is, by name (scene sections and bakes use these names).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObjectKind {
    /// Free point masses.
    Particles,
    /// Point masses joined by springs.
    SpringNetwork,
    /// A sheet: a grid of point masses joined by structural, shear and bending springs.
    Cloth,
    /// An emitter's particles (their number changes every frame).
    ParticleSystem,
    /// A rigid body.
    RigidBody,
    /// A deformable solid of tetrahedral finite elements.
    SoftBody,
}

impl ObjectKind {
    /// The name used in scene files and bakes.
    pub fn name(self) -> &'static str {
        match self {
            Self::Particles => "particles",
            Self::SpringNetwork => "spring_network",
            Self::Cloth => "cloth",
            Self::ParticleSystem => "particle_system",
            Self::RigidBody => "rigid_body",
            Self::SoftBody => "soft_body",
        }
    }
}

/// Springs with object-local point indices and their rest lengths [m].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpringTopology {
    pub ends: Vec<[usize; 2]>,
    pub rest_lengths: Vec<Real>,
}

/// A cloth's springs (structural, shear and bending together) and its surface triangles (object-local
/// indices), for display, export and bending; and how far its springs may stretch.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ClothTopology {
    pub springs: SpringTopology,
    pub triangles: Vec<[usize; 3]>,
    /// Springs longer than this times their rest length are shortened after every step (strain limiting);
    /// `None`: not limited.
    pub max_stretch: Option<Real>,
}

/// An object's family and the data only that family has.
#[derive(Clone, Debug, PartialEq)]
pub enum Family {
    Particles,
    SpringNetwork(SpringTopology),
    Cloth(ClothTopology),
    /// A rigid body (it has no points of the state).
    RigidBody(BodyTopology),
    /// A tetrahedral solid: its points are the mesh's vertices.
    SoftBody(SoftBodyTopology),
}

/// A soft body's tets (object-local indices, with their rest shapes), its material (for the stress fields
/// of reports and bakes), its boundary triangles (outward, object-local) for display and export, and the
/// fine surface it carries when it was made from one.
#[derive(Clone, Debug, PartialEq)]
pub struct SoftBodyTopology {
    pub elements: TetElements,
    pub material: Material,
    pub boundary: Vec<[usize; 3]>,
    pub embedded: Option<EmbeddedSurface>,
}

/// A surface mesh moved by the tets it is embedded in: its vertices' weights and its triangles.
#[derive(Clone, Debug, PartialEq)]
pub struct EmbeddedSurface {
    pub embedding: Embedding,
    pub triangles: Vec<[usize; 3]>,
}

impl SoftBodyTopology {
    /// The embedded surface's vertices and velocities when the object's points are at `x` with velocities `v`.
    pub fn embedded_points(&self, x: &[DVec3], v: &[DVec3]) -> Option<(Vec<DVec3>, Vec<DVec3>)> {
        let surface = self.embedded.as_ref()?;
        let tets = &self.elements.tets;
        Some((surface.embedding.positions(tets, x), surface.embedding.positions(tets, v)))
    }

    /// Per tet: the von Mises stress [Pa] and the volume ratio `J` at the object's `positions`.
    pub fn stress_fields(&self, positions: &[DVec3]) -> (Vec<Real>, Vec<Real>) {
        self.elements.stress_fields(&self.material, positions)
    }
}

/// A rigid body's index among the system's bodies, and its surface for display and export: vertices in the
/// shape's own frame and triangles of them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodyTopology {
    pub body: usize,
    pub surface: Vec<DVec3>,
    pub triangles: Vec<[usize; 3]>,
}

/// How an object's points meet colliders.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactMaterial {
    /// Collision thickness [m]: the points stay this far outside colliders.
    pub thickness: Real,
    /// The object's own Coulomb coefficient, mixed with a collider's as `sqrt(μ_object · μ_collider)`;
    /// `None`: the collider's alone.
    pub friction: Option<Real>,
}

/// A named object of the world: its family, its points in the world's state, its contact material.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldObject {
    pub name: String,
    pub family: Family,
    /// The object's points, as indices of the world's state.
    pub points: Range<usize>,
    pub material: ContactMaterial,
}

impl WorldObject {
    /// An object of `family` on `points`, with no thickness or friction of its own.
    pub fn new(name: &str, family: Family, points: Range<usize>) -> Self {
        Self { name: name.into(), family, points, material: ContactMaterial::default() }
    }

    /// This object with its own contact material.
    pub fn with_material(mut self, material: ContactMaterial) -> Self {
        self.material = material;
        self
    }

    pub fn kind(&self) -> ObjectKind {
        match self.family {
            Family::Particles => ObjectKind::Particles,
            Family::SpringNetwork(_) => ObjectKind::SpringNetwork,
            Family::Cloth(_) => ObjectKind::Cloth,
            Family::RigidBody(_) => ObjectKind::RigidBody,
            Family::SoftBody(_) => ObjectKind::SoftBody,
        }
    }

    /// The springs of a spring network or a cloth.
    pub fn springs(&self) -> Option<&SpringTopology> {
        match &self.family {
            Family::Particles | Family::RigidBody(_) | Family::SoftBody(_) => None,
            Family::SpringNetwork(springs) | Family::Cloth(ClothTopology { springs, .. }) => Some(springs),
        }
    }

    /// The surface triangles of a cloth or the boundary of a soft body (object-local indices), or of a rigid
    /// body (indices of its surface vertices); empty for other families.
    pub fn triangles(&self) -> &[[usize; 3]] {
        match &self.family {
            Family::Cloth(cloth) => &cloth.triangles,
            Family::RigidBody(body) => &body.triangles,
            Family::SoftBody(soft) => &soft.boundary,
            _ => &[],
        }
    }

    /// The body's index among the rigid bodies, for a rigid body.
    pub fn body(&self) -> Option<usize> {
        match &self.family {
            Family::RigidBody(topology) => Some(topology.body),
            _ => None,
        }
    }

    /// The first point's index in the world's state.
    pub fn first_point(&self) -> usize {
        self.points.start
    }

    pub fn point_count(&self) -> usize {
        self.points.len()
    }
}
