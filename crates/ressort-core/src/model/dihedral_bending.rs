//! Bending by the dihedral angle across every interior edge of a triangle mesh: the discrete-shells energy
//! of Grinspun, Hirani, Desbrun & Schröder (2003), with the angle's gradient of Blondel & Karplus (1996).
//!
//! For the edge `x₀x₁` between the triangles `x₀x₁x₂` and `x₀x₁x₃`, with `F = x₂ − x₀`, `G = x₀ − x₁`,
//! `H = x₃ − x₁`, the normals `A = F × G`, `B = H × G` and the dihedral angle
//!
//! ```text
//! φ = atan2((B × A)·G/|G|, A·B)
//! ∂φ/∂x₂ = −|G|/|A|² A              ∂φ/∂x₃ = |G|/|B|² B
//! ∂φ/∂x₀ = (|G|/|A|² + F·G/(|A|²|G|)) A − H·G/(|B|²|G|) B
//! ∂φ/∂x₁ = −F·G/(|A|²|G|) A + (H·G/(|B|²|G|) − |G|/|B|²) B
//! E = ½ k Σₑ w (φ − φ̄)²,   w = 3 |ē|² / (Ā₀ + Ā₁)      (rest length ē and rest areas Ā of the edge)
//! ```
//! `φ − φ̄` is taken in (−π, π]. Unlike the quadratic model this holds for any rest shape (a curved shell
//! keeps its folds) and for large folds, where `(φ − φ̄)²` grows as the angle itself, not as its sine; its
//! small-fold limit from a flat rest state is the quadratic model's `½ k · 3|e|²θ²/(A₀ + A₁)`. The price is a
//! stiffness that depends on the state and is not definite:
//! `K = k w (∇φ ∇φᵀ + (φ − φ̄) ∇²φ)` — the exact one, `∇²φ` by forward-mode differentiation of the
//! gradient above ([`super::dual`]); implicit Euler's definite mode keeps `k w ∇φ ∇φᵀ` (Gauss–Newton),
//! positive semi-definite. A stencil whose triangle has collapsed (`|A|` or `|B|` zero) exerts nothing.

use ressort_sparse::BlockPattern;

use super::bending::{stencil_couplings, stencil_slots};
use super::dual::{Dual12, Scalar, Vec3};
use crate::force_model::{ForceContext, ForceJacobian, ForceModel, JacobianMode};
use crate::math::{outer, DMat3, DVec3, Real};
use crate::state::State;

#[derive(Clone, Debug, PartialEq)]
struct Stencil {
    vertices: [usize; 4],
    rest_angle: Real,
    /// `k w` [N·m].
    weight: Real,
    slots: [[usize; 4]; 4],
}

/// The dihedral-angle bending model over the interior edges of a mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct DihedralBending {
    stencils: Vec<Stencil>,
}

/// `φ` and `∂φ/∂xᵢ` for the stencil `[x₀, x₁, x₂, x₃]` (module documentation), or `None` when a triangle of it
/// has no area.
fn dihedral<T: Scalar>(x: [Vec3<T>; 4]) -> Option<(T, [Vec3<T>; 4])> {
    let [x0, x1, x2, x3] = x;
    let (f, g, h) = (x2 - x0, x0 - x1, x3 - x1);
    let (a, b) = (f.cross(g), h.cross(g));
    let (aa, bb, gg) = (a.dot(a), b.dot(b), g.dot(g));
    if !(aa.value() > 0.0 && bb.value() > 0.0 && gg.value() > 0.0) {
        return None;
    }
    let gl = gg.sqrt();
    let phi = T::atan2(b.cross(a).dot(g) / gl, a.dot(b));
    let (fg, hg) = (f.dot(g) / (aa * gl), h.dot(g) / (bb * gl));
    let d2 = a.scale(-gl / aa);
    let d3 = b.scale(gl / bb);
    let d0 = a.scale(gl / aa + fg) - b.scale(hg);
    let d1 = b.scale(hg - gl / bb) - a.scale(fg);
    Some((phi, [d0, d1, d2, d3]))
}

/// `φ − φ̄` in (−π, π].
fn deviation<T: Scalar>(phi: T, rest: Real) -> T {
    let mut delta = phi.value() - rest;
    let mut shift = 0.0;
    while delta > std::f64::consts::PI {
        delta -= std::f64::consts::TAU;
        shift -= std::f64::consts::TAU;
    }
    while delta <= -std::f64::consts::PI {
        delta += std::f64::consts::TAU;
        shift += std::f64::consts::TAU;
    }
    phi - T::from_f64(rest - shift)
}

fn plain(x: DVec3) -> Vec3<Real> {
    Vec3(x.to_array())
}

impl DihedralBending {
    /// From the edge stencils `[x₀, x₁, x₂, x₃]` (global indices), the rest positions of all points and the
    /// stiffness `k` [N·m]. Stencils with a degenerate rest triangle are left out.
    pub fn new(stencils: &[[usize; 4]], rest: &[DVec3], stiffness: Real) -> Self {
        let stencils = stencils
            .iter()
            .filter_map(|&vertices| {
                let x = vertices.map(|i| rest[i]);
                let (phi, _) = dihedral(x.map(plain))?;
                let e = x[1] - x[0];
                let areas = 0.5 * (e.cross(x[2] - x[0]).length() + e.cross(x[3] - x[0]).length());
                let weight = stiffness * 3.0 * e.length_squared() / areas;
                weight.is_finite().then_some(Stencil { vertices, rest_angle: phi, weight, slots: [[0; 4]; 4] })
            })
            .collect();
        Self { stencils }
    }

    pub fn stencil_count(&self) -> usize {
        self.stencils.len()
    }

    /// The exact Hessian of one stencil's energy: the derivative of `k w (φ − φ̄) ∇φ` by [`Dual12`].
    fn hessian(s: &Stencil, x: [DVec3; 4]) -> Option<[[f64; 12]; 12]> {
        let inputs: [Vec3<Dual12>; 4] =
            std::array::from_fn(|p| Vec3(std::array::from_fn(|c| Dual12::input(x[p][c], 3 * p + c))));
        let (phi, grad) = dihedral(inputs)?;
        let force_scale = deviation(phi, s.rest_angle) * Dual12::constant(s.weight);
        Some(std::array::from_fn(|row| (grad[row / 3].0[row % 3] * force_scale).d))
    }
}

impl ForceModel for DihedralBending {
    fn name(&self) -> &'static str {
        "dihedral bending"
    }

    fn couplings(&self) -> Vec<(usize, usize)> {
        stencil_couplings(self.stencils.iter().map(|s| s.vertices))
    }

    fn bind(&mut self, pattern: &BlockPattern) {
        for s in &mut self.stencils {
            s.slots = stencil_slots(pattern, s.vertices);
        }
    }

    /// `fᵢ −= k w (φ − φ̄) ∂φ/∂xᵢ` per stencil, in stencil order.
    fn add_forces(&self, _ctx: &ForceContext, state: &State, f: &mut [DVec3]) {
        for s in &self.stencils {
            let x = s.vertices.map(|i| plain(state.points.x[i]));
            let Some((phi, grad)) = dihedral(x) else { continue };
            let scale = s.weight * deviation(phi, s.rest_angle);
            for (p, &i) in s.vertices.iter().enumerate() {
                f[i] -= scale * DVec3::from_array(grad[p].0);
            }
        }
    }

    fn add_jacobian(&self, _ctx: &ForceContext, state: &State, jac: &mut ForceJacobian) {
        for s in &self.stencils {
            let x = s.vertices.map(|i| state.points.x[i]);
            let blocks: [[DMat3; 4]; 4] = match jac.mode {
                JacobianMode::Exact => {
                    let Some(h) = Self::hessian(s, x) else { continue };
                    std::array::from_fn(|a| {
                        std::array::from_fn(|b| {
                            DMat3::from_cols_array_2d(&std::array::from_fn(|c| {
                                std::array::from_fn(|r| h[3 * a + r][3 * b + c])
                            }))
                        })
                    })
                }
                JacobianMode::Definite => {
                    let Some((_, grad)) = dihedral(x.map(plain)) else { continue };
                    let g = grad.map(|v| DVec3::from_array(v.0));
                    std::array::from_fn(|a| std::array::from_fn(|b| s.weight * outer(g[a], g[b])))
                }
            };
            for (slots, row) in s.slots.iter().zip(&blocks) {
                for (&slot, &block) in slots.iter().zip(row) {
                    jac.stiffness.add_at(slot, block);
                }
            }
        }
    }

    fn potential_energy(&self, _ctx: &ForceContext, state: &State) -> Real {
        self.stencils
            .iter()
            .filter_map(|s| {
                let (phi, _) = dihedral(s.vertices.map(|i| plain(state.points.x[i])))?;
                let delta = deviation(phi, s.rest_angle);
                Some(0.5 * s.weight * delta * delta)
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fold_by_an_angle_has_that_dihedral_angle_and_the_quadratic_models_small_fold_energy() {
        // The square stencil 0 (0,0) 1 (1,0) 2 (0.5, 0.5) 3 (0.5, −0.5), vertex 2 turned by θ about the edge.
        let rest = [DVec3::ZERO, DVec3::X, DVec3::new(0.5, 0.5, 0.0), DVec3::new(0.5, -0.5, 0.0)];
        let model = DihedralBending::new(&[[0, 1, 2, 3]], &rest, 1.0);
        for theta in [1e-3, 0.5, 2.0, 3.0_f64] {
            let mut folded = rest;
            folded[2] = DVec3::new(0.5, 0.5 * theta.cos(), 0.5 * theta.sin());
            let (phi, _) = dihedral(folded.map(plain)).unwrap();
            let delta = deviation(phi, model.stencils[0].rest_angle);
            assert!((delta.abs() - theta).abs() < 1e-12, "θ = {theta}: |φ − φ̄| = {}", delta.abs());
            let state = State::new(folded.to_vec(), vec![DVec3::ZERO; 4]);
            let e = model.potential_energy(&ForceContext { particle_mass: &[1.0; 4] }, &state);
            // w = 3 |e₀|² / (A₀ + A₁) = 3 / 0.5: E = ½ · 6 θ², exactly (the quadratic model: to leading order).
            assert!((e - 3.0 * theta * theta).abs() < 1e-12 * (1.0 + e), "θ = {theta}: E = {e}");
        }
    }

    #[test]
    fn a_curved_rest_shape_moved_rigidly_feels_no_bending_where_the_quadratic_model_pushes_back() {
        let rest = [DVec3::ZERO, DVec3::X, DVec3::new(0.5, 0.5, 0.3), DVec3::new(0.4, -0.5, 0.2)];
        let q = glam::DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 0.7);
        let moved: Vec<DVec3> = rest.iter().map(|&x| q * x + DVec3::new(2.0, -1.0, 0.5)).collect();
        let state = State::new(moved, vec![DVec3::ZERO; 4]);
        let forces = |model: &dyn ForceModel| {
            let mut f = vec![DVec3::ZERO; 4];
            model.add_forces(&ForceContext { particle_mass: &[1.0; 4] }, &state, &mut f);
            f.iter().map(|f| f.length()).fold(0.0, Real::max)
        };
        let dihedral = forces(&DihedralBending::new(&[[0, 1, 2, 3]], &rest, 1.0));
        assert!(dihedral < 1e-12, "dihedral: {dihedral} N");
        // The quadratic model is anchored to the rest positions: on a curved rest shape it resists rotation.
        let quadratic = forces(&crate::model::QuadraticBending::new(&[[0, 1, 2, 3]], rest.to_vec(), 1.0));
        assert!(quadratic > 0.1, "quadratic: {quadratic} N");
    }
}
