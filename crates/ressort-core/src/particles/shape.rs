//! Where particles are born: the emitter's shape, sampled uniformly (by volume, area or length).
//!
//! * sphere (volume): direction uniform on the sphere, radius `R ∛u` (the volume inside radius r grows as r³);
//!   surface: radius `R`.
//! * disc: radius `√(R_in² + u (R² − R_in²))` (area grows as r²; `R_in > 0` makes a ring), angle `2π u`.
//! * box: each coordinate uniform.
//! * mesh: a triangle chosen with probability proportional to its area (binary search of the cumulative
//!   areas), then the point `(1 − √u₁) a + √u₁ (1 − u₂) b + √u₁ u₂ c` (uniform on the triangle).

use super::rng::Rng;
use crate::math::{DVec3, Real};

/// An emitter's shape, in the emitter's own frame (its keyframed translation is added after sampling).
#[derive(Clone, Debug, PartialEq)]
pub enum EmitterShape {
    Point(DVec3),
    Sphere { center: DVec3, radius: Real, surface: bool },
    Disc { center: DVec3, normal: DVec3, radius: Real, inner_radius: Real },
    Box { min: DVec3, max: DVec3 },
    Mesh(TriangleSampler),
}

/// A birth place: the point and the outward direction there (the radial direction from the shape's centre,
/// the disc's or triangle's normal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BirthPlace {
    pub position: DVec3,
    pub normal: DVec3,
}

/// Two unit vectors completing `n` to an orthonormal basis (Duff et al. 2017, "Building an orthonormal
/// basis, revisited").
pub fn orthonormal_basis(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1.0_f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), DVec3::new(b, sign + n.y * n.y * a, -n.y))
}

impl EmitterShape {
    /// The centre of the shape (radial directions point away from it).
    pub fn center(&self) -> DVec3 {
        match self {
            Self::Point(p) => *p,
            Self::Sphere { center, .. } | Self::Disc { center, .. } => *center,
            Self::Box { min, max } => 0.5 * (*min + *max),
            Self::Mesh(m) => m.centroid,
        }
    }

    /// A uniformly distributed birth place. A point has no normal of its own: it gets a uniformly random
    /// direction when `normal_needed` (two more draws), +y otherwise.
    pub fn sample(&self, rng: &mut Rng, normal_needed: bool) -> BirthPlace {
        match self {
            Self::Point(p) => {
                BirthPlace { position: *p, normal: if normal_needed { rng.unit_vector() } else { DVec3::Y } }
            }
            Self::Sphere { center, radius, surface } => {
                let direction = rng.unit_vector();
                let r = if *surface { *radius } else { radius * rng.uniform().cbrt() };
                BirthPlace { position: *center + r * direction, normal: direction }
            }
            Self::Disc { center, normal, radius, inner_radius } => {
                let (t, b) = orthonormal_basis(*normal);
                let r = (inner_radius * inner_radius + rng.uniform() * (radius * radius - inner_radius * inner_radius))
                    .sqrt();
                let angle = std::f64::consts::TAU * rng.uniform();
                BirthPlace { position: *center + r * (angle.cos() * t + angle.sin() * b), normal: *normal }
            }
            Self::Box { min, max } => {
                let position = DVec3::new(
                    min.x + rng.uniform() * (max.x - min.x),
                    min.y + rng.uniform() * (max.y - min.y),
                    min.z + rng.uniform() * (max.z - min.z),
                );
                let away = position - self.center();
                let normal = if away.length_squared() > 0.0 { away.normalize() } else { DVec3::Y };
                BirthPlace { position, normal }
            }
            Self::Mesh(m) => m.sample(rng),
        }
    }
}

/// Area-weighted sampling of a triangle mesh's surface.
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleSampler {
    vertices: Vec<DVec3>,
    triangles: Vec<[usize; 3]>,
    /// Running sum of the triangle areas; the last entry is the total area.
    cumulative_area: Vec<Real>,
    centroid: DVec3,
}

/// Why a mesh cannot be sampled.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshShapeError {
    /// Triangle `triangle` refers to vertex `vertex`, which does not exist.
    VertexOutOfRange { triangle: usize, vertex: usize, vertices: usize },
    /// Every triangle has zero area (or there are none).
    NoArea,
}

impl TriangleSampler {
    pub fn new(vertices: Vec<DVec3>, triangles: Vec<[usize; 3]>) -> Result<Self, MeshShapeError> {
        let mut cumulative_area = Vec::with_capacity(triangles.len());
        let mut total = 0.0;
        for (triangle, &[a, b, c]) in triangles.iter().enumerate() {
            if let Some(&vertex) = [a, b, c].iter().find(|&&v| v >= vertices.len()) {
                return Err(MeshShapeError::VertexOutOfRange { triangle, vertex, vertices: vertices.len() });
            }
            total += 0.5 * (vertices[b] - vertices[a]).cross(vertices[c] - vertices[a]).length();
            cumulative_area.push(total);
        }
        if total.is_nan() || total <= 0.0 {
            return Err(MeshShapeError::NoArea);
        }
        let centroid = vertices.iter().copied().sum::<DVec3>() / vertices.len() as Real;
        Ok(Self { vertices, triangles, cumulative_area, centroid })
    }

    pub fn area(&self) -> Real {
        *self.cumulative_area.last().unwrap_or(&0.0)
    }

    fn sample(&self, rng: &mut Rng) -> BirthPlace {
        let target = rng.uniform() * self.area();
        let k = self.cumulative_area.partition_point(|&a| a <= target).min(self.triangles.len() - 1);
        let [a, b, c] = self.triangles[k].map(|i| self.vertices[i]);
        let (r1, r2) = (rng.uniform().sqrt(), rng.uniform());
        let position = (1.0 - r1) * a + r1 * (1.0 - r2) * b + r1 * r2 * c;
        BirthPlace { position, normal: (b - a).cross(c - a).normalize_or(DVec3::Y) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples(shape: &EmitterShape, n: usize) -> Vec<BirthPlace> {
        let mut rng = Rng::seeded(11, 0);
        (0..n).map(|_| shape.sample(&mut rng, true)).collect()
    }

    #[test]
    fn a_ball_is_filled_uniformly_by_volume() {
        let shape = EmitterShape::Sphere { center: DVec3::new(1.0, 2.0, 3.0), radius: 2.0, surface: false };
        let points = samples(&shape, 100_000);
        let inner = points.iter().filter(|p| (p.position - shape.center()).length() < 1.0).count();
        // A ball of half the radius holds 1/8 of the volume; binomial σ = sqrt(n p (1 − p)) ≈ 105.
        assert!((inner as f64 - 12_500.0).abs() < 500.0, "{inner}");
        assert!(points.iter().all(|p| (p.position - shape.center()).length() <= 2.0 + 1e-12));
    }

    #[test]
    fn a_sphere_surface_and_a_ring_keep_their_radii() {
        let sphere = EmitterShape::Sphere { center: DVec3::ZERO, radius: 0.5, surface: true };
        assert!(samples(&sphere, 1000).iter().all(|p| (p.position.length() - 0.5).abs() < 1e-12));
        let ring = EmitterShape::Disc { center: DVec3::ZERO, normal: DVec3::Y, radius: 1.0, inner_radius: 1.0 };
        for p in samples(&ring, 1000) {
            assert!((p.position.length() - 1.0).abs() < 1e-12 && p.position.y.abs() < 1e-12);
        }
    }

    #[test]
    fn a_disc_is_filled_uniformly_by_area() {
        let disc = EmitterShape::Disc { center: DVec3::ZERO, normal: DVec3::Z, radius: 1.0, inner_radius: 0.0 };
        let points = samples(&disc, 100_000);
        let inner = points.iter().filter(|p| p.position.length() < 0.5).count();
        assert!((inner as f64 - 25_000.0).abs() < 700.0, "{inner}");
        assert!(points.iter().all(|p| p.position.z.abs() < 1e-12));
    }

    #[test]
    fn mesh_sampling_weights_triangles_by_area() {
        // Two triangles of area 0.5 and 1.5.
        let v = vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::new(10.0, 0.0, 0.0),
            DVec3::new(13.0, 0.0, 0.0),
            DVec3::new(10.0, 1.0, 0.0),
        ];
        let mesh = TriangleSampler::new(v, vec![[0, 1, 2], [3, 4, 5]]).unwrap();
        assert_eq!(mesh.area(), 2.0);
        let points = samples(&EmitterShape::Mesh(mesh), 40_000);
        let first = points.iter().filter(|p| p.position.x < 5.0).count();
        assert!((first as f64 - 10_000.0).abs() < 450.0, "{first}");
        assert!(points.iter().all(|p| p.normal == DVec3::Z));
        let bad = TriangleSampler::new(vec![DVec3::ZERO], vec![[0, 0, 4]]);
        assert_eq!(bad, Err(MeshShapeError::VertexOutOfRange { triangle: 0, vertex: 4, vertices: 1 }));
    }

    #[test]
    fn the_basis_is_orthonormal() {
        for n in [DVec3::X, DVec3::NEG_Z, DVec3::new(1.0, 2.0, -3.0).normalize()] {
            let (t, b) = orthonormal_basis(n);
            assert!(t.dot(n).abs() < 1e-15 && b.dot(n).abs() < 1e-15 && t.dot(b).abs() < 1e-15);
            assert!((t.length() - 1.0).abs() < 1e-15 && (b.length() - 1.0).abs() < 1e-15);
        }
    }
}
