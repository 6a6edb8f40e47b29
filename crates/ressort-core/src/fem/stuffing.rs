//! Tetrahedralization of a closed surface by isosurface stuffing (Labelle & Shewchuk 2007, "Isosurface
//! stuffing: fast tetrahedral meshes with good dihedral angles").
//!
//! 1. A body-centred cubic lattice covers the surface: black vertices at the corners of cubes of edge `h`,
//!    red ones at their centres. Each BCC tet joins a red–red edge (length `h`) to a black–black edge that
//!    crosses it (length `h`), by four short edges (`√3/2 h`).
//! 2. Each lattice vertex gets the sign of `f = −φ` (φ the surface's signed distance): `+` inside, `−`
//!    outside. An edge whose ends differ in sign is cut where it crosses the surface.
//! 3. Warping: a vertex closer to a cut point on one of its edges than `α` times that edge's length
//!    (α = 0.24999 on long edges, 0.41189 on short ones, the paper's values) moves to the nearest such cut
//!    point and becomes `0` (on the surface); the cut points on its edges go.
//! 4. Stencils: each BCC tet keeps its inside part, the hull of its `+` and `0` vertices and its cut points —
//!    the whole tet, one smaller tet, a pyramid (2 tets) or a prism (3 tets). Quadrilateral faces are split
//!    by the diagonal through their vertex of smallest index, the same choice on both sides of a face, and
//!    prisms by Dompierre et al.'s rule (1999, "How to subdivide pyramids, prisms and hexahedra into
//!    tetrahedra"), which the smallest-index diagonals always admit.
//!
//! The paper proves dihedral angles between 10.7° and 164.8° with its own parity rule for the diagonals;
//! this smallest-index rule keeps the mesh conforming without that proof, so the quality is measured
//! ([`crate::fem::mesh::MeshQuality`]) and reported for every mesh made.

use std::collections::HashMap;

use crate::collide::TriangleMesh;
use crate::fem::mesh::{signed_volume, MeshError, TetMesh};
use crate::math::{DVec3, Real};

/// Warping thresholds of the paper: a vertex within `α ℓ` of a cut point on an edge of length `ℓ` snaps.
const ALPHA_LONG: Real = 0.24999;
const ALPHA_SHORT: Real = 0.41189;

/// Lattice cells of margin around the surface's bounding box.
const MARGIN: usize = 1;

/// Most lattice cells along the longest side.
pub const MAX_RESOLUTION: usize = 400;

/// Why a surface could not be filled.
#[derive(Clone, Debug, PartialEq)]
pub enum StuffingError {
    /// The surface has a boundary (an edge on one triangle): it bounds no solid.
    NotClosed,
    /// The resolution is below 1 or above [`MAX_RESOLUTION`].
    Resolution(usize),
    /// The lattice is too coarse to hold any tet inside the surface.
    Empty,
    /// The result failed the mesh checks (a defect of the surface, such as self-intersections).
    Mesh(MeshError),
}

impl std::fmt::Display for StuffingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NotClosed => {
                write!(f, "the surface is not closed (an edge lies on one triangle): it bounds no solid")
            }
            Self::Resolution(r) => write!(f, "resolution {r} is not valid; use 1 to {MAX_RESOLUTION} lattice cells"),
            Self::Empty => {
                write!(f, "no tet fits inside the surface at this resolution: raise the resolution")
            }
            Self::Mesh(e) => write!(f, "the filled mesh is not valid ({e}): check the surface for self-intersections"),
        }
    }
}

impl std::error::Error for StuffingError {}

/// Fills the closed `surface` with tets from a BCC lattice of `resolution` cells along the longest side of
/// its bounding box.
pub fn stuff(surface: &TriangleMesh, resolution: usize) -> Result<TetMesh, StuffingError> {
    if !surface.is_closed() {
        return Err(StuffingError::NotClosed);
    }
    if resolution == 0 || resolution > MAX_RESOLUTION {
        return Err(StuffingError::Resolution(resolution));
    }
    let lattice = Lattice::around(surface.bounds(), resolution);
    let mut position = lattice.positions();
    let mut value: Vec<Sign> = position.iter().map(|&x| Sign::of(-surface.distance(x).0)).collect();
    let bcc = lattice.tets();
    let edges = lattice.edges(&bcc);
    let mut cuts = Cuts::default();
    for (&edge, &long) in &edges {
        if let Some(c) = cut_point(surface, &position, &value, edge) {
            cuts.insert(edge, c, long);
        }
    }
    warp(&mut position, &mut value, &mut cuts, &edges);
    // Cut points become vertices after the lattice's, in edge order.
    let mut cut_index: HashMap<[usize; 2], usize> = HashMap::new();
    let mut sorted: Vec<_> = cuts.points.iter().collect();
    sorted.sort_by_key(|(edge, _)| **edge);
    for (edge, &(point, _)) in sorted {
        cut_index.insert(*edge, position.len());
        position.push(point);
    }
    let mut tets = Vec::new();
    for tet in &bcc {
        fill(*tet, &value, &cut_index, &mut tets);
    }
    finish(position, tets)
}

/// Turns every tet positive, leaves out the flat ones the stencils can make where warped vertices meet, and
/// keeps a mesh with a manifold boundary: where the lattice is too coarse for a thin part of the surface,
/// pieces of it may touch along an edge only; the smallest tets on such edges go until none is left, and
/// only the largest piece (by volume) that shares faces is kept. The vertices the tets use are renumbered
/// in order of first use.
fn finish(position: Vec<DVec3>, tets: Vec<[usize; 4]>) -> Result<TetMesh, StuffingError> {
    if tets.is_empty() {
        return Err(StuffingError::Empty);
    }
    let scale = tets.iter().map(|t| (position[t[0]] - position[t[1]]).length()).fold(0.0, Real::max);
    let mut kept = Vec::with_capacity(tets.len());
    for mut tet in tets {
        let volume = signed_volume(&position, tet);
        if volume.abs() <= 1e-6 * scale.powi(3) {
            continue;
        }
        if volume < 0.0 {
            tet.swap(2, 3);
        }
        kept.push(tet);
    }
    for _ in 0..MANIFOLD_ROUNDS {
        kept = largest_piece(&position, kept);
        let bad = non_manifold_edges(&kept);
        if bad.is_empty() {
            break;
        }
        // On each bad edge, the smallest of its tets goes.
        let mut drop = vec![false; kept.len()];
        let mut smallest: HashMap<[usize; 2], (Real, usize)> = HashMap::new();
        for (t, tet) in kept.iter().enumerate() {
            for a in 0..4 {
                for b in a + 1..4 {
                    let edge = [tet[a].min(tet[b]), tet[a].max(tet[b])];
                    if bad.contains(&edge) {
                        let volume = signed_volume(&position, *tet);
                        let entry = smallest.entry(edge).or_insert((volume, t));
                        if volume < entry.0 {
                            *entry = (volume, t);
                        }
                    }
                }
            }
        }
        for (_, t) in smallest.into_values() {
            drop[t] = true;
        }
        kept = kept.into_iter().zip(drop).filter(|(_, d)| !d).map(|(t, _)| t).collect();
    }
    if kept.is_empty() {
        return Err(StuffingError::Empty);
    }
    let mut renumber = vec![usize::MAX; position.len()];
    let mut vertices = Vec::new();
    for tet in &mut kept {
        for v in tet.iter_mut() {
            if renumber[*v] == usize::MAX {
                renumber[*v] = vertices.len();
                vertices.push(position[*v]);
            }
            *v = renumber[*v];
        }
    }
    TetMesh::new(vertices, kept).map_err(StuffingError::Mesh)
}

/// Rounds of removing tets on non-manifold boundary edges before giving up (the mesh check then names the
/// edge left).
const MANIFOLD_ROUNDS: usize = 20;

/// The boundary edges (sorted ends) that lie on other than two boundary faces.
fn non_manifold_edges(tets: &[[usize; 4]]) -> std::collections::HashSet<[usize; 2]> {
    let mut faces: HashMap<[usize; 3], ([usize; 3], usize)> = HashMap::new();
    for tet in tets {
        for f in crate::fem::mesh::OUTWARD_FACES {
            let face = f.map(|k| tet[k]);
            let mut key = face;
            key.sort_unstable();
            faces.entry(key).or_insert((face, 0)).1 += 1;
        }
    }
    let mut edges: HashMap<[usize; 2], usize> = HashMap::new();
    for (face, count) in faces.values() {
        if *count == 1 {
            for e in 0..3 {
                let (a, b) = (face[e], face[(e + 1) % 3]);
                *edges.entry([a.min(b), a.max(b)]).or_default() += 1;
            }
        }
    }
    edges.into_iter().filter(|(_, c)| *c != 2).map(|(e, _)| e).collect()
}

/// The tets of the face-connected piece of largest volume, in their order.
fn largest_piece(position: &[DVec3], tets: Vec<[usize; 4]>) -> Vec<[usize; 4]> {
    let mut by_face: HashMap<[usize; 3], Vec<usize>> = HashMap::new();
    for (t, tet) in tets.iter().enumerate() {
        for f in crate::fem::mesh::OUTWARD_FACES {
            let mut key = f.map(|k| tet[k]);
            key.sort_unstable();
            by_face.entry(key).or_default().push(t);
        }
    }
    let mut piece = vec![usize::MAX; tets.len()];
    let mut volumes = Vec::new();
    for start in 0..tets.len() {
        if piece[start] != usize::MAX {
            continue;
        }
        let id = volumes.len();
        let mut volume = 0.0;
        let mut stack = vec![start];
        piece[start] = id;
        while let Some(t) = stack.pop() {
            volume += signed_volume(position, tets[t]);
            for f in crate::fem::mesh::OUTWARD_FACES {
                let mut key = f.map(|k| tets[t][k]);
                key.sort_unstable();
                for &u in &by_face[&key] {
                    if piece[u] == usize::MAX {
                        piece[u] = id;
                        stack.push(u);
                    }
                }
            }
        }
        volumes.push(volume);
    }
    let best = (0..volumes.len()).max_by(|&a, &b| volumes[a].total_cmp(&volumes[b]).then(b.cmp(&a))).unwrap_or(0);
    tets.into_iter().zip(piece).filter(|(_, p)| *p == best).map(|(t, _)| t).collect()
}

/// A vertex's side of the surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sign {
    Inside,
    On,
    Outside,
}

impl Sign {
    fn of(f: Real) -> Self {
        if f > 0.0 {
            Self::Inside
        } else if f < 0.0 {
            Self::Outside
        } else {
            Self::On
        }
    }
}

/// The BCC lattice: `n + 1` black vertices per axis at `origin + h (i, j, k)`, `n` red ones per axis at the
/// cube centres.
struct Lattice {
    origin: DVec3,
    h: Real,
    n: [usize; 3],
}

impl Lattice {
    fn around((low, high): (DVec3, DVec3), resolution: usize) -> Self {
        let size = high - low;
        let h = size.max_element() / resolution as Real;
        let cells = |s: Real| (s / h).ceil().max(1.0) as usize + 2 * MARGIN;
        let n = [cells(size.x), cells(size.y), cells(size.z)];
        let span = DVec3::new(n[0] as Real, n[1] as Real, n[2] as Real) * h;
        Self { origin: low + 0.5 * (size - span), h, n }
    }

    fn black(&self, i: usize, j: usize, k: usize) -> usize {
        (k * (self.n[1] + 1) + j) * (self.n[0] + 1) + i
    }

    fn black_count(&self) -> usize {
        (self.n[0] + 1) * (self.n[1] + 1) * (self.n[2] + 1)
    }

    fn red(&self, i: usize, j: usize, k: usize) -> usize {
        self.black_count() + (k * self.n[1] + j) * self.n[0] + i
    }

    fn positions(&self) -> Vec<DVec3> {
        let mut out = Vec::with_capacity(self.black_count() + self.n[0] * self.n[1] * self.n[2]);
        let at = |i: usize, j: usize, k: usize, offset: Real| {
            self.origin + self.h * (DVec3::new(i as Real, j as Real, k as Real) + DVec3::splat(offset))
        };
        for k in 0..=self.n[2] {
            for j in 0..=self.n[1] {
                for i in 0..=self.n[0] {
                    out.push(at(i, j, k, 0.0));
                }
            }
        }
        for k in 0..self.n[2] {
            for j in 0..self.n[1] {
                for i in 0..self.n[0] {
                    out.push(at(i, j, k, 0.5));
                }
            }
        }
        out
    }

    /// Every BCC tet: for each pair of neighbouring cube centres, the four tets joining their edge to the
    /// edges of the square face between the two cubes.
    fn tets(&self) -> Vec<[usize; 4]> {
        let [nx, ny, nz] = self.n;
        let mut tets = Vec::new();
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let centre = [i, j, k];
                    for axis in 0..3 {
                        let mut next = centre;
                        next[axis] += 1;
                        if next[axis] >= self.n[axis] {
                            continue;
                        }
                        let (r1, r2) = (self.red(i, j, k), self.red(next[0], next[1], next[2]));
                        // The square between the cubes: corners at `next` along `axis`, 0/1 along the others.
                        let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
                        let corner = |a: usize, b: usize| {
                            let mut c = next;
                            c[u] += a;
                            c[w] += b;
                            self.black(c[0], c[1], c[2])
                        };
                        let square = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
                        for e in 0..4 {
                            tets.push([r1, r2, square[e], square[(e + 1) % 4]]);
                        }
                    }
                }
            }
        }
        tets
    }

    /// Every edge of the tets (sorted ends) and whether it is long (red–red or black–black).
    fn edges(&self, tets: &[[usize; 4]]) -> HashMap<[usize; 2], bool> {
        let blacks = self.black_count();
        let mut edges = HashMap::new();
        for t in tets {
            for a in 0..4 {
                for b in a + 1..4 {
                    let (p, q) = (t[a].min(t[b]), t[a].max(t[b]));
                    edges.insert([p, q], (p < blacks) == (q < blacks));
                }
            }
        }
        edges
    }
}

/// The cut points of edges whose ends are on opposite sides, with whether each edge is long.
#[derive(Default)]
struct Cuts {
    points: HashMap<[usize; 2], (DVec3, bool)>,
}

impl Cuts {
    fn insert(&mut self, edge: [usize; 2], point: DVec3, long: bool) {
        self.points.insert(edge, (point, long));
    }
}

/// Where the edge crosses the surface (from its inside end towards its outside end), if its ends are on
/// opposite sides.
fn cut_point(surface: &TriangleMesh, x: &[DVec3], value: &[Sign], [a, b]: [usize; 2]) -> Option<DVec3> {
    let (inside, outside) = match (value[a], value[b]) {
        (Sign::Inside, Sign::Outside) => (a, b),
        (Sign::Outside, Sign::Inside) => (b, a),
        _ => return None,
    };
    let crossing = surface.first_crossing(x[inside], x[outside]).map(|(p, _)| p);
    // A crossing missed by round-off at a vertex or edge of the surface: the edge's midpoint.
    Some(crossing.unwrap_or(0.5 * (x[inside] + x[outside])))
}

/// Moves each violated vertex (in index order) to its nearest violating cut point, where it is on the
/// surface; the cut points of its edges go.
fn warp(x: &mut [DVec3], value: &mut [Sign], cuts: &mut Cuts, edges: &HashMap<[usize; 2], bool>) {
    let mut incident: Vec<Vec<[usize; 2]>> = vec![Vec::new(); x.len()];
    let mut sorted: Vec<[usize; 2]> = edges.keys().copied().collect();
    sorted.sort_unstable();
    for edge in sorted {
        incident[edge[0]].push(edge);
        incident[edge[1]].push(edge);
    }
    for v in 0..x.len() {
        let mut nearest: Option<(Real, DVec3)> = None;
        for edge in &incident[v] {
            let Some(&(point, long)) = cuts.points.get(edge) else { continue };
            let other = if edge[0] == v { edge[1] } else { edge[0] };
            let length = (x[other] - x[v]).length();
            let distance = (point - x[v]).length();
            let alpha = if long { ALPHA_LONG } else { ALPHA_SHORT };
            if distance < alpha * length && nearest.is_none_or(|(d, _)| distance < d) {
                nearest = Some((distance, point));
            }
        }
        if let Some((_, point)) = nearest {
            x[v] = point;
            value[v] = Sign::On;
            for edge in &incident[v] {
                cuts.points.remove(edge);
            }
        }
    }
}

/// The inside part of BCC tet `tet` as tets, by the stencils of the module documentation.
fn fill(tet: [usize; 4], value: &[Sign], cut: &HashMap<[usize; 2], usize>, out: &mut Vec<[usize; 4]>) {
    let pick = |s: Sign| tet.iter().copied().filter(|&v| value[v] == s).collect::<Vec<_>>();
    let (inside, on, outside) = (pick(Sign::Inside), pick(Sign::On), pick(Sign::Outside));
    if inside.is_empty() {
        return;
    }
    if outside.is_empty() {
        out.push(tet);
        return;
    }
    let c = |p: usize, n: usize| cut[&[p.min(n), p.max(n)]];
    match (inside.len(), outside.len()) {
        // One vertex inside: the tet of it, the vertices on the surface and the cut points.
        (1, _) => {
            let p = inside[0];
            let mut small = vec![p];
            small.extend(&on);
            small.extend(outside.iter().map(|&n| c(p, n)));
            out.push([small[0], small[1], small[2], small[3]]);
        }
        // Two inside, one on, one outside: a pyramid on the quad (p₁, p₂, c₂, c₁) with apex the vertex on.
        (2, 1) => {
            let (p1, p2, z, n) = (inside[0], inside[1], on[0], outside[0]);
            let (c1, c2) = (c(p1, n), c(p2, n));
            let [t1, t2] = split_quad([p1, p2, c2, c1]);
            out.push([z, t1[0], t1[1], t1[2]]);
            out.push([z, t2[0], t2[1], t2[2]]);
        }
        // Two inside, two outside: a prism between (p₁, c₁₁, c₁₂) and (p₂, c₂₁, c₂₂).
        (2, 2) => {
            let (p1, p2, n1, n2) = (inside[0], inside[1], outside[0], outside[1]);
            out.extend(split_prism([p1, c(p1, n1), c(p1, n2)], [p2, c(p2, n1), c(p2, n2)]));
        }
        // Three inside, one outside: a prism between the inside face and its three cut points.
        (3, 1) => {
            let n = outside[0];
            out.extend(split_prism(
                [inside[0], inside[1], inside[2]],
                [c(inside[0], n), c(inside[1], n), c(inside[2], n)],
            ));
        }
        _ => unreachable!("a tet has four vertices"),
    }
}

/// The quad `[a, b, c, d]` (in cyclic order) as two triangles, split by the diagonal through its vertex of
/// smallest index.
fn split_quad(q: [usize; 4]) -> [[usize; 3]; 2] {
    let first = (0..4).min_by_key(|&k| q[k]).unwrap_or(0);
    let r = |k: usize| q[(first + k) % 4];
    [[r(0), r(1), r(2)], [r(0), r(2), r(3)]]
}

/// The prism with bottom `a` and top `b` (lateral edges `aₖ bₖ`) as three tets whose quad faces are split
/// through their smallest vertex (Dompierre et al. 1999, table 2).
fn split_prism(a: [usize; 3], b: [usize; 3]) -> [[usize; 4]; 3] {
    // Relabel so a₀ is the prism's smallest vertex: swap bottom and top, then rotate.
    let (mut a, mut b) = (a, b);
    if b.iter().min() < a.iter().min() {
        std::mem::swap(&mut a, &mut b);
    }
    let k = (0..3).min_by_key(|&k| a[k]).unwrap_or(0);
    let a = [a[k], a[(k + 1) % 3], a[(k + 2) % 3]];
    let b = [b[k], b[(k + 1) % 3], b[(k + 2) % 3]];
    // The faces through a₀ are split through a₀; the opposite face (a₁, a₂, b₂, b₁) through its smallest.
    let smallest = *[a[1], a[2], b[1], b[2]].iter().min().unwrap_or(&a[1]);
    if smallest == a[1] || smallest == b[2] {
        [[a[0], a[1], a[2], b[2]], [a[0], a[1], b[2], b[1]], [a[0], b[1], b[2], b[0]]]
    } else {
        [[a[0], a[1], a[2], b[1]], [a[0], a[2], b[2], b[1]], [a[0], b[1], b[2], b[0]]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit sphere as an icosphere subdivided `levels` times.
    pub(crate) fn icosphere(levels: usize) -> TriangleMesh {
        let t = (1.0 + 5.0_f64.sqrt()) / 2.0;
        let mut v: Vec<DVec3> = [
            [-1.0, t, 0.0],
            [1.0, t, 0.0],
            [-1.0, -t, 0.0],
            [1.0, -t, 0.0],
            [0.0, -1.0, t],
            [0.0, 1.0, t],
            [0.0, -1.0, -t],
            [0.0, 1.0, -t],
            [t, 0.0, -1.0],
            [t, 0.0, 1.0],
            [-t, 0.0, -1.0],
            [-t, 0.0, 1.0],
        ]
        .iter()
        .map(|p| DVec3::from_array(*p).normalize())
        .collect();
        let mut f: Vec<[u32; 3]> = vec![
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        for _ in 0..levels {
            let mut mid = HashMap::new();
            let mut next = Vec::new();
            let mut midpoint = |a: u32, b: u32, v: &mut Vec<DVec3>| -> u32 {
                *mid.entry([a.min(b), a.max(b)]).or_insert_with(|| {
                    v.push(((v[a as usize] + v[b as usize]) * 0.5).normalize());
                    (v.len() - 1) as u32
                })
            };
            for [a, b, c] in f {
                let (ab, bc, ca) = (midpoint(a, b, &mut v), midpoint(b, c, &mut v), midpoint(c, a, &mut v));
                next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
            }
            f = next;
        }
        TriangleMesh::new(v, f).expect("an icosphere is a closed surface")
    }

    #[test]
    fn a_sphere_is_filled_with_well_shaped_tets_of_its_volume() {
        let sphere = icosphere(4);
        let mesh = stuff(&sphere, 10).expect("a sphere can be filled");
        let volume: Real = mesh.volumes().iter().sum();
        let exact = 4.0 / 3.0 * std::f64::consts::PI;
        assert!((volume - exact).abs() < 0.03 * exact, "volume {volume} vs {exact}");
        // Every boundary vertex lies on the sphere (warped or cut), every interior one inside it.
        for face in mesh.boundary() {
            for v in face {
                let r = mesh.vertices[v].length();
                assert!((r - 1.0).abs() < 0.01, "boundary vertex {v} at radius {r}");
            }
        }
        let q = mesh.quality();
        assert!(q.min_dihedral_deg > 8.0 && q.max_dihedral_deg < 168.0, "{q:?}");
    }
}
