//! Tetrahedral meshes: vertices and tets `[a, b, c, d]` with positive signed volume
//! `det[b − a, c − a, d − a] / 6 > 0`; the checks every mesh passes (indices, degenerate and inverted tets,
//! unreferenced vertices, a manifold boundary); the boundary surface; the box mesh split into 5 or 6 tets
//! per cell; lumped masses.

use std::collections::HashMap;

use crate::math::{DVec3, Real};

/// A tet's faces with outward normals when its signed volume is positive: `(b − a) × (c − a)` points away
/// from the fourth vertex.
pub const OUTWARD_FACES: [[usize; 3]; 4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];

/// A tet this much smaller than its longest edge cubed, `|V| < ε ℓ³`, is degenerate (a sliver of no volume).
const DEGENERATE_VOLUME_RATIO: Real = 1e-9;

/// What is wrong with a mesh, naming the element.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshError {
    Empty,
    IndexOutOfRange {
        tet: usize,
        vertex: usize,
        vertex_count: usize,
    },
    RepeatedVertex {
        tet: usize,
        vertex: usize,
    },
    NonFiniteVertex {
        vertex: usize,
    },
    Degenerate {
        tet: usize,
        volume: Real,
    },
    /// Some tets are inverted and others not (a mesh whose tets are all inverted is turned around instead).
    Inverted {
        tet: usize,
        volume: Real,
        inverted: usize,
        total: usize,
    },
    Unreferenced {
        vertex: usize,
        count: usize,
    },
    /// A face shared by more than two tets.
    NonManifoldFace {
        face: [usize; 3],
        tets: usize,
    },
    /// A boundary edge on other than two boundary faces.
    NonManifoldEdge {
        edge: [usize; 2],
        faces: usize,
    },
}

impl std::fmt::Display for MeshError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Empty => write!(f, "the mesh has no tetrahedra"),
            Self::IndexOutOfRange { tet, vertex, vertex_count } => write!(
                f,
                "tet {tet} refers to vertex {vertex}, but there are {vertex_count} vertices (valid: 0..{})",
                vertex_count.saturating_sub(1)
            ),
            Self::RepeatedVertex { tet, vertex } => write!(f, "tet {tet} uses vertex {vertex} twice"),
            Self::NonFiniteVertex { vertex } => {
                write!(f, "vertex {vertex} has a coordinate that is not a finite number")
            }
            Self::Degenerate { tet, volume } => {
                write!(f, "tet {tet} is degenerate (volume {volume:e} m³, flat or collapsed): remove or remesh it")
            }
            Self::Inverted { tet, volume, inverted, total } => write!(
                f,
                "tet {tet} is inverted (signed volume {volume:e} m³), and {inverted} of the {total} tets are: \
                 their vertex orders disagree; list each tet's vertices so det[b − a, c − a, d − a] > 0"
            ),
            Self::Unreferenced { vertex, count } => write!(
                f,
                "vertex {vertex} is used by no tet ({count} such vertices): remove them, they would have no mass"
            ),
            Self::NonManifoldFace { face, tets } => {
                write!(f, "the face {face:?} is shared by {tets} tets (at most 2 may share a face)")
            }
            Self::NonManifoldEdge { edge, faces } => write!(
                f,
                "the boundary edge {edge:?} lies on {faces} boundary faces (a closed surface has 2): \
                 the mesh's boundary is not a manifold"
            ),
        }
    }
}

impl std::error::Error for MeshError {}

/// A checked tetrahedral mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct TetMesh {
    pub vertices: Vec<DVec3>,
    pub tets: Vec<[usize; 4]>,
    /// Whether every tet was given in the opposite orientation and was turned around.
    pub reoriented: bool,
}

/// How a box cell is cut into tets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HexSplit {
    /// Five tets: a regular-shaped central tet and four corners, the cut alternating between neighbouring
    /// cells so their faces match.
    Five,
    /// Six tets around the cell's main diagonal (Kuhn's split), the same in every cell.
    Six,
}

impl TetMesh {
    /// Checks and builds a mesh. A mesh whose tets are all inverted is turned around (`reoriented`).
    pub fn new(vertices: Vec<DVec3>, mut tets: Vec<[usize; 4]>) -> Result<Self, MeshError> {
        if tets.is_empty() {
            return Err(MeshError::Empty);
        }
        if let Some(vertex) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(MeshError::NonFiniteVertex { vertex });
        }
        let n = vertices.len();
        for (t, tet) in tets.iter().enumerate() {
            for (k, &v) in tet.iter().enumerate() {
                if v >= n {
                    return Err(MeshError::IndexOutOfRange { tet: t, vertex: v, vertex_count: n });
                }
                if tet[..k].contains(&v) {
                    return Err(MeshError::RepeatedVertex { tet: t, vertex: v });
                }
            }
        }
        let volumes: Vec<Real> = tets.iter().map(|t| signed_volume(&vertices, *t)).collect();
        for (t, (&volume, tet)) in volumes.iter().zip(&tets).enumerate() {
            let longest = longest_edge(&vertices, *tet);
            if volume.abs() <= DEGENERATE_VOLUME_RATIO * longest.powi(3) {
                return Err(MeshError::Degenerate { tet: t, volume });
            }
        }
        let inverted = volumes.iter().filter(|v| **v < 0.0).count();
        let reoriented = inverted == tets.len();
        if reoriented {
            for tet in &mut tets {
                tet.swap(2, 3);
            }
        } else if inverted > 0 {
            let t = volumes.iter().position(|v| *v < 0.0).unwrap_or(0);
            return Err(MeshError::Inverted { tet: t, volume: volumes[t], inverted, total: tets.len() });
        }
        let mut used = vec![false; n];
        for tet in &tets {
            for &v in tet {
                used[v] = true;
            }
        }
        if let Some(vertex) = used.iter().position(|u| !u) {
            return Err(MeshError::Unreferenced { vertex, count: used.iter().filter(|u| !**u).count() });
        }
        let mesh = Self { vertices, tets, reoriented };
        mesh.check_boundary()?;
        Ok(mesh)
    }

    /// A box of `size` centred at `center`, `cells` hexahedra along x, y, z, each split into tets; vertices
    /// in x-fastest order.
    pub fn boxed(size: DVec3, cells: [usize; 3], center: DVec3, split: HexSplit) -> Self {
        let [nx, ny, nz] = cells.map(|c| c.max(1));
        let vertex = |i: usize, j: usize, k: usize| (k * (ny + 1) + j) * (nx + 1) + i;
        let low = center - 0.5 * size;
        let step = size / DVec3::new(nx as Real, ny as Real, nz as Real);
        let mut vertices = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
        for k in 0..=nz {
            for j in 0..=ny {
                for i in 0..=nx {
                    vertices.push(low + step * DVec3::new(i as Real, j as Real, k as Real));
                }
            }
        }
        let mut tets = Vec::new();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    // Corner c = dx + 2 dy + 4 dz.
                    let c: [usize; 8] =
                        std::array::from_fn(|c| vertex(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)));
                    let local: &[[usize; 4]] = match split {
                        HexSplit::Five if (i + j + k) % 2 == 0 => &FIVE_EVEN,
                        HexSplit::Five => &FIVE_ODD,
                        HexSplit::Six => &SIX,
                    };
                    for t in local {
                        let mut tet = t.map(|corner| c[corner]);
                        if signed_volume(&vertices, tet) < 0.0 {
                            tet.swap(2, 3);
                        }
                        tets.push(tet);
                    }
                }
            }
        }
        Self { vertices, tets, reoriented: false }
    }

    /// The signed volume of each tet [m³] (positive).
    pub fn volumes(&self) -> Vec<Real> {
        self.tets.iter().map(|t| signed_volume(&self.vertices, *t)).collect()
    }

    /// Lumped masses: a quarter of each tet's mass `ρ V` to each of its vertices [kg].
    pub fn lumped_masses(&self, density: Real) -> Vec<Real> {
        let mut mass = vec![0.0; self.vertices.len()];
        for (tet, volume) in self.tets.iter().zip(self.volumes()) {
            for &v in tet {
                mass[v] += 0.25 * density * volume;
            }
        }
        mass
    }

    /// The boundary: faces of exactly one tet, oriented outward, in tet order.
    pub fn boundary(&self) -> Vec<[usize; 3]> {
        let mut count: HashMap<[usize; 3], usize> = HashMap::new();
        for face in self.faces() {
            *count.entry(sorted(face)).or_default() += 1;
        }
        self.faces().filter(|face| count[&sorted(*face)] == 1).collect()
    }

    fn faces(&self) -> impl Iterator<Item = [usize; 3]> + '_ {
        self.tets.iter().flat_map(|tet| OUTWARD_FACES.iter().map(move |f| f.map(|k| tet[k])))
    }

    fn check_boundary(&self) -> Result<(), MeshError> {
        let mut count: HashMap<[usize; 3], usize> = HashMap::new();
        for face in self.faces() {
            *count.entry(sorted(face)).or_default() += 1;
        }
        let mut shared: Vec<([usize; 3], usize)> =
            count.iter().filter(|(_, c)| **c > 2).map(|(f, c)| (*f, *c)).collect();
        shared.sort();
        if let Some(&(face, tets)) = shared.first() {
            return Err(MeshError::NonManifoldFace { face, tets });
        }
        let mut edges: HashMap<[usize; 2], usize> = HashMap::new();
        for face in self.boundary() {
            for e in 0..3 {
                let (a, b) = (face[e], face[(e + 1) % 3]);
                *edges.entry([a.min(b), a.max(b)]).or_default() += 1;
            }
        }
        let mut open: Vec<([usize; 2], usize)> = edges.into_iter().filter(|(_, c)| *c != 2).collect();
        open.sort();
        match open.first() {
            Some(&(edge, faces)) => Err(MeshError::NonManifoldEdge { edge, faces }),
            None => Ok(()),
        }
    }
}

/// The shape of a mesh's tets: the smallest and largest dihedral angles [°] (70.5° for every angle of a
/// regular tet) and the largest aspect ratio, longest edge over `2√6` times the inradius (1 for a regular
/// tet, growing without bound for slivers and needles).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshQuality {
    pub min_dihedral_deg: Real,
    pub max_dihedral_deg: Real,
    pub max_aspect_ratio: Real,
}

impl TetMesh {
    /// The quality figures of the mesh (see [`MeshQuality`]).
    pub fn quality(&self) -> MeshQuality {
        let mut q = MeshQuality { min_dihedral_deg: 180.0, max_dihedral_deg: 0.0, max_aspect_ratio: 0.0 };
        for &tet in &self.tets {
            let x = tet.map(|v| self.vertices[v]);
            // Outward face normals, face k opposite vertex k.
            let normal = |f: [usize; 3]| (x[f[1]] - x[f[0]]).cross(x[f[2]] - x[f[0]]);
            let faces = OUTWARD_FACES.map(normal);
            let area: Real = faces.iter().map(|n| 0.5 * n.length()).sum();
            for k in 0..4 {
                for l in k + 1..4 {
                    let cos = faces[k].normalize().dot(faces[l].normalize()).clamp(-1.0, 1.0);
                    let dihedral = 180.0 - cos.acos().to_degrees();
                    q.min_dihedral_deg = q.min_dihedral_deg.min(dihedral);
                    q.max_dihedral_deg = q.max_dihedral_deg.max(dihedral);
                }
            }
            let inradius = 3.0 * signed_volume(&self.vertices, tet).abs() / area;
            let longest = longest_edge(&self.vertices, tet);
            q.max_aspect_ratio = q.max_aspect_ratio.max(longest / (2.0 * 6.0_f64.sqrt() * inradius));
        }
        q
    }
}

/// The central tet and four corner tets of a cube (corners `dx + 2 dy + 4 dz`), for cells of even parity;
/// odd cells use the mirror cut so neighbouring cells' face diagonals agree.
const FIVE_EVEN: [[usize; 4]; 5] = [[1, 2, 4, 7], [0, 1, 2, 4], [3, 1, 2, 7], [5, 1, 4, 7], [6, 2, 4, 7]];
const FIVE_ODD: [[usize; 4]; 5] = [[0, 3, 5, 6], [1, 0, 3, 5], [2, 0, 3, 6], [4, 0, 5, 6], [7, 3, 5, 6]];
/// Six tets along the diagonal 0 → 7, one per order of the three axes.
const SIX: [[usize; 4]; 6] = [[0, 1, 3, 7], [0, 1, 5, 7], [0, 2, 3, 7], [0, 2, 6, 7], [0, 4, 5, 7], [0, 4, 6, 7]];

/// `det[b − a, c − a, d − a] / 6` [m³].
pub fn signed_volume(vertices: &[DVec3], [a, b, c, d]: [usize; 4]) -> Real {
    let a = vertices[a];
    (vertices[b] - a).dot((vertices[c] - a).cross(vertices[d] - a)) / 6.0
}

fn longest_edge(vertices: &[DVec3], tet: [usize; 4]) -> Real {
    let mut longest: Real = 0.0;
    for i in 0..4 {
        for j in i + 1..4 {
            longest = longest.max((vertices[tet[i]] - vertices[tet[j]]).length());
        }
    }
    longest
}

fn sorted(mut face: [usize; 3]) -> [usize; 3] {
    face.sort_unstable();
    face
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_meshes_fill_the_box_with_positive_tets_and_a_closed_boundary() {
        for (split, per_cell) in [(HexSplit::Five, 5), (HexSplit::Six, 6)] {
            let mesh = TetMesh::boxed(DVec3::new(1.0, 0.2, 0.3), [5, 2, 3], DVec3::ZERO, split);
            assert_eq!(mesh.tets.len(), 30 * per_cell);
            assert_eq!(mesh.vertices.len(), 6 * 3 * 4);
            let volumes = mesh.volumes();
            assert!(volumes.iter().all(|v| *v > 0.0));
            assert!((volumes.iter().sum::<Real>() - 0.06).abs() < 1e-14);
            let checked = TetMesh::new(mesh.vertices.clone(), mesh.tets.clone()).expect("a box mesh is valid");
            // The boundary is the box's surface: 2 triangles per face cell.
            let boundary = checked.boundary();
            assert_eq!(boundary.len(), 2 * 2 * (5 * 2 + 2 * 3 + 5 * 3));
            // Outward: the divergence theorem gives the volume back, Σ (a · n) A / 3 = V.
            let volume: Real = boundary
                .iter()
                .map(|f| {
                    let [a, b, c] = f.map(|k| checked.vertices[k]);
                    a.dot((b - a).cross(c - a)) / 6.0
                })
                .sum();
            assert!((volume - 0.06).abs() < 1e-14, "{volume}");
        }
    }

    #[test]
    fn bad_meshes_name_the_element() {
        let v = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z, DVec3::ONE];
        let err = |tets: Vec<[usize; 4]>| TetMesh::new(v.clone(), tets).unwrap_err();
        assert_eq!(
            err(vec![[0, 1, 2, 7], [1, 2, 3, 4]]),
            MeshError::IndexOutOfRange { tet: 0, vertex: 7, vertex_count: 5 }
        );
        assert_eq!(err(vec![[0, 1, 1, 3]]), MeshError::RepeatedVertex { tet: 0, vertex: 1 });
        assert!(matches!(err(vec![[0, 1, 2, 3]]), MeshError::Unreferenced { vertex: 4, count: 1 }));
        assert!(matches!(err(vec![[0, 1, 2, 3], [1, 3, 2, 4]]), MeshError::Inverted { tet: 1, .. }));
        let flat = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)];
        assert!(matches!(TetMesh::new(flat, vec![[0, 1, 2, 3]]), Err(MeshError::Degenerate { tet: 0, .. })));
        // All inverted: turned around.
        let mesh = TetMesh::new(v[..4].to_vec(), vec![[0, 2, 1, 3]]).expect("reoriented");
        assert!(mesh.reoriented && mesh.volumes()[0] > 0.0);
        // Three tets on one face.
        let w = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z, -DVec3::Z, DVec3::new(0.3, 0.3, 0.5)];
        assert!(matches!(
            TetMesh::new(w, vec![[0, 1, 2, 3], [0, 2, 1, 4], [0, 1, 2, 5]]),
            Err(MeshError::NonManifoldFace { face: [0, 1, 2], tets: 3 })
        ));
    }
}
