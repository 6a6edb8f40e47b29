//! A fine surface carried by a coarse tet mesh: each surface vertex is an affine combination of the four
//! vertices of one tet, `x = Σₐ wₐ xₐ` with its barycentric weights at rest (the tet that contains it, or the
//! nearest one for a vertex just outside the mesh, whose weights then extrapolate). The solid is simulated
//! coarse and drawn fine.

use crate::fem::mesh::TetMesh;
use crate::math::{DMat3, DVec3, Real};

/// Each embedded point's tet and barycentric weights.
#[derive(Clone, Debug, PartialEq)]
pub struct Embedding {
    pub tet: Vec<usize>,
    pub weights: Vec<[Real; 4]>,
}

impl Embedding {
    /// Embeds `points` in `mesh` at rest.
    pub fn new(mesh: &TetMesh, points: &[DVec3]) -> Self {
        let grid = TetGrid::new(mesh);
        let (tet, weights) = points.iter().map(|&p| grid.locate(mesh, p)).unzip();
        Self { tet, weights }
    }

    /// The embedded points when the mesh's vertices are at `x`.
    pub fn positions(&self, tets: &[[usize; 4]], x: &[DVec3]) -> Vec<DVec3> {
        self.tet
            .iter()
            .zip(&self.weights)
            .map(|(&t, w)| tets[t].iter().zip(w).map(|(&v, &wv)| x[v] * wv).sum())
            .collect()
    }
}

/// `(w₀, w₁, w₂, w₃)` of `p` in tet `t`: `p = Σ wₐ xₐ`, `Σ wₐ = 1`.
fn barycentric(mesh: &TetMesh, t: usize, p: DVec3) -> [Real; 4] {
    let [a, b, c, d] = mesh.tets[t].map(|v| mesh.vertices[v]);
    let l = DMat3::from_cols(b - a, c - a, d - a).inverse() * (p - a);
    [1.0 - l.x - l.y - l.z, l.x, l.y, l.z]
}

/// Tets binned by the cells of a uniform grid their bounding boxes touch.
struct TetGrid {
    low: DVec3,
    cell: Real,
    dims: [usize; 3],
    bins: Vec<Vec<usize>>,
}

impl TetGrid {
    fn new(mesh: &TetMesh) -> Self {
        let low = mesh.vertices.iter().fold(DVec3::INFINITY, |a, b| a.min(*b));
        let high = mesh.vertices.iter().fold(DVec3::NEG_INFINITY, |a, b| a.max(*b));
        let volume = (high - low).max(DVec3::splat(Real::MIN_POSITIVE)).element_product();
        // About two tets a cell.
        let cell = (2.0 * volume / mesh.tets.len() as Real).cbrt().max(1e-12);
        let dims = ((high - low) / cell).to_array().map(|d| d.floor() as usize + 1);
        let mut grid = Self { low, cell, dims, bins: vec![Vec::new(); dims[0] * dims[1] * dims[2]] };
        for (t, tet) in mesh.tets.iter().enumerate() {
            let lo = tet.iter().fold(DVec3::INFINITY, |a, &v| a.min(mesh.vertices[v]));
            let hi = tet.iter().fold(DVec3::NEG_INFINITY, |a, &v| a.max(mesh.vertices[v]));
            let (a, b) = (grid.cell_of(lo), grid.cell_of(hi));
            for k in a[2]..=b[2] {
                for j in a[1]..=b[1] {
                    for i in a[0]..=b[0] {
                        let bin = grid.bin(i, j, k);
                        grid.bins[bin].push(t);
                    }
                }
            }
        }
        grid
    }

    fn cell_of(&self, p: DVec3) -> [usize; 3] {
        let c = ((p - self.low) / self.cell).to_array();
        std::array::from_fn(|a| (c[a].max(0.0).floor() as usize).min(self.dims[a] - 1))
    }

    fn bin(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.dims[1] + j) * self.dims[0] + i
    }

    /// The tet holding `p` (the largest smallest weight among the tets near it, so a point outside every
    /// tet takes the one it is least outside of), and its weights.
    fn locate(&self, mesh: &TetMesh, p: DVec3) -> (usize, [Real; 4]) {
        let centre = self.cell_of(p);
        let mut best: Option<(Real, usize, [Real; 4])> = None;
        for reach in 0..=self.dims.iter().copied().max().unwrap_or(1) {
            let range = |a: usize| centre[a].saturating_sub(reach)..=(centre[a] + reach).min(self.dims[a] - 1);
            for k in range(2) {
                for j in range(1) {
                    for i in range(0) {
                        for &t in &self.bins[self.bin(i, j, k)] {
                            let w = barycentric(mesh, t, p);
                            let worst = w.iter().copied().fold(Real::INFINITY, Real::min);
                            if best.is_none_or(|(b, bt, _)| worst > b || (worst == b && t < bt)) {
                                best = Some((worst, t, w));
                            }
                        }
                    }
                }
            }
            // Inside a tet, or candidates found after looking one ring further than the first ones.
            if let Some((worst, t, w)) = best {
                if worst >= -1e-12 || reach >= 1 {
                    return (t, w);
                }
            }
        }
        let (_, t, w) = best.expect("a checked mesh has tets");
        (t, w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fem::mesh::HexSplit;

    #[test]
    fn embedded_points_follow_an_affine_motion_exactly() {
        let mesh = TetMesh::boxed(DVec3::ONE, [3, 3, 3], DVec3::ZERO, HexSplit::Five);
        let points = vec![DVec3::new(0.1, 0.2, -0.3), DVec3::new(0.49, -0.49, 0.0), DVec3::new(0.55, 0.0, 0.0)];
        let embedding = Embedding::new(&mesh, &points);
        let a = DMat3::from_cols(DVec3::new(1.1, 0.2, 0.0), DVec3::new(-0.1, 0.9, 0.3), DVec3::new(0.0, 0.1, 1.2));
        let moved: Vec<DVec3> = mesh.vertices.iter().map(|x| a * *x + DVec3::X).collect();
        for (p, q) in points.iter().zip(embedding.positions(&mesh.tets, &moved)) {
            assert!((a * *p + DVec3::X - q).length() < 1e-12, "{p} went to {q}");
        }
        // Inside points have weights in [0, 1]; the one outside the box extrapolates.
        assert!(embedding.weights[0].iter().all(|w| (-1e-12..=1.0 + 1e-12).contains(w)));
        assert!(embedding.weights[2].iter().any(|w| *w < 0.0));
    }
}
