//! Where the vertices of a grid cloth are: shared by the validator (a box pin must hold a vertex) and by
//! the builder, so both see the same positions.
//!
//! Vertex (i, j) of a `resolution[0] × resolution[1]` grid has index `j·nx + i` and sits at
//! `center + a_i u + b_j v` with `a_i = −size[0]/2 + i·size[0]/(nx − 1)` and `b_j` the same along `v`.
//! The in-plane axes `(u, v)` come from the coordinate axes of the normal's largest-magnitude component
//! (y: u = x, v = z; x: u = y, v = z; z: u = x, v = y), made orthogonal to the unit normal (Gram–Schmidt).

use crate::desc::GridDesc;

/// The in-plane axes `u`, `v` and the unit normal `n` of a grid whose plane has this normal: three
/// orthonormal unit vectors, `(u, v, n)`.
///
/// `u` and `v` start from the coordinate axes of the normal's largest-magnitude component (y: x and z;
/// x: y and z; z: x and y; a tie goes to the first of x, y, z); `u` is made orthogonal to `n`, then `v` to
/// `n` and `u`. For a normal along a coordinate axis (either sign) `u` and `v` are those axes exactly.
/// The normal is scaled by its largest component before it is normalised, so huge and tiny normals
/// (`[0, 1e308, 0]`, `[1e-320, 0, 0]`) work; a zero or non-finite normal (rejected by the validator) gives
/// NaN.
pub fn grid_axes(normal: [f64; 3]) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let largest = normal.iter().fold(0.0_f64, |m, c| m.max(c.abs()));
    let n = normalized(normal.map(|c| c / largest));
    // The first of x, y, z with the largest magnitude.
    let axis = (0..3).fold(0, |best, k| if n[k].abs() > n[best].abs() { k } else { best });
    let (eu, ev) = match axis {
        0 => (unit(1), unit(2)),
        1 => (unit(0), unit(2)),
        _ => (unit(0), unit(1)),
    };
    let u = normalized(sub(eu, scale(n, dot(eu, n))));
    let v = normalized(sub(sub(ev, scale(n, dot(ev, n))), scale(u, dot(ev, u))));
    (u, v, n)
}

/// The positions of the vertices of a grid, in index order (`j·nx + i`): `nx · ny` of them.
///
/// Meant for a validated grid (resolution ≥ 2 along both axes, at most 4 000 000 vertices; finite size,
/// center and non-zero normal). The offset along each axis is computed as `size · (i/(n − 1) − 1/2)`, the
/// same number as `−size/2 + i·size/(n − 1)` but exactly `±size/2` at the edges and 0 at the middle, so a
/// box pin written at an edge of the grid holds the edge's vertices. A resolution of 1 puts the vertices
/// on the center line of that axis; one below 1 gives no vertex.
pub fn grid_vertex_positions(grid: &GridDesc) -> Vec<[f64; 3]> {
    let (u, v, _) = grid_axes(grid.normal);
    let count = |r: i64| usize::try_from(r).unwrap_or(0);
    let (nx, ny) = (count(grid.resolution[0]), count(grid.resolution[1]));
    let offset = |k: usize, n: usize, size: f64| if n < 2 { 0.0 } else { size * (k as f64 / (n - 1) as f64 - 0.5) };
    let mut positions = Vec::with_capacity(nx.saturating_mul(ny));
    for j in 0..ny {
        let b = offset(j, ny, grid.size[1]);
        for i in 0..nx {
            let a = offset(i, nx, grid.size[0]);
            positions.push(std::array::from_fn(|k| grid.center[k] + a * u[k] + b * v[k]));
        }
    }
    positions
}

fn unit(k: usize) -> [f64; 3] {
    std::array::from_fn(|i| if i == k { 1.0 } else { 0.0 })
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    a.map(|c| c * s)
}

fn normalized(a: [f64; 3]) -> [f64; 3] {
    scale(a, 1.0 / dot(a, a).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|k| (a[k] - b[k]).abs() < 1e-12)
    }

    fn assert_orthonormal((u, v, n): ([f64; 3], [f64; 3], [f64; 3])) {
        for (a, b) in [(u, v), (u, n), (v, n)] {
            assert!(dot(a, b).abs() < 1e-12, "{a:?} · {b:?} = {}", dot(a, b));
        }
        for a in [u, v, n] {
            assert!((dot(a, a) - 1.0).abs() < 1e-12, "|{a:?}| = {}", dot(a, a).sqrt());
        }
    }

    #[test]
    fn axis_normals_take_the_coordinate_axes_exactly() {
        let (x, y, z) = (unit(0), unit(1), unit(2));
        let neg = |a: [f64; 3]| a.map(|c| -c);
        let cases = [
            ([0.0, 1.0, 0.0], (x, z, y)),
            ([0.0, -1.0, 0.0], (x, z, neg(y))),
            ([1.0, 0.0, 0.0], (y, z, x)),
            ([-1.0, 0.0, 0.0], (y, z, neg(x))),
            ([0.0, 0.0, 1.0], (x, y, z)),
            ([0.0, 0.0, -1.0], (x, y, neg(z))),
            // Not normalised: the same axes.
            ([0.0, 2.5, 0.0], (x, z, y)),
            ([0.0, 0.0, -1e308], (x, y, neg(z))),
            ([1e-320, 0.0, 0.0], (y, z, x)),
        ];
        for (normal, want) in cases {
            let got = grid_axes(normal);
            // Exactly, not only closely: `-0.0 == 0.0`.
            assert_eq!(got, want, "normal {normal:?}");
            assert_orthonormal(got);
        }
    }

    #[test]
    fn an_oblique_normal_takes_the_axes_of_its_largest_component_made_orthonormal() {
        // Largest component z: u from x, v from y.
        let normal = [1.0, -2.0, 3.0];
        let (u, v, n) = grid_axes(normal);
        assert_orthonormal((u, v, n));
        let len = 14.0_f64.sqrt();
        assert!(close(n, [1.0 / len, -2.0 / len, 3.0 / len]), "{n:?}");
        // u lies in the plane of x and n, on the side of +x; v has no other choice but ±(n × u), on the
        // side of +y.
        assert!(u[0] > 0.9 && dot(u, [0.0, 3.0, 2.0]).abs() < 1e-12, "{u:?}");
        assert!(v[1] > 0.0, "{v:?}");
        // Largest component y (negative): u from x, v from z.
        let (u, v, n) = grid_axes([0.3, -1.0, 0.2]);
        assert_orthonormal((u, v, n));
        assert!(u[0] > 0.9 && v[2] > 0.9 && n[1] < -0.9, "{u:?} {v:?} {n:?}");
        // A tie goes to the first axis: x, so u comes from y.
        let (u, v, n) = grid_axes([1.0, 1.0, 0.0]);
        assert_orthonormal((u, v, n));
        assert!(close(u, [-(0.5_f64.sqrt()), 0.5_f64.sqrt(), 0.0]) && close(v, [0.0, 0.0, 1.0]), "{u:?} {v:?}");
        // A zero normal has no axes.
        assert!(grid_axes([0.0; 3]).2.iter().all(|c| c.is_nan()));
    }

    #[test]
    fn vertices_are_in_index_order_j_nx_plus_i() {
        let grid = GridDesc { size: [2.0, 1.0], resolution: [3, 2], center: [1.0, 2.0, 3.0], normal: [0.0, 1.0, 0.0] };
        let p = grid_vertex_positions(&grid);
        assert_eq!(
            p,
            [[0.0, 2.0, 2.5], [1.0, 2.0, 2.5], [2.0, 2.0, 2.5], [0.0, 2.0, 3.5], [1.0, 2.0, 3.5], [2.0, 2.0, 3.5]]
        );
        // Normal z: i along x, j along y.
        let grid = GridDesc { size: [1.0, 0.5], resolution: [2, 3], center: [0.0; 3], normal: [0.0, 0.0, -1.0] };
        let p = grid_vertex_positions(&grid);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], [-0.5, -0.25, 0.0]);
        assert_eq!(p[1], [0.5, -0.25, 0.0]);
        assert_eq!(p[2], [-0.5, 0.0, 0.0]);
        assert_eq!(p[5], [0.5, 0.25, 0.0]);
        // Normal x: i along y, j along z.
        let grid = GridDesc { size: [1.0, 2.0], resolution: [2, 2], center: [5.0, 0.0, 0.0], normal: [1.0, 0.0, 0.0] };
        assert_eq!(
            grid_vertex_positions(&grid),
            [[5.0, -0.5, -1.0], [5.0, 0.5, -1.0], [5.0, -0.5, 1.0], [5.0, 0.5, 1.0]]
        );
    }

    #[test]
    fn edges_are_exact_and_oblique_grids_keep_their_size() {
        // 0.1 · 9 / 9 is not 0.1 in floating point; the edges still land on ±size/2 exactly.
        let grid = GridDesc { size: [0.3, 0.7], resolution: [10, 7], center: [0.0; 3], normal: [0.0, 1.0, 0.0] };
        let p = grid_vertex_positions(&grid);
        assert_eq!((p[0][0], p[9][0], p[0][2], p[69][2]), (-0.15, 0.15, -0.35, 0.35));
        let grid = GridDesc { size: [2.0, 1.0], resolution: [5, 3], center: [1.0, 1.0, 1.0], normal: [1.0, 2.0, 3.0] };
        let p = grid_vertex_positions(&grid);
        let (u, v, n) = grid_axes(grid.normal);
        let d = |a: [f64; 3], b: [f64; 3]| dot(sub(a, b), sub(a, b)).sqrt();
        assert!((d(p[0], p[4]) - 2.0).abs() < 1e-12 && (d(p[0], p[10]) - 1.0).abs() < 1e-12);
        assert!(close(sub(p[1], p[0]), scale(u, 0.5)) && close(sub(p[5], p[0]), scale(v, 0.5)));
        assert!(p.iter().all(|&x| dot(sub(x, grid.center), n).abs() < 1e-12), "every vertex in the plane");
        assert!(close(p[7], grid.center), "the middle vertex at the center");
    }
}
